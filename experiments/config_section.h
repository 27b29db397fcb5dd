// A strict reader of one YAML map: every key is optional (the struct defaults apply);
// an unknown key or a value of the wrong type is an error naming the file and the dotted
// key, so a typo never silently falls back to a default. Shared by the config loaders.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "core/atomic_file.h"

namespace assistopt::experiments {

// yaml-cpp keeps both entries of a repeated key and node[key] returns the first, so
// `dt: 0.1` then `dt: 0` would run with 0.1: a repeated key is an error naming the file,
// the line (1-based) and the dotted key. `recursive`: also every map below.
inline void RejectDuplicateKeys(const YAML::Node& node, const std::string& file,
                                const std::string& prefix, bool recursive) {
  if (!node) return;
  auto dotted = [&prefix](const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  };
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())  // `? [a, b] : 1` was a bare "yaml-cpp: bad conversion"
        throw std::runtime_error(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": " +
                                 (prefix.empty() ? "(top level)" : prefix) +
                                 ": a key must be a plain name, not a list or a map");
      const std::string key = kv.first.as<std::string>();
      if (!seen.insert(key).second)
        throw std::runtime_error(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": " +
                                 dotted(key) + ": duplicate key (the first one would win)");
      if (recursive) RejectDuplicateKeys(kv.second, file, dotted(key), true);
    }
  } else if (recursive && node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i)
      RejectDuplicateKeys(node[i], file, prefix + "[" + std::to_string(i) + "]", true);
  }
}

// Reads a config file as one YAML document. What is not a readable regular file (a folder, a
// FIFO: they failed as "basic_filebuf::underflow" or blocked), is not valid YAML, or holds more
// than one document (a second `---` document was silently ignored) is an error naming the file.
// `what` names the file's role in the messages ("config", "sweep").
inline YAML::Node LoadYamlFile(const std::string& path, const std::string& what) {
  std::string text;
  try {
    text = core::ReadRegularFile(path, 64ull << 20);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": cannot open the " + what + " file (" + e.what() + ")");
  }
  // yaml-cpp stops at a NUL and reported the bytes after it as an unknown key "\training"
  // (hostile input, 2026-12-24): a config is text.
  if (const size_t nul = text.find('\0'); nul != std::string::npos)
    throw std::runtime_error(path + ": a NUL byte at offset " + std::to_string(nul) + " (a " +
                             what + " file is text)");
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": not valid YAML: " + e.what());
  }
  if (documents.size() > 1)
    throw std::runtime_error(path + ": " + std::to_string(documents.size()) +
                             " YAML documents (---); a " + what + " file is one");
  return documents.empty() ? YAML::Node() : documents.front();
}

class Section {
 public:
  Section(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (node_ && !node_.IsNull() && !node_.IsMap())
      Fail(prefix_.empty() ? "(top level)" : prefix_, "must be a map");
    RejectDuplicateKeys(node_, file_, prefix_, false);
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& why) const {
    throw std::runtime_error(file_ + ": " + key + ": " + why);
  }
  std::string Key(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  template <typename T>
  void Get(const std::string& key, T* out) {
    seen_.insert(key);
    if (!node_ || !node_[key]) return;
    const YAML::Node value = node_[key];
    // A map read whole (solver options): a repeated key inside is as wrong as anywhere else.
    RejectDuplicateKeys(value, file_, Key(key), true);
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      // yaml-cpp reads 010 as octal 8: a leading zero is an error, not a silent 8.
      const std::string text = value.IsScalar() ? value.Scalar() : std::string();
      const size_t digit = text.find_first_not_of("+-");
      if (digit != std::string::npos && text.size() > digit + 1 && text[digit] == '0' &&
          std::isdigit(static_cast<unsigned char>(text[digit + 1])))
        Fail(Key(key), "'" + text + "' has a leading 0 (YAML would read it as octal)");
    }
    try {
      *out = node_[key].as<T>();
    } catch (const YAML::Exception& e) {
      Fail(Key(key), std::string("bad value: ") + e.what());
    }
  }

  Section Child(const std::string& key) {
    seen_.insert(key);
    return Section(node_ ? node_[key] : YAML::Node(), file_, Key(key));
  }

  // A list of maps (e.g. `more_solvers: [{name: ipopt}]`): one Section per element, named
  // "key[i]"; absent -> empty; anything but a sequence is an error.
  std::vector<Section> Children(const std::string& key) {
    seen_.insert(key);
    std::vector<Section> out;
    if (!node_ || !node_[key]) return out;
    const YAML::Node list = node_[key];
    if (!list.IsSequence()) Fail(Key(key), "must be a list");
    for (size_t i = 0; i < list.size(); ++i)
      out.emplace_back(list[i], file_, Key(key) + "[" + std::to_string(i) + "]");
    return out;
  }

  bool Has(const std::string& key) const { return node_ && node_[key]; }

  YAML::Node Raw(const std::string& key) {
    seen_.insert(key);
    return node_ ? node_[key] : YAML::Node();
  }

  // Throws on any key that was not asked for.
  void Finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!seen_.count(key)) {
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        Fail(Key(key), "unknown key (known here: " + known + ")");
      }
    }
  }

 private:
  YAML::Node node_;
  std::string file_, prefix_;
  std::set<std::string> seen_;
};

}  // namespace assistopt::experiments
