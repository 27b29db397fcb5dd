// The references of the washing controller (paper section 4.3, "Optimizing Manipulation in
// Scrubbing and Rinsing Dishes"), in core::Layout::Washing() order and physical units:
//
//   p_ref = 0                          "optimization is performed so that human assistance is
//                                       not required"
//   s_robot^ref: not set (mask false)  "the target value of the estimated joint torque is unknown"
//   s_obj^ref = the 10 box numbers at the start of the phase (right after grasp and lift)
//   u_ref = IK (robot/ik.h, Ceres) of the gripper tip relative to the target point:
//     rinse (right hand optimised): the target point is the lower part of the faucet; the dish
//       centre is put `below_spout` under the spout, level, yawed as at the start (what the
//       initial trajectory of RunRinse does without its sway), and the tool target is
//       box target * (tool-to-box at the start)^-1;
//     scrub (left hand optimised): the target point d is the dirty point (base_footprint, from
//       the caller's detector); the sponge face is put on d, facing down the box's z axis n:
//       tool = (d + n (sponge_face - press), R_box Ry(pi/2)), as RunScrub's press pose.
//   The other arm follows a fixed trajectory, and its u_ref is that trajectory: rinse, the
//   left hand runs the faucet on RunRinse's own per-step plan (PlanFaucet, trajectories.h);
//   scrub, the right hand holds the dish at its start angles.
//
// What the paper leaves open, and what is chosen here:
//  - u_ref of the fixed arm at step t is its fixed target of step t + 1 (the model predicts
//    u_{t+1}); the optimised arm's u_ref is constant between detections.
//  - The dirty point is re-detected every `redetect_every` steps (default 6, one scrub stroke of
//    the initial trajectory, ScrubOptions::steps_per_point), since dirt is removed as the robot
//    scrubs; a detection that finds nothing keeps the previous point. Until a point has been
//    found the optimised arm's u_ref is masked off (the u term then covers the fixed arm only).
//  - IK warm-starts at the previous solution (first: the measured start angles). When IK does
//    not reach the tolerance the best solution inside the limits is still used, and counted.
//  - The box quaternion is taken as measured (its sign is not canonicalised).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/control_objective.h"
#include "core/layout.h"
#include "robot/ik.h"
#include "robot/pr2_driver.h"
#include "robot/wash_phase.h"
#include "robot/washing/trajectories.h"

namespace assistopt::robot::washing {

// Returns the dirty point in base_footprint, or nullopt when none is seen.
using DirtSource = std::function<std::optional<Eigen::Vector3d>()>;

struct ReferenceOptions {
  double below_spout = 0.17;  // m: rinse, dish centre under the spout (RinseOptions::below_spout)
  double sponge_face = 0.04;  // m: scrub, sponge face at left tool + x * this (ScrubOptions)
  double press = 0.0;         // m: scrub, target depth of the sponge face below the dirty point
  int redetect_every = 6;     // scrub: steps between dirt detections; 0 = only at step 0
  // Scrub approach (ours, as RunScrub's approach_steps / approach_height): for the first
  // approach_steps steps the sponge arm's u_ref is the first press pose lifted by
  // approach_height along the box normal. Without it u_ref named the press pose from step 0,
  // the arm swept 2.3 rad from rest straight through the dish and knocked it out of the hand
  // at step 3-4 (peak sponge force 85 N; traced on polygonal_plate, scene 7001). 0 = none.
  int approach_steps = 3;
  double approach_height = 0.12;  // m
  int faucet_move_steps = 3;  // rinse: the faucet hand's moves (RinseOptions::faucet_move_steps)
  // IK of u_ref and of the fixed trajectory (as the initial trajectories': one branch).
  IkOptions ik{.max_restarts = 2, .warm_start_weight = 0.02};
  bool IsValid(std::string* error) const;
};

class PhaseReferences {
 public:
  // `start` and `box` are the state right after grasp and lift. Throws std::invalid_argument
  // on invalid options, steps < 1 or a non-finite start.
  static PhaseReferences Rinse(const Pr2Model& model, const JointState& start, const ObjectBox& box,
                               const SinkGeometry& sink, int steps,
                               const ReferenceOptions& options = {});
  static PhaseReferences Scrub(const Pr2Model& model, const JointState& start, const ObjectBox& box,
                               DirtSource dirt, int steps, const ReferenceOptions& options = {});
  // A fixed dirty point (never re-detected).
  static PhaseReferences Scrub(const Pr2Model& model, const JointState& start, const ObjectBox& box,
                               const Eigen::Vector3d& dirt, int steps,
                               const ReferenceOptions& options = {});

