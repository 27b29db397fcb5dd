// One declaration per config field, visited three ways. A config struct gets one binder,
//
//   template <typename V> void BindThing(V& v, Thing& t) {
//     v("epochs", t.epochs);                          // a value
//     v("threads", t.threads, FieldRole::kRunOnly);   // a value that does not change results
//     v.Child("game", [&](auto& s) { BindGame(s, t.game); });  // a nested YAML map
//     v.List("shifts", t.shifts, prototype, bind_one);          // a list of maps
//   }
//
// and the reader (YAML -> struct, strict: unknown keys and bad values fail naming the file
// and the dotted key), the writer (struct -> JSON, the same keys and nesting as the YAML)
// and the lister (every dotted key with its type, default and role, for the reference in
// docs/config_keys.md) all walk that one list. So a field cannot be read and not written,
// and a cache key hashed from the writer's result-only JSON sees every field that changes
// a result (issue 12: the hand-written reader and writer had drifted apart).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/controller.h"
#include "core/trainer.h"
#include "experiments/config_keys.h"
#include "experiments/config_section.h"

namespace assistopt::experiments {

// The config spelling of each value of an enum, one table per enum for reading, writing
// and listing. Specialise Table() next to the binder that uses the enum.
template <typename E>
struct EnumSpelling {
  static std::vector<std::pair<E, const char*>> Table();
};

template <>
inline std::vector<std::pair<core::Precision, const char*>> EnumSpelling<core::Precision>::Table() {
  return {{core::Precision::kFloat, "float"},
          {core::Precision::kDouble, "double"},
          {core::Precision::kFloatFast, "float_fast"}};
}
template <>
inline std::vector<std::pair<core::StartPoint, const char*>>
EnumSpelling<core::StartPoint>::Table() {
  return {{core::StartPoint::kPredicted, "predicted"}, {core::StartPoint::kPrevious, "previous"}};
}

template <typename E>
std::string EnumChoices() {
  std::string known;
  for (const auto& [value, name] : EnumSpelling<E>::Table())
    known += (known.empty() ? "" : ", ") + std::string(name);
  return known;
}

template <typename E>
const char* EnumName(E value) {
  for (const auto& [v, name] : EnumSpelling<E>::Table())
    if (v == value) return name;
  return "?";  // unreachable for a complete table; the lister's test checks every table
}

// Throws std::invalid_argument naming the text and the choices.
template <typename E>
E ParseEnum(const std::string& text) {
  for (const auto& [value, name] : EnumSpelling<E>::Table())
    if (text == name) return value;
  throw std::invalid_argument("'" + text + "' is not one of " + EnumChoices<E>());
}

// The keys of core::TrainerOptions every config's training section shares (the toy2d and
// the robot configs add their own: seeds, selection, checkpoints).
template <typename V>
void BindTrainerOptions(V& v, core::TrainerOptions& t) {
  v("hidden", t.hidden);
  v("epochs", t.epochs);
  v("batch_size", t.batch_size);
  v("learning_rate", t.adam.learning_rate);
  v("adam_beta1", t.adam.beta1);
  v("adam_beta2", t.adam.beta2);
  v("adam_epsilon", t.adam.epsilon);
  v("alpha_s", t.loss.alpha_s);
  v("alpha_u", t.loss.alpha_u);
  v("alpha_p", t.loss.alpha_p);
  v("validation_fraction", t.validation_fraction);
  v("patience", t.patience);
  v("u_noise_std", t.u_noise_std);
  v("gradient_clip_norm", t.gradient_clip_norm);
  v("precision", t.precision);
  v("progress_every", t.progress_every, FieldRole::kRunOnly);
}

// YAML -> struct. Every key is optional (the struct's value stays).
class YamlReader {
 public:
  explicit YamlReader(Section s) : s_(std::move(s)) {}

  template <typename T>
  void operator()(const std::string& key, T& value, FieldRole = FieldRole::kResult) {
    if constexpr (std::is_enum_v<T>) {
      std::string text;
      s_.Get(key, &text);
      if (!s_.Has(key)) return;
      value = Parse<T>(key, text);
    } else {
      s_.Get(key, &value);
    }
  }
  // A list of enum names; an empty or missing list keeps the default.
  template <typename E>
  void operator()(const std::string& key, std::vector<E>& values,
                  FieldRole = FieldRole::kResult) requires std::is_enum_v<E> {
    std::vector<std::string> names;
    s_.Get(key, &names);
    if (names.empty()) return;
    values.clear();
    for (const std::string& n : names) values.push_back(Parse<E>(key, n));
  }

