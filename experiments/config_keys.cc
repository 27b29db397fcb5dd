#include "experiments/config_keys.h"

#include <sstream>

namespace assistopt::experiments {

std::string KeyReferenceMarkdown(const std::vector<ConfigKey>& keys) {
  std::ostringstream md;
  md << "| key | type | default | role |\n|---|---|---|---|\n";
  for (const ConfigKey& k : keys) {
    std::string value = k.default_value.dump();
    if (value.size() > 60) value = value.substr(0, 57) + "...";
    // A '|' inside a cell would split the Markdown row.
    for (size_t at = value.find('|'); at != std::string::npos; at = value.find('|', at + 2))
      value.replace(at, 1, "\\|");
    md << "| `" << k.key << "` | " << k.type << " | `" << value << "` | "
       << (k.role == FieldRole::kResult ? "result" : "run only") << " |\n";
  }
  return md.str();
}

}  // namespace assistopt::experiments
