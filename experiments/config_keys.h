// The reference of a config's keys (what experiments/config_binding.h's lister collects),
// kept free of YAML so headers that only name the keys need no parser.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace assistopt::experiments {

// How a field takes part in a run's identity.
enum class FieldRole {
  kResult,   // changes data, models or numbers: written and hashed into cache keys
  kRunOnly,  // how a run executes (worker threads, progress lines, which episode a figure
             // shows): written into the run record, never hashed
};

// One row of the key reference.
struct ConfigKey {
  std::string key;  // dotted, lists as "shifts[].name"
  std::string type;
  nlohmann::json default_value;
  FieldRole role = FieldRole::kResult;
};

// The keys as a Markdown table (key | type | default | role).
std::string KeyReferenceMarkdown(const std::vector<ConfigKey>& keys);

}  // namespace assistopt::experiments
