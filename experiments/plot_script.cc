#include "experiments/plot_script.h"

#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace assistopt::experiments {

bool PlotScriptsCanRun() {
  static const bool can =
      std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
  return can;
}

void DrawPlotScript(const std::string& script, const std::string& results_dir) {
  const std::string path = std::string(ASSISTOPT_SOURCE_DIR) + "/plots/" + script;
  if (results_dir.find('\'') != std::string::npos || !std::filesystem::exists(path)) {
    std::cerr << "figure skipped: " << path << " not found or odd folder name\n";
    return;
  }
  if (!PlotScriptsCanRun()) {
    std::cerr << "figure skipped: /usr/bin/python3 with matplotlib not found (scripts/setup.sh "
                 "installs python3-matplotlib); the data is in "
              << results_dir << ", draw it later with plots/redraw.py\n";
    return;
  }
  const std::string cmd = "/usr/bin/python3 '" + path + "' '" + results_dir + "' > /dev/null";
  if (std::system(cmd.c_str()) != 0) std::cerr << "figure skipped: '" << cmd << "' failed\n";
}

}  // namespace assistopt::experiments
