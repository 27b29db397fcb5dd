// Figures drawn by matplotlib from the CSV/JSON an experiment wrote (plots/*.py), so a user can
// re-draw them from the results folder alone (plots/redraw.py RESULTS_DIR).
#pragma once

#include <string>

namespace assistopt::experiments {

// Whether /usr/bin/python3 can import matplotlib (asked once per process).
bool PlotScriptsCanRun();

// Runs /usr/bin/python3 plots/<script> <results_dir>. A missing script or matplotlib, or a
// folder name with a quote, skips the figure with a message on stderr, and so does a script
// that fails (its message names the file): never an error, the numbers are already written.
void DrawPlotScript(const std::string& script, const std::string& results_dir);

}  // namespace assistopt::experiments
