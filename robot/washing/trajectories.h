// The washing task's geometric initial trajectories (paper section 4, "Initial
// Trajectory Generation Method"), run at 2 Hz against any Pr2Driver and recorded as a
// core::Episode in core::Layout::Washing() order: s = (14 efforts, 10 box numbers),
// u = 14 measured joint angles, p = ground-truth assistance (from the hooks; 0 on the
// robot, where the torque-change labeller makes p).
//
// Rinse: the right hand carries the dish under the spout and sways it,
//   box pose = (spout - below * z + sway(t), Rz(yaw0) Rx(roll(t)) Ry(pitch(t))),
//   roll(t) = A_r sin(2 pi f t + phi_r) + N(0, noise), pitch(t) likewise, tool target =
//   box target * (tool-to-box at the start)^-1; the left hand follows a fixed trajectory
//   to the faucet handle, turns the water on, waits aside, returns and turns it off.
// Scrub: the right hand holds still; the left hand (sponge) visits random points of the
//   far half of the box's upper surface (approximated by a rectangle), for each: hover,
//   press by a random depth while sliding in a small circle, lift.
// Every target goes through Ceres IK warm-started at the last solution (u_ref).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/layout.h"
#include "robot/ik.h"
#include "robot/pr2_driver.h"
#include "robot/wash_phase.h"

