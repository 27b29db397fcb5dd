// Inverse kinematics of a PR2 tool frame with Ceres (how u_ref is made: "joint
// angles solved by IK at the tip of the gripper relative to the target point").
//
// Solves  min_q  w_p^2 |p(q) - p*|^2 + w_o^2 |log(R(q) R*^T)|^2   s.t. lower <= q <= upper
// by Levenberg-Marquardt from the warm start q0 (the current angles), with
// seeded random restarts inside the limits when the warm start does not converge.
// Continuous joints are unbounded during the solve and unwrapped next to q0 after.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "robot/pr2_model.h"

namespace assistopt::robot {

struct IkOptions {
  double position_weight = 1.0;         // w_p, 1/m
  double orientation_weight = 0.3;      // w_o, 1/rad (0: position only)
  double position_tolerance = 1e-3;     // m: success if |p - p*| below this
  double orientation_tolerance = 1e-2;  // rad: success if |log(R R*^T)| below this
  int max_iterations = 100;             // Ceres iterations per start
  int max_restarts = 8;                 // random starts after the warm start fails
  // w_q, 1/rad: adds the residual w_q (q - q_warm), so among the solutions of the redundant
  // 7-dof arm the one nearest the warm start wins (0: off). A tracked trajectory needs it:
  // without it the forearm and wrist rolls, redundant near a straight wrist, jumped by up
  // to 1 rad between consecutive 2 Hz targets of the taught rinse (p99 1.07 rad), and a
  // model trained on those targets predicted such jumps and shook the dish out of the hand.
  // The solve with the prior picks the branch; a second solve without it, from there, meets
  // the tolerances.
  double warm_start_weight = 0.0;
  unsigned long long seed = 1;  // seed of the restarts
  bool IsValid(std::string* error) const;
};

enum class IkStatus { kSuccess, kUnreachable };
const char* ToString(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::kUnreachable;
  ArmVector q = ArmVector::Zero();  // best solution found (within the joint limits)
  double position_error = 0;        // m
  double orientation_error = 0;     // rad
  int starts = 0;                   // 1 + restarts used
  int iterations = 0;               // Ceres iterations over all starts
  double seconds = 0;
  std::string message;
  bool ok() const { return status == IkStatus::kSuccess; }
};

// Throws std::invalid_argument on invalid options or a non-finite target / warm start.
IkResult SolveIk(const Pr2Model& model, Arm arm, const Eigen::Isometry3d& target,
                 const ArmVector& warm_start, const IkOptions& options = {});

}  // namespace assistopt::robot
