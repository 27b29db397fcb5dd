// The simulated PR2 behind Pr2Driver: MuJoCo 2.2.2 on the scene of scene.h.
//
// Per physics step (timestep dt):
//  - each arm tracks its latest command like the JointTrajectoryActionController: a
//    cubic from the desired position at command time to the target over the duration
//    (a new command replaces the rest), PID with the PR2 gains and i_clamp,
//    tau_pid = Kp e + Kd (qd_des - qd) + clamp(Ki int e), clamped to the effort limits;
//  - applied joint torque = tau_pid + CB(q), CB = counterbalance .* G_arm(q) (a passive
//    spring carrying that fraction of the bare arm's gravity; notes 1.6);
//  - the dish is held by a friction grasp: a 6-D spring-damper from the gripper tool
//    frame (times the grasp offset) to the dish, whose wrench at the fingers is limited
//    by the ellipse (|F|/F_max)^2 + (|T|/T_max)^2 <= 1; beyond it the grasp offset
//    slides (the dish slips in the hand) and past drop_slip the dish falls;
//  - the simulated person's push is an external force on the hand;
//  - water rays, sponge contacts, dirt and coverage update (dish_surface.h).
// Published /joint_states at 1/state_period Hz: qpos, qvel, effort = tau_pid + noise,
// i.e. the actuator torque minus what the counterbalance carries, as on the robot;
// continuous joints (unlimited hinges) report the accumulated angle, as the robot does.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "robot/pr2_driver.h"
#include "robot/sim/dish_surface.h"
#include "robot/sim/person.h"
#include "robot/sim/scene.h"

