#include "core/strict_json.h"

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/message.h"

namespace assistopt::core {

nlohmann::json ParseStrictJson(std::string_view text) {
  if (const size_t nul = text.find('\0'); nul != std::string_view::npos)
    throw std::invalid_argument("a NUL byte at offset " + std::to_string(nul));
  // The keys seen in each object being parsed, innermost last, with the key that opened it.
  struct Open {
    std::string name;
    std::set<std::string> keys;
  };
  std::vector<Open> open;
  std::string last_key, repeated;
  const auto callback = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      std::string name = open.empty() ? "(top level)" : last_key;
      if (open.size() > 1) name = open.back().name + "." + name;
      open.push_back({std::move(name), {}});
    } else if (event == Event::object_end && !open.empty()) {
      open.pop_back();
    } else if (event == Event::key && !open.empty()) {
      last_key = parsed.get<std::string>();
      if (!open.back().keys.insert(last_key).second && repeated.empty())
        repeated = "key '" + ClipForMessage(last_key, 40) + "' appears twice in " +
                   ClipForMessage(open.back().name, 80);
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), callback);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("not valid JSON: " + ClipForMessage(e.what(), 200));
  }
  if (!repeated.empty()) throw std::invalid_argument(repeated + " (the first would be lost)");
  return j;
}

}  // namespace assistopt::core
