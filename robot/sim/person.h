// The simulated person of the paper's data collection (section 4.2, "Manipulation
// correction with temporary human assistance"). It watches the scene (ground truth:
// water, dirt, forces, the grasp, where the robot's arm is heading) at 10 Hz and, when
// the robot is about to fail, takes hold of a hand and guides it until the situation is
// resolved. A hold is an impedance pull of the tool frame towards a corrective pose,
//   F = K (x* - x) - D v,   M = K_r rotvec(R* R^T) - D_r w,
// applied as a wrench on the hand body, scaled by a raised-cosine onset and release
// ramp and saturated at what one human hand exerts on a PR2 arm (max_force,
// max_moment). The robot keeps tracking its initial trajectory meanwhile (the paper's
// "the robot continues to perform the operation"), so the measured joint angles (u) are
// the compromise between its soft controller and the person.
//
// Rules (each with its correction):
//  rinse  "splash":    splash share of the last 0.5 s > splash_threshold -> level the dish
//                      (R* = current tilt removed) and hold the hand still (damps the sway);
//                      resolved when the recent splash < splash_resolved.
//         "unrinsed":  after unrinsed_after s of water, the largest dry connected region
//                      of the surface exceeds max(unrinsed_region, 1 - water_time /
//                      unrinsed_full_time) of the outline -> move that region towards the
//                      stream (up to unrinsed_shift) and tilt the dish so water runs onto
//                      it; resolved when the region has shrunk to half or below
//                      unrinsed_region / 2.
//  scrub  "too_hard":  sponge force > force_high for too_hard_time -> lift the sponge
//                      along the dish normal until the force is back at force_target;
//                      held through the press until the robot lifts (its commanded
//                      face > lift_gap above the surface) or the force falls below
//                      force_low.
//         "too_light": the robot means to press (its commanded sponge face is within
//                      press_intent of the surface or below it), the sponge is within
//                      contact_gap of the surface and the force stays below force_low for
//                      too_light_time -> press it down (to force_target) and pull it
//                      towards the dirt; held through the press until the robot lifts
//                      (commanded face > lift_gap above the surface) or the force
//                      exceeds force_high.
//  both   "drop":      the grasp is loaded beyond drop_load of its friction limit for
//                      drop_time, or the dish slips faster than drop_slip_rate -> lift and
//                      hold the right hand (support the dish) and, while scrubbing,
//                      relieve the sponge; resolved when the load is below drop_load and
//                      the slip has stopped.
//  scrub, wary (PersonOptions::wary, off by default): once "too_hard" or "too_light" has
//                      fired in a scrub, the person keeps a hand on the sponge arm: at each
//                      later press it takes that rule's hold as soon as the robot means to
//                      press and the sponge is within contact_gap of the dish (no force
//                      condition, no wait), pushing as hard as its last pressure hold
//                      ended, and keeps it until the robot lifts (a force back inside the
//                      band does not end a brace against too_hard).
// A hold lasts at least min_hold and at most timeout seconds; cooldown separates holds.
// The sponge force the person feels is the simulator's windowed mean
// (SimOptions::sponge_force_window), not the contact solver's per-step value.
// Every hold is logged (ground truth p); the driver interface never exposes the log.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "robot/pr2_model.h"
#include "robot/wash_phase.h"

