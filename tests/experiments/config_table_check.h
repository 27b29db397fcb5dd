// Checks a config's one field table end to end (issue 12 item 2): every key the lister
// names is written, and every scalar key the writer writes is read back. The second half
// is what a hand-written reader/writer pair got wrong (a key written under one name and
// read under another silently keeps its default).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "experiments/config_keys.h"

namespace assistopt::experiments::config_testing {

// "a.b.c" -> JSON pointer "/a/b/c" (no list keys: those are checked by the round trip).
inline nlohmann::json::json_pointer Pointer(const std::string& dotted) {
  std::string p;
  size_t start = 0;
  while (start <= dotted.size()) {
    const size_t dot = dotted.find('.', start);
    p += "/" + dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return nlohmann::json::json_pointer(p);
}

// Every listed key outside a list is in `written`; `written` has no key the lister lacks.
inline void ExpectListerMatchesWriter(const std::vector<ConfigKey>& keys,
                                      const nlohmann::json& written, const std::string& prefix) {
  std::set<std::string> listed;
  for (const ConfigKey& k : keys) {
    std::string key = k.key;
    if (!prefix.empty()) key = key.substr(prefix.size() + 1);
    if (key.find("[]") != std::string::npos) continue;
    listed.insert(key);
    EXPECT_TRUE(written.contains(Pointer(key))) << key << " is listed but not written";
  }
  // Leaves of the written JSON (a listed key is a leaf even when its value is a map; a
  // list of maps such as shifts is listed as "shifts[]...").
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& j,
                                                                            const std::string& at) {
    if (listed.count(at)) return;
    if (j.is_object() && !j.empty()) {
      for (const auto& [k, v] : j.items()) walk(v, at.empty() ? k : at + "." + k);
      return;
    }
    const std::string list = (prefix.empty() ? at : prefix + "." + at) + "[]";
    for (const ConfigKey& k : keys)
      if (k.key.rfind(list, 0) == 0) return;
    ADD_FAILURE() << at << " is written but not listed";
  };
  walk(written, "");
}

struct PerturbResult {
  int read_back = 0;
  std::vector<std::string> refused;  // perturbed value outside the key's documented range
};

// For every result or run-only scalar key (bool, integer, number) outside lists: changes
// its value in `written`, re-reads that JSON as the config file (`reread` parses it and
// returns the written form of the result, throwing when validation refuses the value) and
// expects the new value back at the same key.
inline PerturbResult ExpectEveryScalarKeyIsRead(
    const std::vector<ConfigKey>& keys, const nlohmann::json& written, const std::string& prefix,
    const std::function<nlohmann::json(const nlohmann::json&)>& reread) {
  PerturbResult r;
  for (const ConfigKey& k : keys) {
    std::string key = k.key;
    if (!prefix.empty()) key = key.substr(prefix.size() + 1);
    if (key.find("[]") != std::string::npos) continue;
    const nlohmann::json::json_pointer at = Pointer(key);
    const nlohmann::json& old = written.at(at);
    nlohmann::json changed;
    if (old.is_boolean()) {
      changed = !old.get<bool>();
    } else if (old.is_number_integer() || old.is_number_unsigned()) {
      changed = old.get<long long>() + 1;
    } else if (old.is_number_float()) {
      const double v = old.get<double>();
      changed = v == 0.0 ? 0.125 : v * 0.75;  // smaller keeps most ranges valid
    } else {
      continue;  // strings, enums, lists and maps: covered by the round trip
    }
    nlohmann::json j = written;
    j[at] = changed;
    nlohmann::json again;
    try {
      again = reread(j);
    } catch (const std::exception& e) {
      r.refused.push_back(key + " (" + e.what() + ")");
      continue;
    }
    EXPECT_EQ(again.at(at), changed) << key << " was written but not read back";
    ++r.read_back;
  }
  return r;
}

}  // namespace assistopt::experiments::config_testing
