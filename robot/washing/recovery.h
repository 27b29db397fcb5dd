// Abort and recovery (paper section 4.3: when the model predicts the robot will need
// help, it stops, places the dish in the sink, returns to the initial pose and starts
// over), on any Pr2Driver; robot-side only (no simulator header).
//
// 1. Collision model (WorkspaceGeometry, base_footprint): the sink basin (floor and four
//    walls as boxes), the counter around it (four slabs, top at the rim), the faucet
//    (post, spout and handle as capsules) and, added at planning time, the other arm (upper arm,
//    forearm and gripper as capsules from Pr2Model::JointFrames at its current angles).
//    The moving arm is three capsules along its links (ArmCapsules) plus the held dish as
//    a box at the tool. Tests: capsule-box (exact, by a golden-section search of the
//    convex segment-to-box distance), capsule-capsule (closest points of two segments),
//    box-box (separating axes, one box grown by the margin); a pair collides when its
//    distance is below the clearance margin. Self-collision of the moving arm and the
//    robot's own base/torso are not modelled.
// 2. Joint-space planning with OMPL (PlanJointPath): RealVectorStateSpace over the 7
//    joints with the arm's position limits; the continuous joints (forearm_roll,
//    wrist_roll) bounded to start +- continuous_window. StateValidityChecker = the
//    collision model; OMPL checks motions every check_step rad; RRTConnect for at most
//    max_iterations (or PRM* for max_seconds); PathSimplifier::simplifyMax; then every segment of
//    the returned path is re-checked every check_step (0.01 rad) by this code. Seeding:
//    ompl::RNG::setSeed(seed) is called before the planner's RNGs exist, so a seed gives the same
//    plan. OMPL's caveat: the seed is process-global and seeds the generator of every later RNG
//    instance; once an RNG has been made, OMPL logs "Random number generation already started"
//    (silenced here), but the seed generator is reset all the same, so the same seed still gives
//    the same sequence as long as the same objects are created in the same order. PlanJointPath
//    serialises itself (a process-wide lock), so threads may call it; each plan is seeded anew.
//    RRTConnect's budget is an iteration count, so a plan does not depend on the machine's load; a
//    plan that ends on a time limit (PRM*, max_iterations = 0, or the safety timeout) is not
//    reproducible.
// 3. PlaceDishAndReturn: a place pose low over the basin floor (the dish box's lowest
//    corner place_height = 4 cm above the floor, inside the walls), found by IK over a
//    grid of dish positions (4 cm), yaws (current +- 6 x 15 deg) and upper-arm-roll warm
//    starts, the first collision-free one whose straight lift is also clear wins; a
//    planned path there with the dish attached, executed through CommandArm at the 2 Hz
//    stream (waypoints time-parameterised at speed_fraction of the velocity limits, every
//    waypoint a command point so the tracked path is the checked one), the gripper
//    opened only once there, a straight 8 cm lift, then a planned return to the given
//    initial pose (the placed dish an obstacle).
//    Level first, then tilted: the grasp fixes the dish in the gripper's plane, so a level
//    dish needs a level gripper at the dish's height, i.e. wrist, fingers and dish in one
//    horizontal line of 0.18 + depth - 0.015 m (0.41 m for the 24.5 cm plate) below the
//    rim, plus the forearm clearing the front wall. The 40 x 44 cm basin leaves no
//    collision-free level pose for the default plate with these capsules (none in 2990 IK
//    solves at a 5 mm margin; none up to 0.5 rad in 10260), so the search tilts the dish about the
//    gripper's y (far edge down) in tilt_step up to max_tilt; the default scene needs 0.6 rad.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "robot/ik.h"
#include "robot/pr2_driver.h"
#include "robot/washing/trajectories.h"

namespace assistopt::robot::washing {

// An oriented box: centre and axes in `pose`, half extents along them (m).
struct CollisionBox {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

// A capsule: the points within `radius` of the segment a-b (m).
struct CollisionCapsule {
  std::string name;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0;
};

// The sink as built (numbers of robot/sim/scene.{h,cc}'s SinkLayout and walls, so map and
// simulator agree; compared by a test). The counter is not in the simulator: it is the
// map's conservative addition (slabs at rim height around the basin).
struct BasinDimensions {
  Eigen::Vector2d center{0.62, -0.06};  // inner centre, xy (SinkLayout::basin_center)
  Eigen::Vector2d half{0.20, 0.22};     // inner half extents (a 40 x 44 cm basin)
  double rim_z = 0.74;                  // top of the walls
  double floor_z = 0.52;                // floor surface
  double wall = 0.02;                   // half thickness of walls and floor (scene.cc)
  double counter_width = 0.25;          // m of counter beyond the walls: back and sides
  double counter_front = 0.02;          // in front (the robot's base stands against it)
  double counter_thickness = 0.04;      // slab below the rim
  double post_offset = 0.05;            // faucet post at the back inner wall + this (x)
  double post_radius = 0.015;           // faucet post capsule (scene.cc)
  double spout_radius = 0.012;          // spout capsule (scene.cc)
  bool IsValid(std::string* error) const;
};

struct WorkspaceGeometry {
  WorkspaceGeometry() = default;
  // Basin floor and walls, counter, faucet post (from the rim up to spout.z + 0.03) and
  // spout (to spout + 0.015 z), as in scene.cc. Throws std::invalid_argument on bad
  // dimensions.
  WorkspaceGeometry(const SinkGeometry& sink, const BasinDimensions& basin);

