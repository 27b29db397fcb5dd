// Figures drawn by matplotlib from the CSV an experiment wrote (plots/*.py), so a user can
// re-draw them from the results folder alone.
#pragma once

#include <string>

namespace assistopt::experiments {

// Runs /usr/bin/python3 plots/<script> <results_dir>. A missing script or matplotlib, or a
// folder name with a quote, skips the figure with a message on stderr (never an error:
// the numbers are already written).
void DrawPlotScript(const std::string& script, const std::string& results_dir);

}  // namespace assistopt::experiments