namespace assistopt::robot::sim {

// How the grasp spring's force is computed each physics step.
//  explicit: from the current deflection and velocities (keep frequency * timestep below
//            ~0.15; a light dish is held as softly as its mass makes k = m w^2);
//  implicit: backward Euler on the dish's motion relative to the held pose (the force that
//            brings the dish to where the spring would have it after the step, given the
//            hand's motion), stable at any stiffness, so the stiffness floors below can hold
//            a 30 g spoon as firmly as a plate: the fingers' pads, not the dish's mass,
//            decide how much a press makes the dish yield.
enum class GraspIntegration { kExplicit, kImplicit };

struct GraspOptions {
  double grip_depth = 0.015;    // m: fingers reach this far over the dish edge
  double frequency = 40.0;      // rad/s: natural frequency of the grasp spring (translation);
                                // explicit, so keep frequency * timestep below ~0.15
  double rot_frequency = 60.0;  // rad/s: rotation
  double damping_ratio = 0.7;
  GraspIntegration integration = GraspIntegration::kExplicit;
  // Floors on the spring (implicit only): translation N/m, rotation N m/rad about every
  // axis. 0 = the mass-scaled spring alone (k = m w^2, K = I wr^2).
  double min_stiffness = 0.0;
  double min_rot_stiffness = 0.0;
  double max_force = 40.0;     // N: mu * grip force at the fingers (mu 0.5, ~80 N grip)
  double max_torque = 4.0;     // N*m at the fingers (friction moment of the finger pads)
  double drop_slip = 0.04;     // m of accumulated slip before the dish falls
  double drop_rotation = 0.6;  // rad of accumulated slip rotation before it falls
  bool IsValid(std::string* error) const;
};

struct WaterOptions {
  int rays = 24;                 // rays per cast
  double period = 0.02;          // s between casts
  double stream_radius = 0.008;  // m
  double exit_speed = 1.0;       // m/s at the spout
  bool IsValid(std::string* error) const;
};

// Random streams. "Which object" is SimOptions::object, "which trial" the seeds; the
// trajectory's random element has its own seed (RinseOptions/ScrubOptions::seed).
//  scene:      dirt layout, the dish's grasp pose, water-ray sampling and spray;
//  perception: effort noise, object-box noise (the camera's stream derives from it too).
// A stream seed of 0 derives it from `seed` with StreamSeed(seed, kScene / kPerception),
// so the old single `seed` still sets every stream, each different.
enum class SimStream : unsigned long long {
  kScene = 0x5CE4E5EEDULL,
  kPerception = 0x9E7CE97ULL,
  kCamera = 0xCA3E7AULL,
};
// SplitMix64 of seed ^ stream: independent-looking streams from one seed.
unsigned long long StreamSeed(unsigned long long seed, SimStream stream);

// When the sponge counts as over the dish (its gap to the surface is measured; otherwise the
// gap reads 1 m: the person's rules and the press timers treat it as off the dish).
//  center:    the sponge face's centre is inside the dish's box (the default before
//             2026-12-18);
//             on the 2-3 cm wide cutlery a 1.5 cm slide takes the centre off the box while
//             the 9 x 6 cm sponge still presses the fork, so "means to press" flickered
//             every step and a settled press judgement never came (measured: 0 pushes in 10
//             fork scrubs, every one too light);
//  footprint: the centre is within the box grown by the sponge face's smaller half extent
//             (the default).
enum class SpongeOver { kCenter, kFootprint };

struct SimOptions {
  // Master seed; the scene (dirt, grasp jitter, water) and perception (efforts, box,
  // camera) streams derive from it, so images and boxes never change physics.
  unsigned long long seed = 1;             // master seed: derives the streams left at 0
  unsigned long long scene_seed = 0;       // 0: StreamSeed(seed, kScene)
  unsigned long long perception_seed = 0;  // 0: StreamSeed(seed, kPerception)
  double grasp_jitter = 0.004;             // m, uniform +- jitter of the grasp offset (scene)
  double grasp_yaw_jitter = 0.08;          // rad, uniform +- yaw of the dish in the hand (scene)
  std::string object = "round_plate";      // DishTable() name
  SceneOptions scene;  // time step, sink layout, sponge, head camera (scene.camera);
                       // scene.dish is set from object
  ArmVector counterbalance =
      (ArmVector() << 0, 0.95, 0.95, 0, 0, 0, 0).finished();  // fraction of G
  // "Soft joints" (paper section 4.2: direct teaching works because the joints yield):
  // per-joint factor on the pr2_arm_controllers.yaml P, I and D gains (i_clamp stays in
  // N*m). 1 = the stock controller.
  ArmVector gain_scale = ArmVector::Constant(0.3);
  double effort_noise = 0.1;          // N*m, std of the published effort
  double state_period = 0.01;         // s (100 Hz /joint_states)
  double box_noise_position = 0.002;  // m, std of the recognised box centre
  double box_noise_angle = 0.01;      // rad
  // m, std of the recognised box's depth/width/height (a point-cloud fit misjudges the
  // extent by a few mm, more than the centre); sizes are kept >= 1 mm.
  double box_noise_size = 0.003;
  // s: the box reported at time t is the dish pose at t - box_latency (image capture +
  // recognition), and its stamp is that capture time. The pose history is sampled every
  // 10 ms and interpolated.
  double box_latency = 0.1;
  double settle_time = 1.0;  // s of holding still after Reset
  // s: the sponge force the person feels, and the scrub is judged by (hard_time,
  // light_time), is the contact force averaged over this window, as a hand or a force
  // gauge of ~10 Hz bandwidth reads it. The contact solver's stick-slip spikes while the
  // sponge slides (2-10 ms above the band, 20+ N, measured in the taught scrubs) are
  // neither felt nor a press on the dish; counted per physics step they made up most of
  // a deep trial's "too hard" time. max_sponge_force stays the raw peak.
  double sponge_force_window = 0.1;
  GraspOptions grasp;
  SpongeOver sponge_over = SpongeOver::kFootprint;
  WaterOptions water;
  SurfaceOptions surface;
  PersonOptions person;
  DriverOptions driver;
  unsigned long long SceneSeed() const;
  unsigned long long PerceptionSeed() const;
  bool IsValid(std::string* error) const;
};

// m/s. A dish dropped from the hand over the floor lands at ~4 m/s (1 m); the arms' joint
// velocity limits move the hand at ~1-2 m/s.
inline constexpr double kDivergedDishSpeed = 20.0;
// One physics step's verdict: the dish's linear speed (m/s; NaN or inf when the state blew
// up) and how many instability warnings MuJoCo has raised (bad qacc, qvel, qpos).
inline bool PhysicsDiverged(double dish_speed, int instability_warnings) {
  return !(dish_speed <= kDivergedDishSpeed) || instability_warnings > 0;
}

struct SimMetrics {
  double splash = 0;  // share of dish-hitting water rays thrown out of the basin
  long long rays_hit = 0, rays_splashed = 0;
  double coverage = 0;           // share of the dish surface wetted
  double dirt_left = 0;          // dirt now / dirt at the start
  double dish_displacement = 0;  // m, grasp offset moved (slip) since the start
  double dish_rotation = 0;      // rad, grasp rotation slip since the start
  bool dropped = false;
  double max_sponge_force = 0;  // N
  double hard_time = 0;         // s with the felt sponge force above the cleaning band
  double press_time = 0;        // s the robot meant to press (commanded face at the surface)
  double light_time = 0;        // s of press_time with the force below the band
  double max_grasp_load = 0;    // largest friction-ellipse use of the grasp, in [0, 1]
  double slip_fraction = 0;     // accumulated slip / drop slip (1: dropped)
  // The physics blew up (sticky, across Reset): a MuJoCo instability warning (bad qacc,
  // qvel or qpos: MuJoCo then resets the state itself) or the dish faster than
  // kDivergedDishSpeed, which neither the arms nor a fall can make it. What the simulator
  // reports afterwards grades its integrator, not the controller.
  bool diverged = false;
  double max_dish_speed = 0;  // m/s, the dish's largest linear speed (finite samples)
  long long steps = 0;        // physics steps so far
  double sim_time = 0;        // s
  double wall_time = 0;       // s spent in mj_step and the scene updates
};

class SimPr2 final : public Pr2Driver {
 public:
  // Throws std::invalid_argument on bad options (naming the value) and
  // std::runtime_error when MuJoCo rejects the generated scene.
  SimPr2(const Pr2Model& model, const SimOptions& options);
  ~SimPr2() override;