  BasinDimensions basin;
  std::vector<CollisionBox> boxes;
  std::vector<CollisionCapsule> capsules;

  // Adds `arm`'s capsules at angles q (e.g. the other arm), names "<prefix>_<link>".
  void AddArm(const Pr2Model& model, Arm arm, const ArmVector& q, const std::string& prefix);
  // True when p lies inside the basin's inner volume (floor to rim).
  bool InsideBasin(const Eigen::Vector3d& p) const;
};

// Capsule radii of the moving arm (m; the simulator's link geoms, scene.cc LinkGeoms).
struct ArmShape {
  double upper_arm_radius = 0.06;  // upper_arm_roll frame, 0.4 m along x
  double forearm_radius = 0.045;   // forearm_roll frame, 0.321 m along x
  double gripper_radius = 0.035;   // wrist_roll origin to the tool point (palm and fingers)
  bool IsValid(std::string* error) const;
};

// upper arm, forearm, gripper at q.
std::vector<CollisionCapsule> ArmCapsules(const Pr2Model& model, Arm arm, const ArmVector& q,
                                          const ArmShape& shape = {},
                                          const std::string& prefix = "arm");

// Distances (m, 0 when overlapping) and the margin test.
double SegmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const CollisionBox& box);
double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);
bool CapsuleBoxCollide(const CollisionCapsule& c, const CollisionBox& box, double margin);
bool CapsuleCapsuleCollide(const CollisionCapsule& c, const CollisionCapsule& d, double margin);
bool BoxBoxCollide(const CollisionBox& a, const CollisionBox& b, double margin);

// The moving arm with an optional held object (a box fixed in the tool frame).
struct MovingArm {
  Arm arm = Arm::kRight;
  ArmShape shape;
  bool holding = false;
  Eigen::Isometry3d tool_to_object = Eigen::Isometry3d::Identity();
  Eigen::Vector3d object_half = Eigen::Vector3d::Zero();
};

// First collision of the moving arm at q with the workspace ("" when none; else
// "<part> - <obstacle>").
std::string FindCollision(const Pr2Model& model, const MovingArm& moving, const ArmVector& q,
                          const WorkspaceGeometry& world, double margin);

enum class PlannerKind { kRrtConnect, kPrmStar };

struct PlanOptions {
  PlannerKind planner = PlannerKind::kRrtConnect;
  // RRTConnect's budget: evaluations of its termination condition (about one per tree
  // extension; a plan here takes 300-13000, ~11000 a second on this VM with both cores busy).
  // A count, not a time: a plan that ran out of a time limit depended on the machine's load
  // (two of 360 validation episodes found "no path within 2 s" while CI shared the cores, and
  // placed and returned without it). 0: the time limit below instead (max_seconds).
  long max_iterations = 50000;
  double max_seconds = 2.0;         // s, PRM*'s planning time (it uses all of it), and
                                    // RRTConnect's limit when max_iterations = 0
  double timeout_seconds = 60.0;    // s, wall-time safety of an iteration-bounded plan
  double clearance = 0.01;          // m, collision margin of every pair
  double check_step = 0.01;         // rad, motion and dense re-check resolution
  double continuous_window = M_PI;  // rad, continuous joints bounded to start +- this
  double range = 0.0;               // rad, RRTConnect step (0: OMPL's default, 0.2 extent)
  bool simplify = true;             // PathSimplifier::simplifyMax
  unsigned int seed = 1;            // ompl::RNG::setSeed (0 is not allowed by OMPL)
  bool IsValid(std::string* error) const;
};

struct PlanResult {
  bool ok = false;
  std::vector<ArmVector> waypoints;  // start first, goal last (continuous joints unwrapped)
  double length = 0;                 // rad, sum of joint-space segment norms
  double seconds = 0;                // wall time of planning + simplification + re-check
  std::string message;
};

// Plans a collision-free joint path start -> goal for moving.arm. Throws
// std::invalid_argument on bad options or non-finite angles; planning failures (start or
// goal in collision or out of limits, no path in time, dense re-check failure) come back
// as ok = false with a message.
PlanResult PlanJointPath(const Pr2Model& model, const MovingArm& moving, const ArmVector& start,
                         const ArmVector& goal, const WorkspaceGeometry& world,
                         const PlanOptions& options = {});

