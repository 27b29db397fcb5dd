#include "experiments/plot_script.h"

#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace assistopt::experiments {

void DrawPlotScript(const std::string& script, const std::string& results_dir) {
  const std::string path = std::string(ASSISTOPT_SOURCE_DIR) + "/plots/" + script;
  if (results_dir.find('\'') != std::string::npos || !std::filesystem::exists(path)) {
    std::cerr << "figure skipped: " << path << " not found or odd folder name\n";
    return;
  }
  const std::string cmd = "/usr/bin/python3 '" + path + "' '" + results_dir + "' > /dev/null";
  if (std::system(cmd.c_str()) != 0)
    std::cerr << "figure skipped: '" << cmd
              << "' failed (scripts/setup.sh installs python3-matplotlib)\n";
}

}  // namespace assistopt::experiments