  // The references for step k (0-based): re-detects the dirt when due (at most once per k)
  // and refreshes u_ref. The factories have already called Update(0).
  const core::ControlReferences& Update(int k);
  const core::ControlReferences& current() const { return refs_; }

  WashPhase phase() const { return phase_; }
  Arm optimized_arm() const { return phase_ == WashPhase::kRinse ? Arm::kRight : Arm::kLeft; }
  Arm fixed_arm() const { return phase_ == WashPhase::kRinse ? Arm::kLeft : Arm::kRight; }
  int steps() const { return steps_; }
  // The fixed arm's joint target at step k (k clamped into [0, steps - 1]).
  const ArmVector& FixedTarget(int k) const;
  // Rinse: the faucet state to request after step k's command (on after PlanFaucet's on_step
  // and the step after, off likewise after off_step, as RunRinse; the second step retries
  // a refused switch); nullopt otherwise.
  std::optional<bool> FaucetAt(int k) const;

  // The optimised arm's tool target and its IK solution (u_ref of that arm).
  const Eigen::Isometry3d& tool_target() const { return tool_target_; }
  const ArmVector& optimized_ref() const { return optimized_ref_; }
  bool has_target() const { return has_target_; }
  // Scrub: the approach pose's IK solution (u_ref of the sponge arm for k < approach_steps).
  const ArmVector& approach_ref() const { return approach_ref_; }
  bool has_approach() const { return has_approach_; }
  // Whether step k is one of the approach steps (u_ref of the sponge arm = approach_ref()).
  bool approaching(int k) const { return has_approach_ && k < options_.approach_steps; }
  const std::optional<Eigen::Vector3d>& target_point() const { return target_point_; }
  const IkResult& last_ik() const { return last_ik_; }
  const std::array<double, 10>& s_obj_ref() const { return s_obj_ref_; }
  int detections() const { return detections_; }
  int missed_detections() const { return missed_detections_; }
  int ik_failures() const { return ik_failures_; }

 private:
  PhaseReferences(const Pr2Model& model, WashPhase phase, const JointState& start,
                  const ObjectBox& box, int steps, const ReferenceOptions& options);
  void SolveTarget(const Eigen::Isometry3d& target);
  void Detect();

  const Pr2Model* model_;
  WashPhase phase_;
  int steps_;
  ReferenceOptions options_;
  Eigen::Isometry3d box0_;
  std::array<double, 10> s_obj_ref_{};
  std::vector<ArmVector> fixed_;  // per step
  DirtSource dirt_;
  Eigen::Isometry3d tool_target_ = Eigen::Isometry3d::Identity();
  ArmVector optimized_ref_ = ArmVector::Zero();
  ArmVector approach_ref_ = ArmVector::Zero();  // scrub: above the first press pose
  bool has_approach_ = false;
  bool has_target_ = false;
  std::optional<Eigen::Vector3d> target_point_;
  IkResult last_ik_;
  core::ControlReferences refs_;
  int detections_ = 0, missed_detections_ = 0, ik_failures_ = 0;
  int last_detection_step_ = -1;
  int faucet_on_step_ = 0, faucet_off_step_ = 0;
};

}  // namespace assistopt::robot::washing