namespace assistopt::robot::sim {

class DishSurface;

struct PersonOptions {
  bool enabled = true;
  // The hold. 50 N is a firm one-handed pull on an arm a person would apply to a robot
  // (quasi-static hand/arm contact in ISO/TS 15066 allows 140-150 N; people guiding a
  // PR2 arm use a few tens of N); 6 N*m twisting the gripper with one hand.
  double max_force = 50.0;      // N, bound on |F| at the tool frame
  double max_moment = 8.0;      // N*m, bound on |M|
  double stiffness = 1500.0;    // N/m, K (saturates 3.3 cm from the target)
  double damping = 60.0;        // N*s/m, D (60 N at 1 m/s: slows a sway)
  double rot_stiffness = 40.0;  // N*m/rad, K_r (saturates 0.24 rad from the target)
  double rot_damping = 2.0;     // N*m*s/rad, D_r
  double onset = 0.2;           // s, raised-cosine ramp when taking hold
  double release = 0.3;         // s, raised-cosine ramp when letting go
  double min_hold = 1.0;        // s, shortest hold
  double timeout = 3.0;         // s, longest hold (the person gives up)
  double cooldown = 1.0;        // s from a release to the next hold
  // Scripted pushes (tests, SimPr2::AddPush): push_force along the event's direction.
  double push_force = 30.0;  // N
  double ramp = 0.15;        // s, raised-cosine ramp of a scripted push
  // Rinse rules.
  double splash_threshold = 0.2;     // share of dish-hitting rays splashed in the last 0.5 s
  double splash_resolved = 0.08;     // share: below this the splash is over
  double unrinsed_after = 6.0;       // s of running water before judging coverage
  double unrinsed_region = 0.12;     // share of the outline: largest dry region allowed at last
  double unrinsed_full_time = 20.0;  // s of water by which only unrinsed_region may stay dry
  double unrinsed_shift = 0.06;      // m, longest move of the dry region towards the stream
  double unrinsed_tilt = 0.25;       // rad, tilt that lets the water run onto the dry region
  // Scrub rules (force band = the cleaning band of SurfaceOptions).
  double force_low = 2.0;       // N
  double force_high = 15.0;     // N
  double force_target = 7.0;    // N, the pressure the person guides to
  double force_gain = 0.012;    // m/(N*s): how fast the person's target moves per N of error
  double too_hard_time = 0.2;   // s above force_high
  double too_light_time = 0.3;  // s below force_low while the robot means to press
  double contact_gap = 0.03;    // m, sponge face within this of the surface: near contact
  double press_intent = 0.003;  // m, commanded face this close (or below): meant to press
  // s the robot has meant to press before the person judges the press light: it lets the
  // arm finish its move down (one 2 Hz command period). 0 = at once (the default before
  // 2026-12-18): then too_light fired 0.33 s after the press command, before the sponge
  // touched (0.00 N; the soft arm takes 0.35-0.9 s to come down 3 cm), at the first press
  // of 75 of 90 taught scrubs.
  double press_settle = 0.5;
  // m, commanded face this far above the surface: the robot lifts, which ends a too_hard or
  // too_light hold. Not press_intent: the person's press moves the soft-held dish down by
  // 5-10 mm, which lifted the commanded gap of a shallow press over press_intent and ended
  // the hold half a second in (measured on the taught scrubs), while a lift is 3 cm.
  double lift_gap = 0.015;
  // s: a too_hard / too_light condition interrupted for at most this long keeps its timer.
  // A sponge sliding over a fork's tines, a spoon or a star's points touches and leaves the
  // dish several times a second; with a strict timer the person never stepped in on such a
  // press (0 holds in 4 fork and spoon scrubs by the 0.45 s person, all failing too light).
  double rule_gap = 0.2;
  double dirt_pull = 20.0;  // N, largest sideways pull towards the dirt (too light)
  // Not in the paper (which leaves the teacher's habits open); false: the reactive person of
  // every result before 2026-12-23. A scrub's press depth is drawn once per trial, so a
  // trial that pressed wrongly once does so at most of its 25 points, and a person who only
  // reacts loses too_hard_time + onset (0.4 s) at each of them: more than the 0.5 s above
  // the band a whole scrub may spend (robot/sim/outcome.h), and a too-light press on a fork
  // is light for the press_settle + too_light_time (0.8 s) of each 2 s press. Measured on
  // the paper config's 90 training scrubs: taught trials failed 24 / 90 vs 28 / 90
  // uncorrected (black bowl 5 / 10 both), p_true 9.2%; wary: 3 / 90, p_true 28.3%
  // (results/robot/wary_data).
  bool wary = false;
  // Drop rule.
  double drop_load = 0.9;        // of the grasp's friction limit
  double drop_time = 0.2;        // s above drop_load
  double drop_slip_rate = 0.05;  // of the drop slip per s (2 mm/s for a 4 cm drop slip)
  double drop_lift = 0.02;       // m, the person lifts the dish by this
  double relieve = 0.02;         // m, and the sponge off the dish by this
  bool IsValid(std::string* error) const;
};

// The largest 4-connected region of dry outline cells of a dish surface.
struct DryRegion {
  double share = 0;                                  // cells / outline cells
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // dish frame, m
};
DryRegion LargestDryRegion(const DishSurface& surface);

// What the person sees at one instant (filled in by the simulator, or by a test).
struct PersonView {
  double time = 0;
  WashPhase phase = WashPhase::kIdle;
  bool faucet_on = false;
  double water_time = 0;                                        // s since the faucet opened
  double recent_splash = 0;                                     // splash share over the last 0.5 s
  double coverage = 0;                                          // share of the surface wetted
  DryRegion dry;                                                // largest dry region
  Eigen::Matrix3d dish_rotation = Eigen::Matrix3d::Identity();  // dish frame in world
  Eigen::Vector3d dish_center = Eigen::Vector3d::Zero();
  Eigen::Vector2d dish_half{0.1, 0.1};  // half depth, half width
  Eigen::Vector3d spout = Eigen::Vector3d::Zero();
  std::array<Eigen::Isometry3d, 2> tool{Eigen::Isometry3d::Identity(),
                                        Eigen::Isometry3d::Identity()};  // by Arm, world
  Eigen::Vector3d right_tool_velocity = Eigen::Vector3d::Zero();
  bool has_dirt = false;                                  // dirt left (cells above 0.3)
  Eigen::Vector2d dirt_center = Eigen::Vector2d::Zero();  // dish frame
  double sponge_force = 0;                                // N, normal force sponge-dish
  double sponge_gap = 1;  // m, sponge face above the dish surface (1: not over the dish's box)
  // m, same for the commanded left-arm target over the dish where the commanded right arm
  // holds it (the intent; 1: not over the box)
  double commanded_gap = 1;
  double grasp_load = 0;           // friction-ellipse use of the grasp, max since the last view
  double grasp_slip_fraction = 0;  // slip / drop slip (accumulated)
  double slip_rate = 0;            // d(grasp_slip_fraction)/dt over the last 0.5 s, 1/s
  bool dropped = false;
};

struct AssistEvent {
  double begin = 0;                                      // s
  double end = std::numeric_limits<double>::infinity();  // s, end of the release (inf: holding)
  Arm arm = Arm::kRight;
  std::string reason;  // "splash", "unrinsed", "too_hard", "too_light", "drop" (or a test's)
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // scripted pushes: unit, world
};

struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N, world, at the tool frame
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N*m, world
};

