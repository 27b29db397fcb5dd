// One washing episode on the simulated PR2 (paper section 4.3): what wires SimPr2 into
// robot/washing's WashController. The robot side (controller, references, dirt detector on
// the head camera, OMPL recovery) sees only the Pr2Driver interface; the simulator's ground
// truth (the person's pushes, coverage, splash, dirt, sponge force) is read here, beside
// the loop, to grade the episode.
//
// An episode: a SimPr2 for (object, seed) with the dish grasped and lifted, the person
// watching (it pushes when its rules fire, as in the teaching: its pushes are the
// ground-truth "needs help"); WashController::RunWithRetries for the phase under the
// condition and solver; on an abort the robot retracts the scrubbing hand (scrub), places
// the dish in the basin and returns to the initial pose (robot/washing/recovery.h), then the
// dish is handed back (the simulator puts it into the gripper again: grasping is not
// modelled, as in collection) and the phase starts over.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/model.h"
#include "experiments/robot_collect.h"
#include "robot/sim/outcome.h"
#include "robot/washing/dirt_detector.h"
#include "robot/washing/recovery.h"
#include "robot/washing/references.h"
#include "robot/washing/wash_controller.h"

namespace assistopt::experiments {

// Task success, fixed before any episode runs (issue 11): the collection's judgement
// (robot/sim/outcome.h: rinse splash <= 0.1 and coverage >= 0.8; scrub not too hard, not
// too light; no near drop), the phase run to its end (not aborted out of its retries), and,
// for scrubbing, at least min_dirt_removed of the dirt gone.
struct WashSuccess {
  robot::sim::OutcomeOptions outcome;
  double min_dirt_removed = 0.7;
  bool IsValid(std::string* error) const;
};

// A control optimiser at the ablation's budget: a registry name, its options and whether
// the assistance rate is a hard constraint p_pred <= p_max (for solvers that honour it).
struct SolverSpec {
  std::string name = "nsgd";
  std::map<std::string, std::string> options;
  bool p_constraint = false;
  double p_max = 0.5;
  // > 0: this row's receding horizon H (the controller's objective rolls the model H steps
  // and optimises u_t..u_t+H-1, core/control_objective.h), so one run can hold H = 1 and
  // H = 10 side by side; 0: washing.controller.horizon. Not applied to No BP, which
  // executes the model's prediction whatever the horizon.
  int horizon = 0;
  // > 0: this row's imitation anchor radius (rad; WashControllerOptions::anchor_radius);
  // 0: washing.controller.anchor_radius. Not applied to No BP either.
  double anchor_radius = 0.0;
  // "nsgd", "ipopt+p<=0.5", "nsgd[epsilon=0.04]", "nsgd+H=10", "nsgd+anchor=0.05"
  std::string Label() const;
};

// The recovery of the washing episodes: the dish released 10 cm above the basin floor (at
// RecoveryOptions' 4 cm the bowls and the fork of the test set have no collision-free place
// pose in the 40 x 44 cm basin; at 10 cm all 7 test dishes do, from the start pose), with a
// larger place-pose search budget.
inline robot::washing::RecoveryOptions WashRecoveryOptions() {
  robot::washing::RecoveryOptions o;
  o.place_height = 0.1;
  o.max_ik_solves = 6000;
  return o;
}

struct SimWashOptions {
  SimCollectOptions sim;  // torso, simulator options, scene seed offset (as collection)
  bool person = true;     // the person watches and pushes (the ground truth of "needs help")
  robot::washing::WashControllerOptions controller;
  robot::washing::ReferenceOptions references;
  robot::washing::RecoveryOptions recovery = WashRecoveryOptions();
  robot::washing::DirtDetectorOptions dirt;
  WashSuccess success;
  bool IsValid(std::string* error) const;
};

struct WashEpisodeSpec {
  robot::WashPhase phase = robot::WashPhase::kRinse;
  std::string object = "round_plate";
  unsigned long long seed = 1;  // scene (dirt, grasp) = seed + sim.scene_seed_offset
  robot::washing::Condition condition = robot::washing::Condition::kFullBp;
  SolverSpec solver;
  unsigned long long training_seed = 1;  // which model (recorded; the caller loads it)
  // "rinse/test_fork/s101/t1/full_bp/nsgd": unique per episode of an ablation.
  std::string Key() const;
};

// The controller options of one episode: `base` (washing.controller) with the episode's
// condition and its solver row's hard p constraint, horizon and anchor radius.
robot::washing::WashControllerOptions EpisodeControllerOptions(
    const robot::washing::WashControllerOptions& base, const WashEpisodeSpec& spec);

// One executed 2 Hz step (refused and aborted steps included), for the figures.
struct WashStepTrace {
  int attempt = 0, step = 0;
  double time = 0;                // s, simulator clock at the start of the step
  double p_pred = 0;              // the model's predicted p_{t+1}
  double p_true = 0;              // the person pushed during this step (ground truth)
  double u_error = 0;             // rad, |u_sent - u_ref| of the optimised arm
  double s_obj_error = 0;         // |s_obj - s_obj^ref| (10 box numbers)
  double box_position_error = 0;  // m, box centre vs its reference
  double sponge_force = 0;        // N (scrub)
  bool aborted = false, refused = false;
  robot::JointVector effort = robot::JointVector::Zero();     // N m, measured, both arms
  robot::JointVector u_sent = robot::JointVector::Zero();     // rad, the targets sent
  robot::JointVector u_ref = robot::JointVector::Zero();      // rad, the references
  robot::JointVector u_decided = robot::JointVector::Zero();  // rad, before projection
  Eigen::VectorXd x;  // x_t as fed to the model (after preprocessing); empty when refused
};

struct WashEpisodeResult {
  WashEpisodeSpec spec;
  bool success = false;
  std::string status;   // of the last attempt: completed, aborted, state_refused
  std::string failure;  // why not a success ("" when it is): e.g. "splash+aborted"
  // Per-episode numbers (issue 11), all finite: steps, assistance_share (ground truth),
  // pushes, mean_p_pred, max_p_pred, u_error, s_obj_error, box_position_error_m, coverage,
  // splash, dish_displacement_m, dirt_removed, in_band_share, contact_share, peak_force_n,
  // dropped, aborts, recoveries, failed_recoveries, projections, refusals, driver_clamps,
  // optimizer_failures, detections, detections_found, decide_ms, wall_seconds, success.
  std::map<std::string, double> metrics;
  std::vector<WashStepTrace> trace;
  std::vector<robot::RgbImage> frames;  // head camera at frame_steps (first attempt)
  std::vector<int> frame_steps;
  std::vector<std::string> recovery_messages;
};

// Runs one episode with `model` (its preprocessing is checked: LivePreprocessTransform).
// `frame_steps`: steps of the first attempt whose head-camera image is kept (figures).
// Throws std::invalid_argument on invalid options; everything that happens in the
// episode (aborts, refusals, failed recoveries, drops) is in the result.
WashEpisodeResult RunSimWashEpisode(const core::AutoregressiveModel& model,
                                    const WashEpisodeSpec& spec, const SimWashOptions& options,
                                    const std::vector<int>& frame_steps = {});

nlohmann::json WashEpisodeJson(const WashEpisodeResult& result);  // spec, metrics, status

// A model file trained for the other phase (its metadata's "phase", written by `robot
// prepare`), or one that records no phase, is an error naming the file; so is a model whose
// recorded preprocessing cannot be read. Hostile input: a scrub model rinsed silently, one with
// its phase removed washed either phase, and a broken preprocessing was reported without the
// file among the ablation's models.
void RequireModelOfPhase(const core::AutoregressiveModel& model, robot::WashPhase phase,
                         const std::string& file);
// The trace as CSV rows "attempt,step,time,p_pred,p_true,u_error,s_obj_error,..." (header
// first), for plots/washing_figures.py.
std::string WashTraceCsv(const WashEpisodeResult& result);

}  // namespace assistopt::experiments