namespace assistopt::robot::washing {

// What the robot knows of the sink (from its map), base_footprint.
struct SinkGeometry {
  Eigen::Vector3d spout{0.62, -0.08, 1.06};
  Eigen::Vector3d handle{0.70, 0.10, 1.08};
};

// Only a simulator provides these; on the robot they stay empty.
struct WashingHooks {
  std::function<void(WashPhase phase)> on_phase;
  std::function<double(double t0, double t1)> assistance;  // ground-truth p over (t0, t1]
  // Ground truth for grading only: the largest |force| (N) and |moment| (N m) of the
  // person's hand on the robot over (t0, t1].
  std::function<Eigen::Vector2d(double t0, double t1)> assistance_wrench;
};

struct RinseOptions {
  int steps = 80;                            // paper: 80 steps for rinsing
  double period = 0.5;                       // s (2 Hz)
  double below_spout = 0.17;                 // m, dish centre under the spout
  double roll_min = 0.15, roll_max = 0.6;    // rad, sway amplitude A_r ~ U(min, max)
  double pitch_min = 0.1, pitch_max = 0.45;  // rad, A_p
  double freq_min = 0.08, freq_max = 0.2;    // Hz
  double sway_xy = 0.01;                     // m, horizontal sway amplitude, plus
  double sway_fraction = 0.5;       // of the box's half size (brings each part under the stream)
  double sway_fraction_min = 0.05;  // per trial sway_fraction ~ U(min, sway_fraction)
  double noise = 0.04;              // rad, std of the added normal noise
  int approach_steps = 4;           // steps to bring the dish under the spout
  int faucet_move_steps = 3;        // periods of the left hand's move rest <-> faucet (fewer
                                    // only when steps < 8 + 4 * this)
  unsigned long long seed = 1;
  std::string object;  // recorded in the episode
  int frames = 4;      // camera frames kept (evenly spaced)
  // Efforts kept per step from the joint-state stream (EpisodeRecord::sampled_effort): 1 =
  // only the step's own (the paper's 2 Hz); K in 2..kMaxEffortSamples: K evenly spaced samples
  // of its period.
  int effort_samples = 1;
  // IkOptions::warm_start_weight of every target's IK: consecutive targets stay on one
  // branch of the redundant arm (no roll jumps in the taught data).
  double ik_warm_start_weight = 0.02;
  // Exploration noise on the optimised arm's commanded joints (not in the paper; issue 11, the
  // toy game's fix, toy2d/control.h): an AR(1) offset e_t = rho e_{t-1} + std sqrt(1 - rho^2)
  // N(0, 1) per joint added to each command after its IK (the IK's warm start stays the
  // noiseless solution), from its own random stream (seed * 7919 + 17), so the data show controls
  // away from the geometric ones and what the person does about them. 0: off (the default).
  double explore_std = 0.0;          // rad
  double explore_correlation = 0.8;  // rho in [0, 1)
  bool IsValid(std::string* error) const;
};

// The bounds of RinseOptions / ScrubOptions::explore_std (0-0.5 rad) and explore_correlation
// ([0, 1)); false with a message naming the value otherwise.
bool ExplorationIsValid(double std, double correlation, std::string* error);

struct ScrubOptions {
  int steps = 150;                // paper: 150 steps for scrubbing
  double period = 0.5;            // s
  int steps_per_point = 6;        // hover, 4 x press/slide, lift
  int approach_steps = 3;         // first steps: above the first point at approach_height
  double approach_height = 0.12;  // m
  double hover = 0.03;            // m above the surface
  // Press depth below the surface: a per-trial centre ~ U(press_min, press_max) (how firmly
  // this trial scrubs: the shallow end is too light on the soft-jointed arm, the deep
  // end presses hard) plus, per point, U(-press_spread, press_spread).
  double press_min = 0.002, press_max = 0.025;  // m
  double press_spread = 0.006;                  // m
  double slide_radius = 0.015;                  // m
  double region = 0.7;               // share of the box's depth/width the points are drawn from
  double floor_thickness = 0.004;    // m: upper surface = box bottom + this
  double sponge_face = 0.04;         // m: sponge face at left tool + x * this
  double sponge_half_extent = 0.03;  // m: points stay this far inside the region
  unsigned long long seed = 1;
  std::string object;
  int frames = 4;
  int effort_samples = 1;              // as RinseOptions
  double ik_warm_start_weight = 0.02;  // as RinseOptions
  double explore_std = 0.0;            // rad, as RinseOptions (the sponge arm)
  double explore_correlation = 0.8;
  bool IsValid(std::string* error) const;
};

struct EpisodeRecord {
  core::Episode episode;
  std::vector<RgbImage> frames;
  std::vector<int> frame_steps;
  std::vector<double> times;                         // s, driver clock of each row
  JointVector start_position = JointVector::Zero();  // measured angles before the first command
  JointVector start_effort = JointVector::Zero();    // measured efforts before the first command
  std::array<double, 10> start_box{};                // object box before the first command
  std::vector<JointVector> commands;  // latest joint targets sent (after clamping) at each row
  // T x 14 K when effort_samples = K > 1 (else empty): row t holds the efforts at the K
  // instants t_{t-1} + i (t_t - t_{t-1}) / K, i = 1..K, joints 0..13 for each i in turn.
  Eigen::MatrixXd sampled_effort;
  // T x 2 from WashingHooks::assistance_wrench (empty without that hook): per row the person's
  // largest |force| (N) and |moment| (N m) over its period.
  Eigen::MatrixXd person_wrench;
  int ik_failures = 0;
  int clamped_commands = 0;
  int faucet_failures = 0;   // SetFaucet calls that did not toggle the faucet
  int refused_commands = 0;  // CommandArm refusals (nothing sent; the arm held its target)
  std::string last_refusal;  // the driver's reason for the last refusal or failed toggle
  double ik_seconds = 0;     // total IK time
};

// Throws std::invalid_argument on bad options and std::runtime_error when the driver
// refuses the state or the box (at the start or at a step). Episode outcome:
// "completed"; "commands_refused" when CommandArm refused any command; rinse:
// "faucet_failed" when the water never came on or was not turned off.
EpisodeRecord RunRinse(Pr2Driver& driver, const SinkGeometry& sink, const RinseOptions& options,
                       const WashingHooks& hooks = {});
EpisodeRecord RunScrub(Pr2Driver& driver, const ScrubOptions& options,
                       const WashingHooks& hooks = {});

// The left hand's fixed rinse trajectory (the faucet hand), one joint target per 2 Hz step,
// shared by the initial trajectory (RunRinse) and the washing controller's fixed arm
// (PhaseReferences::Rinse), so the model sees at run time the motion it was taught with:
// rest -> just before the handle in `move` steps (joint-space interpolation of the IK
// solutions; one 0.5 s move saturated shoulder_pan at its 30 N m limit), two steps at the
// handle (the water is toggled after the first of them, retried after the second), one step
// back before it, home in `move` steps; the same again at the end to turn the water off.
// Short rinses shrink `move` (2 (2 move + 4) steps are needed). IK: near the handle warm-started
// at `rest`, at the handle warm-started there (seeds ik.seed * 1000 + 500, + 1).
struct FaucetPlan {
  std::vector<ArmVector> targets;  // per step
  int on_step = 0, off_step = 0;   // steps after whose command the water is switched
  int ik_failures = 0;
};
FaucetPlan PlanFaucet(const Pr2Model& model, const ArmVector& rest, const SinkGeometry& sink,
                      int steps, int move_steps, const IkOptions& ik);

// Box pose as an isometry (position, orientation) and back.
Eigen::Isometry3d BoxPose(const ObjectBox& box);

}  // namespace assistopt::robot::washing
