#include "solvers/internal/option_table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace assistopt::solvers::internal {
namespace {

template <class T>
bool ParseNumber(const std::string& text, T* value) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;  // from_chars rejects a leading '+'
  T parsed{};
  const auto [ptr, ec] = std::from_chars(first, last, parsed);
  if (ec != std::errc() || ptr != last) return false;
  *value = parsed;
  return true;
}

}  // namespace

bool ParseValue(const std::string& text, double* value) {
  double v = 0.0;
  if (!ParseNumber(text, &v) || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool ParseValue(const std::string& text, int* value) { return ParseNumber(text, value); }

bool ParseValue(const std::string& text, std::uint64_t* value) {
  if (!text.empty() && text[0] == '-') return false;
  return ParseNumber(text, value);
}

bool ParseValue(const std::string& text, bool* value) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  if (t == "true" || t == "1" || t == "yes" || t == "on") {
    *value = true;
    return true;
  }
  if (t == "false" || t == "0" || t == "no" || t == "off") {
    *value = false;
    return true;
  }
  return false;
}

bool ParseValue(const std::string& text, std::string* value) {
  *value = text;
  return true;
}

std::string FormatValue(double value) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("?");
}
std::string FormatValue(int value) { return std::to_string(value); }
std::string FormatValue(std::uint64_t value) { return std::to_string(value); }
std::string FormatValue(bool value) { return value ? "true" : "false"; }
std::string FormatValue(const std::string& value) { return value; }

void ThrowUnknownKey(const std::string& solver, const std::string& key,
                     const std::vector<OptionDoc>& docs) {
  std::ostringstream os;
  os << "solver '" << solver << "': unknown option '" << key << "' (valid:";
  if (docs.empty()) os << " none";
  for (size_t i = 0; i < docs.size(); ++i) os << (i ? ", " : " ") << docs[i].key;
  os << ")";
  throw std::invalid_argument(os.str());
}

}  // namespace assistopt::solvers::internal
