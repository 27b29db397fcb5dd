// The simulated person of the paper's data collection: watches the scene (it sees the
// ground truth: water, dirt, forces, the grasp) and pushes the robot's arm when
//  rinse: the robot is about to splash water (splash share of the last 0.5 s above
//         splash_threshold): pushes the right hand against its motion;
//         a part stays unrinsed (a quadrant below unrinsed_coverage after unrinsed_after
//         seconds of water): pushes the right hand to bring that part under the stream;
//  scrub: the sponge presses too hard (> force_high for too_hard_time): pushes the left
//         hand away from the dish; too lightly (sponge within hover_distance of the
//         surface but below force_low for too_light_time): pushes it onto the dish;
//  both:  the dish is about to drop (grasp slip above drop_fraction of the drop limit):
//         pulls the sponge off the dish while scrubbing, else pushes the right hand up.
// A push is an external force (push_force N, raised-cosine ramps) on the hand body, so
// it reaches the measured efforts through the PD controllers like a real person's push.
// Every push is logged (ground truth p); the driver interface never exposes the log.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "robot/pr2_model.h"
#include "robot/wash_phase.h"

namespace assistopt::robot::sim {


struct PersonOptions {
  bool enabled = true;
  double push_force = 30.0;         // N, peak of a push
  double push_duration = 1.0;       // s, from start to end of a push
  double ramp = 0.15;               // s, raised-cosine ramp at each end
  double cooldown = 1.0;            // s between pushes
  double splash_threshold = 0.12;   // share of hitting rays that splash (last 0.5 s)
  double unrinsed_after = 10.0;     // s of running water before checking coverage
  double unrinsed_coverage = 0.35;  // quadrant coverage below this is "unrinsed"
  double unrinsed_interval = 6.0;   // s between unrinsed checks
  double force_low = 2.0;           // N (same band as the cleaning band)
  double force_high = 15.0;         // N
  double too_hard_time = 0.2;       // s
  double too_light_time = 1.5;      // s
  double hover_distance = 0.03;     // m
  double drop_fraction = 0.5;       // of the grasp's drop slip
  bool IsValid(std::string* error) const;
};

// What the person sees at one instant (filled in by the simulator).
struct PersonView {
  double time = 0;
  WashPhase phase = WashPhase::kIdle;
  bool faucet_on = false;
  double water_time = 0;                                        // s since the faucet opened
  double recent_splash = 0;                                     // splash share over the last 0.5 s
  std::array<double, 4> quadrant_coverage{};                    // DishSurface quadrants
  Eigen::Matrix3d dish_rotation = Eigen::Matrix3d::Identity();  // dish frame in world
  Eigen::Vector3d dish_center = Eigen::Vector3d::Zero();
  Eigen::Vector2d dish_half{0.1, 0.1};  // half depth, half width
  Eigen::Vector3d spout = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_tool_velocity = Eigen::Vector3d::Zero();
  double sponge_force = 0;         // N, normal force sponge-dish
  double sponge_gap = 1;           // m, sponge face above the dish surface
  double grasp_slip_fraction = 0;  // slip / drop slip
  bool dropped = false;
};

struct AssistEvent {
  double begin = 0, end = 0;  // s
  Arm arm = Arm::kRight;
  std::string reason;  // "splash", "unrinsed", "too_hard", "too_light", "drop"
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, world
};

class SimulatedPerson {
 public:
  explicit SimulatedPerson(const PersonOptions& options);
  // Decides at view.time whether to start a push; returns the external force on each
  // hand (world frame, N) at that time.
  void Update(const PersonView& view);
  Eigen::Vector3d Force(Arm arm, double time) const;
  const std::vector<AssistEvent>& events() const { return events_; }
  // Whether a push acts anywhere in (t0, t1].
  bool Active(double t0, double t1) const;

 private:
  void Start(double t, Arm arm, const std::string& reason, const Eigen::Vector3d& dir);

  PersonOptions options_;
  std::vector<AssistEvent> events_;
  double hard_since_ = -1, light_since_ = -1, last_unrinsed_check_ = -1e9;
};

}  // namespace assistopt::robot::sim