  template <typename F>
  void Child(const std::string& key, F&& bind) {
    YamlReader r(s_.Child(key));
    bind(r);
    r.Finish();
  }
  // A present list replaces the default one; each element starts as `prototype`.
  template <typename T, typename F>
  void List(const std::string& key, std::vector<T>& items, const T& prototype, F&& bind) {
    std::vector<Section> list = s_.Children(key);
    if (!s_.Has(key)) return;
    items.clear();
    for (Section& element : list) {
      YamlReader r(std::move(element));
      bind(r, items.emplace_back(prototype));
      r.Finish();
    }
  }

  void Finish() const { s_.Finish(); }
  void Skip(const std::string& key) { s_.Raw(key); }  // read by another loader

 private:
  template <typename E>
  E Parse(const std::string& key, const std::string& text) {
    try {
      return ParseEnum<E>(text);
    } catch (const std::invalid_argument& e) {
      s_.Fail(s_.Key(key), e.what());
    }
  }

  Section s_;
};

// struct -> JSON with the YAML's keys and nesting. result_only: leave out kRunOnly fields
// (the JSON a cache key is hashed from).
class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::json* j, bool result_only = false)
      : j_(j), result_only_(result_only) {
    if (!j_->is_object()) *j_ = nlohmann::json::object();
  }

  template <typename T>
  void operator()(const std::string& key, T& value, FieldRole role = FieldRole::kResult) {
    if (result_only_ && role == FieldRole::kRunOnly) return;
    (*j_)[key] = ToJson(value);
  }
  template <typename F>
  void Child(const std::string& key, F&& bind) {
    JsonWriter w(&(*j_)[key], result_only_);
    bind(w);
  }
  template <typename T, typename F>
  void List(const std::string& key, std::vector<T>& items, const T& /*prototype*/, F&& bind) {
    nlohmann::json a = nlohmann::json::array();
    for (T& item : items) {
      nlohmann::json one = nlohmann::json::object();
      JsonWriter w(&one, result_only_);
      bind(w, item);
      a.push_back(std::move(one));
    }
    (*j_)[key] = std::move(a);
  }

  template <typename T>
  static nlohmann::json ToJson(const T& value) {
    if constexpr (std::is_enum_v<T>) {
      return EnumName(value);
    } else {
      return value;
    }
  }
  template <typename E>
  static nlohmann::json ToJson(const std::vector<E>& values) requires std::is_enum_v<E> {
    nlohmann::json a = nlohmann::json::array();
    for (E v : values) a.push_back(EnumName(v));
    return a;
  }

 private:
  nlohmann::json* j_;
  bool result_only_;
};

// Every dotted key with its type and the value in the struct it visits (the defaults, when
// it visits a default-constructed config).
class KeyLister {
 public:
  explicit KeyLister(std::vector<ConfigKey>* keys, std::string prefix = "")
      : keys_(keys), prefix_(std::move(prefix)) {}

  template <typename T>
  void operator()(const std::string& key, T& value, FieldRole role = FieldRole::kResult) {
    keys_->push_back({Dotted(key), TypeName<T>(), JsonWriter::ToJson(value), role});
  }
  template <typename F>
  void Child(const std::string& key, F&& bind) {
    KeyLister l(keys_, Dotted(key));
    bind(l);
  }
  template <typename T, typename F>
  void List(const std::string& key, std::vector<T>& /*items*/, const T& prototype, F&& bind) {
    KeyLister l(keys_, Dotted(key) + "[]");
    T element = prototype;
    bind(l, element);
  }

  template <typename T>
  static std::string TypeName() {
    if constexpr (std::is_same_v<T, bool>) {
      return "bool";
    } else if constexpr (std::is_enum_v<T>) {
      return "one of " + EnumChoices<T>();
    } else if constexpr (std::is_integral_v<T>) {
      return "integer";
    } else if constexpr (std::is_floating_point_v<T>) {
      return "number";
    } else if constexpr (std::is_same_v<T, std::string>) {
      return "string";
    } else if constexpr (std::is_same_v<T, std::map<std::string, std::string>>) {
      return "map of strings";
    } else {
      return "list of " + TypeName<typename T::value_type>();
    }
  }

 private:
  std::string Dotted(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  std::vector<ConfigKey>* keys_;
  std::string prefix_;
};

}  // namespace assistopt::experiments