  double Now() const override;
  void Wait(double seconds) override;

  // ---- Simulator-only API (set-up and ground truth; not part of Pr2Driver). ----
  // Puts the arms at q (velocities 0, commands = q), the dish in the right hand at the
  // nominal grasp, and lets it settle for settle_time.
  void Reset(const ArmVector& right, const ArmVector& left);
  // Default start: right hand holding the dish over the basin, left hand at rest.
  static ArmVector DefaultStart(const Pr2Model& model, Arm arm);
  void SetPhase(WashPhase phase);
  // Adds a push to the person's record (for tests: a push at a chosen time).
  void AddPush(const AssistEvent& event);
  const std::vector<AssistEvent>& assistance() const;
  bool AssistedBetween(double t0, double t1) const;
  // Ground truth for grading only: the largest |force| (N) and |moment| (N m) of the
  // person's hold on either hand at any physics step in (t0, t1] (the last 4 s are kept;
  // (0, 0) without a hold).
  Eigen::Vector2d PersonWrenchBetween(double t0, double t1) const;
  const DishSurface& surface() const;
  const SinkLayout& sink() const;
  const DishSpec& dish() const;
  double dish_mass() const;
  SimMetrics Metrics() const;
  Eigen::Isometry3d ToolPose(Arm arm) const;  // from MuJoCo (the actual arm)
  Eigen::Isometry3d DishPose() const;
  double SpongeForce() const;  // N, latest normal force sponge-dish
  // N, the same averaged over sponge_force_window (what the person feels).
  double FeltSpongeForce() const;
  bool faucet_on() const;
  bool holding() const;
  // A fixed external force on a hand (world frame, N), added to the person's pushes.
  void SetExternalForce(Arm arm, const Eigen::Vector3d& force);
  void Step();  // one physics step
  // Visual-only spheres drawn into every following camera image (tests, debugging).
  void SetCameraMarkers(const std::vector<CameraMarker>& markers);
  // The head camera's model (intrinsics + optical pose) without rendering.
  CameraModel HeadCameraModel() const;
  double camera_render_seconds() const;  // wall time of the last GetCameraImage render

 protected:
  JointState LatestJointState() override;
  // The published states of the last kJointStateHistory periods.
  std::vector<JointState> JointStatesSince(double since) override;
  bool SendArmCommand(Arm arm, const ArmVector& target, double duration,
                      std::string* error) override;
  // The dish's box as recognised from the head camera: the pose at Now() - box_latency
  // with position/angle/size noise; stamp = that capture time.
  bool ReadObjectBox(ObjectBox* box, std::string* error) override;
  // One MuJoCo render of the head camera (camera.h) + sensor noise; camera = intrinsics and
  // optical-frame pose, stamp = Now(). False (and a message) when the GL context fails.
  bool ReadCameraImage(RgbImage* image, std::string* error) override;
  // False (nothing toggled) unless the left tool frame is within handle_reach of the handle.
  bool WriteFaucet(bool on, std::string* error) override;
  bool WriteGripper(Arm arm, bool open, std::string* error) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace assistopt::robot::sim
