// Small cairo PNG figures: the paper's trajectory panels (its Fig. "path
// planning": red agent, green obstacle, one panel per condition for one seed),
// p over time for the same episodes, and a train/validation learning curve.
// Every file is written atomically (temporary file in the same folder, renamed).
// All functions throw std::runtime_error naming the path when writing fails.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "toy2d/game.h"
#include "toy2d/runner.h"

namespace assistopt::toy2d {

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};

struct Series {
  std::vector<double> x;  // empty: 0, 1, 2, ...
  std::vector<double> y;  // NaN values break the line
  std::string label;      // legend entry; empty: no entry
  Rgb color;
  double width = 1.5;
  bool dashed = false;
};

struct LinePanel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  bool log_y = false;  // log10 axis (non-positive values are dropped)
  // Fixed y range when both are finite (e.g. 0 and 1 for p); else from the data.
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
};

// Panels side by side in one row, each panel_width x panel_height pixels.
void WriteLinePlots(const std::string& path, const std::vector<LinePanel>& panels,
                    int panel_width = 420, int panel_height = 300);

// One panel per episode: the arena (paper orientation: start top left, goal
// bottom right), the agent's path in red, the obstacle's in green, both bodies
// at the last step, start and goal; steps where the human steered are drawn
// thicker, touching steps marked with a black ring. The panel title is the
// given title and a second line gives outcome and steps.
struct TrajectoryPanel {
  std::string title;
  EpisodeResult episode;
};
void WriteTrajectoryFigure(const std::string& path, const GameConfig& config,
                           const std::vector<TrajectoryPanel>& panels, int panel_size = 320);

// p_t over time for the same panels (p as executed, and the source's "p_pred"
// extra when it reported one), one panel per episode.
void WriteAssistanceFigure(const std::string& path, const std::vector<TrajectoryPanel>& panels,
                           int panel_width = 320, int panel_height = 220);

// Train and validation loss against epoch (validation may be empty; epochs may
// be empty: 1, 2, ...).
void WriteLearningCurve(const std::string& path, const std::vector<double>& train_loss,
                        const std::vector<double>& validation_loss,
                        const std::vector<double>& epochs = {},
                        const std::string& title = "learning curve", bool log_y = true);

}  // namespace assistopt::toy2d