class SimulatedPerson {
 public:
  explicit SimulatedPerson(const PersonOptions& options);
  // Decides at view.time whether to take hold, update the corrective target or let go.
  void Update(const PersonView& view);
  // The person's wrench on a hand at time t, given the tool frame's pose and velocity.
  Wrench Guide(Arm arm, double t, const Eigen::Isometry3d& tool, const Eigen::Vector3d& v,
               const Eigen::Vector3d& w) const;
  // A scripted push (tests): push_force along e.direction over [e.begin, e.end].
  void AddPush(const AssistEvent& e);
  // Holds and pushes, in order of their start.
  const std::vector<AssistEvent>& events() const { return events_; }
  // Whether the person acts on the robot anywhere in (t0, t1].
  bool Active(double t0, double t1) const;
  // Whether a hold is in progress (taken, not yet released).
  bool holding() const { return hold_.active; }
  const std::string& hold_reason() const { return hold_.reason; }

 private:
  struct Target {
    bool on = false;
    bool normal_only = false;  // only along `normal` (the sponge presses), else full pose
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d lateral = Eigen::Vector3d::Zero();  // extra pull (N), normal_only
  };
  struct Hold {
    bool active = false;
    std::string reason;
    double begin = 0, released = -1;  // released: start of the release ramp
    double offset = 0;                // m along the normal (sponge rules)
    double start_dry_share = 0;
    bool bracing = false;  // taken by the wary person at a press (PersonOptions::wary)
    std::array<Target, 2> target;
    int event[2] = {-1, -1};  // events_ index per arm
  };

  bool Trigger(const PersonView& v);
  void Take(const PersonView& v, const std::string& reason);
  void Retarget(const PersonView& v);
  bool Resolved(const PersonView& v) const;
  void Let(double t);
  double Scale(double t) const;

  PersonOptions options_;
  std::vector<AssistEvent> events_;
  std::vector<AssistEvent> scripted_;
  Hold hold_;
  double last_release_end_ = -1e9;
  // The pressure rule that last fired in this scrub ("" before any): what a wary person
  // braces against at the next press (PersonOptions::wary).
  std::string wary_of_;
  double wary_offset_ = 0;  // m: the pressure offset the last pressure hold ended with
  double hard_since_ = -1, light_since_ = -1, load_since_ = -1, intent_since_ = -1;
  double hard_last_ = -1, light_last_ = -1, load_last_ = -1, intent_last_ = -1;  // last views
};

}  // namespace assistopt::robot::sim
