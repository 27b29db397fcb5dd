// A table of an options struct's fields, so that one list gives both the
// documentation (key, default, meaning) and strict parsing from strings.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "solvers/registry.h"

namespace assistopt::solvers::internal {

// Strict scalar parsing: the whole string must be consumed. Return false on error.
bool ParseValue(const std::string& text, double* value);
bool ParseValue(const std::string& text, int* value);
bool ParseValue(const std::string& text, std::uint64_t* value);
bool ParseValue(const std::string& text, bool* value);  // true/false/1/0/yes/no/on/off
bool ParseValue(const std::string& text, std::string* value);

std::string FormatValue(double value);  // shortest round-tripping form
std::string FormatValue(int value);
std::string FormatValue(std::uint64_t value);
std::string FormatValue(bool value);
std::string FormatValue(const std::string& value);

// Throws std::invalid_argument for `solver`: "unknown option 'key' (valid: a, b)".
[[noreturn]] void ThrowUnknownKey(const std::string& solver, const std::string& key,
                                  const std::vector<OptionDoc>& docs);

template <class Options>
class OptionTable {
 public:
  template <class V>
  OptionTable& Add(std::string key, V Options::*member, std::string meaning) {
    const Options defaults{};
    Field field;
    field.doc = OptionDoc{key, FormatValue(defaults.*member), std::move(meaning)};
    field.set = [member](Options& o, const std::string& text) {
      return ParseValue(text, &(o.*member));
    };
    fields_.push_back(std::move(field));
    return *this;
  }

  std::vector<OptionDoc> Docs() const {
    std::vector<OptionDoc> docs;
    for (const auto& f : fields_) docs.push_back(f.doc);
    return docs;
  }

  // Applies `options` to `base`, then checks base.IsValid. Throws std::invalid_argument.
  Options Parse(const std::string& solver, const std::map<std::string, std::string>& options,
                Options base = Options{}) const {
    for (const auto& [key, text] : options) {
      const Field* field = nullptr;
      for (const auto& f : fields_) {
        if (f.doc.key == key) field = &f;
      }
      if (!field) ThrowUnknownKey(solver, key, Docs());
      if (!field->set(base, text)) {
        throw std::invalid_argument("solver '" + solver + "': option '" + key +
                                    "' has bad value '" + text + "' (default " +
                                    field->doc.default_value + ": " + field->doc.meaning + ")");
      }
    }
    std::string error;
    if (!base.IsValid(&error)) {
      throw std::invalid_argument("solver '" + solver + "': invalid options: " + error);
    }
    return base;
  }

 private:
  struct Field {
    OptionDoc doc;
    std::function<bool(Options&, const std::string&)> set;
  };
  std::vector<Field> fields_;
};

}  // namespace assistopt::solvers::internal
