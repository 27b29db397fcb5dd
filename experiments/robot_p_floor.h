// `assistopt robot p-floor`: could any control have kept the model under the abort threshold?
//
// The washing runs abort where the model predicts p >= 0.8, and back-propagation moves u by
// 5 normalised steps of 0.01 rad; when it does not bring p_pred under 0.8 the question is
// whether a stronger search could have, or whether the alarm comes from the state whatever
// u is. This replays traced episodes (robot ablation's traces/*.csv: the committed x_t =
// (s_t, u_t, p_t) of every step) through the model they ran with, checks that the replay
// gives the traced p_pred at the decided u, and at every step minimises the model's p_{t+1}
// over u (L-BFGS through NLopt, 100 iterations, from the decided u and from the box's centre)
// in two boxes: the step's reach (each joint within velocity limit x period of the control
// sent at the step before, inside the joint limits: both arms free, a superset of the
// controller's B_t, which pins the fixed arm), and the whole joint range. The other training
// seeds' models of the phase (each replaying its own state on the same inputs) are asked
// what they predict at each minimiser: a control that lowers one model's p but not theirs
// exploits that model.
//
// Replays are exact only where the run committed the control it sent
// (washing.controller.commit_u: sent, the default) and every step sent one: use traces of
// runs without the abort (abort_threshold 1), whose alarm steps (p_pred >= 0.8) are the steps
// the paper's rule would have stopped at.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace assistopt::experiments {

struct PFloorOptions {
  std::string prepared;  // the prepare folder: <prepared>/<phase>/models/model_seed<k>.model
  std::string traces;    // a folder of trace CSVs (robot ablation's traces/)
  std::string condition = "no_bp";  // traces of this condition only ("" = all)
  double threshold = 0.8;           // the abort level
  double period = 0.5;              // s, the step (B_t's reach)
  double torso_lift = 0.2;          // m, the PR2 model's torso (joint limits)
  int iterations = 100;             // L-BFGS iterations per start
  int max_traces = 0;               // 0 = all
};

// Writes `out`.md and `out`.json (per step: p_pred traced and replayed, the floors) and
// returns the JSON summary.
nlohmann::json PFloor(const PFloorOptions& options, const std::string& out);

}  // namespace assistopt::experiments