// A measured arm state as a plan's start. An arm held against a joint limit reads a little
// past it (the servo under load: 1.1e-4 rad past r_wrist_flex's -2.18 after a scrub press),
// and PlanJointPath refuses such a start (116 of the 170 failed sponge retracts of the
// 2026-12-17 ablation). Within kMeasuredLimitOvershoot of the limits the start is clamped
// into them (the first waypoint then moves the arm by that much); farther out it is
// returned unchanged and the planner refuses it.
constexpr double kMeasuredLimitOvershoot = 0.01;  // rad
ArmVector PlanningStart(const Pr2Model& model, Arm arm, const ArmVector& measured);

// First state along the piecewise-linear path (every `step` rad) that collides; -1 when
// none. `message` gets the pair.
int DenseCheck(const Pr2Model& model, const MovingArm& moving,
               const std::vector<ArmVector>& waypoints, const WorkspaceGeometry& world,
               double margin, double step, std::string* message = nullptr);

// Times of the waypoints (s, first 0) so that every joint stays within speed_fraction of
// its velocity limit on each straight segment.
std::vector<double> TimeParameterise(const Pr2Model& model, Arm arm,
                                     const std::vector<ArmVector>& waypoints,
                                     double speed_fraction);

struct RecoveryOptions {
  Arm arm = Arm::kRight;       // the arm holding the dish
  double place_height = 0.04;  // m, dish bottom above the basin floor at release
  double wall_margin = 0.02;   // m, the dish's footprint this far inside the inner walls
  double grid_step = 0.04;     // m, place-position grid around the basin centre
  double yaw_step = 0.2618;    // rad (15 deg), place yaws around the current one ...
  int yaw_steps = 6;           // ... +- this many steps
  double max_tilt = 0.6;       // rad, largest tilt of the dish (far edge down) when level
  double tilt_step = 0.1;      // ... does not fit; level (0) is tried first
  int max_ik_solves = 2000;    // IK budget of the place-pose search
  // Upper-arm-roll offsets (rad) of the IK warm starts per candidate (0: current angles).
  std::vector<double> elbow_rolls{0.0, -0.6, 0.6, -1.2, 1.2};
  double lift = 0.08;            // m, straight lift of the tool after releasing
  double speed_fraction = 0.2;   // of the velocity limits (the cubic peaks at 1.5x); slow
                                 // enough that the soft-joint arm (gain_scale 0.3) tracks the
                                 // checked path (0.4 let the forearm touch a basin wall)
  double period = 0.5;           // s, the 2 Hz command stream
  double settle = 0.5;           // s, wait at the place pose before and after opening
  double goal_tolerance = 0.03;  // rad, max |q - initial| at the end
  PlanOptions plan;
  ArmShape shape;
  IkOptions ik;
  bool IsValid(std::string* error) const;
};

struct RecoveryReport {
  bool ok = false;
  int waypoints = 0;   // planned waypoints, both paths
  double seconds = 0;  // driver clock from start to back at the initial pose
  std::string message;
  bool collision_free_plan = false;     // both plans passed the dense re-check
  double plan_seconds = 0;              // wall time of both plans
  double search_seconds = 0;            // wall time of the place-pose search (IK)
  double path_length = 0;               // rad, both paths
  int commands = 0;                     // CommandArm calls
  int clamped_commands = 0;             // ... that CommandArm clamped (position or velocity)
  double release_height = -1;           // m, recognised box's lowest corner above the floor
  double final_error = -1;              // rad, max |q - initial| at the end
  ArmVector place = ArmVector::Zero();  // the place pose (joint angles)
  double place_tilt = 0;                // rad, tilt of the dish at the place pose
};

// Places the held dish in the basin and returns moving arm to `initial` (its angles);
// the other arm is an obstacle at its current angles, the dish a box from GetObjectBox.
// Throws std::invalid_argument on bad options; everything else is a report.
RecoveryReport PlaceDishAndReturn(Pr2Driver& driver, const RecoveryOptions& options,
                                  const WorkspaceGeometry& world, const ArmVector& initial);

// Moves `moving.arm` (e.g. the sponge hand, which may rest on the dish) out of the way and
// back to `goal`: a straight lift of the tool by options.lift (not collision-checked: it
// leaves the contact), then a planned path with the other arm and the dish it holds (from
// GetObjectBox) as obstacles, executed like PlaceDishAndReturn's. Throws
// std::invalid_argument on bad options or a non-finite goal; failures are a report.
RecoveryReport RetractArm(Pr2Driver& driver, const MovingArm& moving, const ArmVector& goal,
                          const RecoveryOptions& options, const WorkspaceGeometry& world);

// Turns the water off with the faucet hand (left), as the rinse's fixed trajectory does at
// its end: PlanFaucet's visit from `rest` (move_steps per move), one CommandArm per period,
// SetFaucet(false) after the first at-handle step and again after the second if refused; the
// hand ends at `rest`. An aborted rinse leaves the water running (the hand is elsewhere);
// placing the dish under a running tap splashes and brings the person in. True when the
// water is off (or the driver reports the switch done); `message` says why not.
bool ShutFaucet(Pr2Driver& driver, const SinkGeometry& sink, const ArmVector& rest, double period,
                int move_steps, const IkOptions& ik, std::string* message);

}  // namespace assistopt::robot::washing
