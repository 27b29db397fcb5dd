// One definition of "the uncorrected trial failed the task" (issue 10): the judgement the
// data-collection statistics, the demo and the tests share.
//  rinse: splash > max_splash, or coverage < min_coverage, or a near drop;
//  scrub: the sponge above the force band for more than max_hard_time, or below it for
//         more than max_light_share of the time the robot meant to press, or a near drop;
//  near drop: dropped, or the grasp slipped more than near_drop_slip of its drop slip.
#pragma once

#include <string>

#include "robot/sim/sim_pr2.h"
#include "robot/wash_phase.h"

namespace assistopt::robot::sim {

struct OutcomeOptions {
  double max_splash = 0.1;        // share of dish-hitting rays thrown out of the basin
  double min_coverage = 0.8;      // share of the surface wetted
  double max_hard_time = 0.5;     // s with the sponge force above the band
  double max_light_share = 0.35;  // of press_time with the force below the band
  double near_drop_slip = 0.25;   // of the drop slip (1 cm of the default 4 cm)
  bool IsValid(std::string* error) const;
};

struct TaskOutcome {
  bool failed = false;
  bool splash = false, unrinsed = false, too_hard = false, too_light = false, near_drop = false;
  std::string Reasons() const;  // e.g. "splash+unrinsed", "" when it succeeded
};

TaskOutcome JudgeOutcome(const SimMetrics& m, WashPhase phase, const OutcomeOptions& o = {});

}  // namespace assistopt::robot::sim
