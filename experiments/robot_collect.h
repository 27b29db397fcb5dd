// What wires the simulated PR2 into the washing task's collection: a TrialRunner that
// builds a SimPr2 per trial (object, seeds, person on or off), runs the phase's initial
// trajectory through the Pr2Driver interface and fills the raw trial record; the
// simulator's ground truth (p_true, metrics, outcome) is attached for grading only.
// A real PR2 would supply its own runner (RosPr2Driver + an operator's button for resets).
#pragma once

#include <string>
#include <vector>

#include "robot/sim/sim_pr2.h"
#include "robot/washing/collect.h"

namespace assistopt::experiments {

struct SimCollectOptions {
  double torso_lift = 0.2;     // m
  int steps = 0;               // 0: the paper's 80 (rinse) / 150 (scrub)
  robot::sim::SimOptions sim;  // person, noise, grasp, ... (object and seed set per trial)
  unsigned long long scene_seed_offset = 1000;  // scene seed = trajectory seed + offset
  // Exploration noise on the optimised arm's commands (RinseOptions::explore_std; 0: off).
  double explore_std = 0.0;
  double explore_correlation = 0.8;
  // Efforts kept per step from the 100 Hz joint-state stream (RinseOptions::effort_samples;
  // 1: only the step's own, the paper's 2 Hz). The sampled labeller needs K > 1.
  int effort_samples = 1;
  bool IsValid(std::string* error) const;
};

// A trial's outcome: "dropped"; the driver's own verdict when the trajectory did not run
// as planned ("faucet_failed", "commands_refused"); else "failed" when the simulator's
// judgement (robot/sim/outcome.h: splash, unrinsed, too hard, too light, near drop) says
// so, or "ok". The runner marks "sim_diverged" when MuJoCo reset an unstable simulation.
std::string TrialOutcome(robot::WashPhase phase, const robot::sim::SimMetrics& metrics,
                         const std::string& driver_outcome);

robot::washing::TrialRunner MakeSimTrialRunner(const SimCollectOptions& options);

// "training" / "test" / "all" or a comma-separated list of names (checked against the
// paper's object table; throws std::invalid_argument naming an unknown one or one listed twice).
std::vector<std::string> ResolveObjects(const std::string& spec);

}  // namespace assistopt::experiments
