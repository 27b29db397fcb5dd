#include "robot/sim/sim_pr2.h"

#include <gtest/gtest.h>

#include <limits>

#include "robot/ik.h"

namespace assistopt::robot::sim {
namespace {

SimOptions Quiet(const std::string& object = "round_plate") {
  SimOptions o;
  o.object = object;
  o.person.enabled = false;
  o.effort_noise = 0.0;
  return o;
}

// Mean effort over `seconds`, sampled at every published state.
JointVector MeanEffort(SimPr2& sim, double seconds) {
  JointVector sum = JointVector::Zero();
  int n = 0;
  const int steps = static_cast<int>(seconds / 0.01);
  for (int i = 0; i < steps; ++i) {
    sim.Wait(0.01);
    JointState s;
    EXPECT_TRUE(sim.ReadJointState(&s));
    sum += s.effort;
    ++n;
  }
  return sum / n;
}

// Puts the sponge face `gap` above (negative: into) the dish's upper surface over a point
// 4 cm beyond the dish centre (away from the gripper), facing down the dish normal of the
// pose at construction: each Go solves the left arm's IK warm-started at the measured
// angles, commands it over `duration` s and waits `wait` s.
class SpongeMover {
 public:
  SpongeMover(const Pr2Model& model, SimPr2& sim, double sideways = 0.0)
      : model_(model), sim_(sim), dish_(sim.DishPose()), sideways_(sideways) {}
  Eigen::Vector3d normal() const { return dish_.linear().col(2); }
  ::testing::AssertionResult Go(double gap, double duration = 1.5, double wait = 1.5) {
    JointState s;
    if (!sim_.ReadJointState(&s)) return ::testing::AssertionFailure() << "no joint state";
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() =
        dish_.linear() * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d point = dish_ * Eigen::Vector3d(0.04, sideways_, sim_.dish().surface_z());
    target.translation() = point + normal() * (SpongeGeometry{}.face() + gap);
    const IkResult r = SolveIk(model_, Arm::kLeft, target, s.arm_position(Arm::kLeft));
    if (!r.ok()) return ::testing::AssertionFailure() << r.message;
    sim_.CommandArm(Arm::kLeft, r.q, duration);
    sim_.Wait(wait);
    return ::testing::AssertionSuccess();
  }

 private:
  const Pr2Model& model_;
  SimPr2& sim_;
  Eigen::Isometry3d dish_;
  double sideways_;  // m along the dish's width axis
};

TEST(SimPr2, KeepsTheJointStateStreamBetweenTwoReads) {
  const Pr2Model model;
  SimPr2 sim(model, Quiet());
  const double t0 = sim.Now();
  sim.Wait(0.5);
  std::vector<JointState> states;
  std::string error;
  ASSERT_TRUE(sim.ReadJointStatesSince(t0, &states, &error)) << error;
  // 100 Hz for half a second, in order, the last one the state ReadJointState reads.
  ASSERT_GE(states.size(), 49u);
  ASSERT_LE(states.size(), 51u);
  for (size_t i = 1; i < states.size(); ++i) {
    EXPECT_GT(states[i].stamp, states[i - 1].stamp);
    EXPECT_NEAR(states[i].stamp - states[i - 1].stamp, 0.01, 1e-6);
  }
  EXPECT_GT(states.front().stamp, t0);
  JointState latest;
  ASSERT_TRUE(sim.ReadJointState(&latest));
  EXPECT_EQ(states.back().stamp, latest.stamp);
  EXPECT_EQ(states.back().effort, latest.effort);
  // The history holds the last kJointStateHistory states, no more.
  sim.Wait(5.0);
  ASSERT_TRUE(sim.ReadJointStatesSince(t0, &states, &error));
  EXPECT_EQ(states.size(), static_cast<size_t>(kJointStateHistory));
}

TEST(SimPr2, ToolFramesMatchTheModel) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    const Eigen::Isometry3d fk = model.ForwardKinematics(arm, s.arm_position(arm));
    // The state is published at 100 Hz and the pose is the current step's: within 0.05 mm.
    EXPECT_LT((fk.translation() - sim.ToolPose(arm).translation()).norm(), 5e-5);
    EXPECT_TRUE(fk.linear().isApprox(sim.ToolPose(arm).linear(), 1e-4));
  }
}

TEST(SimPr2, EffortIsGravityMinusCounterbalanceWhenHoldingStill) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());  // counterbalance 0.95 on shoulder_lift and upper_arm_roll
  const JointVector tau = MeanEffort(sim, 0.5);
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  const ArmVector cb = SimOptions().counterbalance;
  // Left arm holds nothing: effort = G - CB (within 0.3 N*m: PID residual, damping).
  const ArmVector q_left = s.arm_position(Arm::kLeft);
  const ArmVector g_left = model.GravityTorques(Arm::kLeft, q_left);
  const ArmVector expect_left = g_left - cb.cwiseProduct(g_left);
  EXPECT_LT((tau.segment<7>(7) - expect_left).cwiseAbs().maxCoeff(), 0.3)
      << tau.segment<7>(7).transpose() << "\n"
      << expect_left.transpose();
  // Right arm: plus the dish as a payload at its centre of mass (the spring carries
  // only the bare arm); within 0.5 N*m.
  const ArmVector q_right = s.arm_position(Arm::kRight);
  const Eigen::Vector3d com_tool =
      sim.ToolPose(Arm::kRight).inverse() * sim.DishPose().translation();
  const ArmVector expect_right =
      model.GravityTorques(Arm::kRight, q_right, {.mass = sim.dish_mass(), .com = com_tool}) -
      cb.cwiseProduct(model.GravityTorques(Arm::kRight, q_right));
  EXPECT_LT((tau.head<7>() - expect_right).cwiseAbs().maxCoeff(), 0.5)
      << tau.head<7>().transpose() << "\n"
      << expect_right.transpose();

  // A weaker spring (0.5) leaves 0.45 more of the lift's gravity to the motor. (Without
  // any counterbalance the lift would need 30+ N*m and saturate, as on the real PR2.)
  SimOptions weak = Quiet();
  weak.counterbalance[1] = 0.5;
  SimPr2 sim_weak(model, weak);
  const JointVector tau_weak = MeanEffort(sim_weak, 0.5);
  EXPECT_NEAR(tau_weak[7 + 1] - tau[7 + 1], 0.45 * g_left[1], 0.3);
}

TEST(SimPr2, CommandsAreClampedToTheJointLimits) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  ArmVector target = s.arm_position(Arm::kLeft);
  target[3] = 1.0;   // elbow_flex upper limit is 0
  target[1] = -2.0;  // shoulder_lift lower limit is -0.5236
  const CommandReport r = sim.CommandArm(Arm::kLeft, target, 5.0);
  EXPECT_TRUE(r.position_clamped);
  sim.Wait(5.5);
  ASSERT_TRUE(sim.ReadJointState(&s));
  EXPECT_TRUE(model.WithinLimits(Arm::kLeft, s.arm_position(Arm::kLeft), 0.02))
      << s.arm_position(Arm::kLeft).transpose();
}

TEST(SimPr2, TheFeltSpongeForceIsTheMeanOverItsWindowOfTheRawContactForce) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions options = Quiet();
  SimPr2 sim(model, options);
  SpongeMover sponge(model, sim);
  ASSERT_TRUE(sponge.Go(0.10));
  ASSERT_TRUE(sponge.Go(-0.006));
  const int window =
      static_cast<int>(std::lround(options.sponge_force_window / options.scene.timestep));
  std::vector<double> raw;
  for (int i = 0; i < 3 * window; ++i) {
    sim.Step();
    raw.push_back(sim.SpongeForce());
  }
  double mean = 0;
  for (int i = 0; i < window; ++i) mean += raw[raw.size() - 1 - i];
  mean /= window;
  ASSERT_GT(mean, 1.0);  // pressing
  EXPECT_NEAR(sim.FeltSpongeForce(), mean, 1e-9 * std::max(1.0, mean));
  options.sponge_force_window = 0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("sponge_force_window"), std::string::npos) << error;
}

TEST(SimPr2, APressStaysAPressWhenThePersonPushesTheHeldDishAway) {
  // The robot's intent is its commanded sponge face over the dish where its commanded
  // right hand holds it: pushing the soft-held dish down must not turn the press into a
  // lift (the press-time clock, and the person's hold, would stop).
  Pr2Model model({.torso_lift = 0.2});
  SimOptions options = Quiet();
  options.person.enabled = false;
  SimPr2 sim(model, options);
  sim.SetPhase(WashPhase::kScrub);
  ASSERT_TRUE(SpongeMover(model, sim).Go(-0.002, 1.5, 2.0));
  const double before = sim.Metrics().press_time;
  EXPECT_GT(before, 0.2);  // meant to press
  const double z0 = sim.DishPose().translation().z();
  sim.SetExternalForce(Arm::kRight, Eigen::Vector3d(0, 0, -40));
  sim.Wait(1.0);
  EXPECT_LT(sim.DishPose().translation().z(), z0 - 0.005);  // the dish was pushed away
  EXPECT_NEAR(sim.Metrics().press_time - before, 1.0, 0.15);
}

// Shakes the held dish hard: wrist flex and roll and forearm roll reversing every 0.1 s, 3 s.
::testing::AssertionResult ShakeHard(SimPr2& sim) {
  JointState s;
  if (!sim.ReadJointState(&s)) return ::testing::AssertionFailure() << "no joint state";
  const ArmVector q0 = s.arm_position(Arm::kRight);
  for (int k = 0; k < 30; ++k) {
    ArmVector q = q0;
    q[5] += (k % 2 ? 0.5 : -0.5);
    q[6] += (k % 2 ? 0.5 : -0.5);
    q[4] += (k % 2 ? 0.5 : -0.5);
    sim.CommandArm(Arm::kRight, q, 0.1);
    sim.Wait(0.1);
  }
  return ::testing::AssertionSuccess();
}

// The sponge's felt force with its face `depth` into the held dish (IK target), after
// an approach from 10 cm above; the dish's yield is how far the press moved it.
struct Press {
  double force = 0, yield = 0, load = 0;
  bool held = false;
};
Press PressInto(const SimOptions& options, double depth) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, options);
  SpongeMover sponge(model, sim);
  EXPECT_TRUE(sponge.Go(0.10));
  const Eigen::Vector3d before = sim.DishPose().translation();
  EXPECT_TRUE(sponge.Go(-depth));
  return {sim.FeltSpongeForce(), (sim.DishPose().translation() - before).norm(),
          sim.Metrics().max_grasp_load, sim.holding()};
}

SimOptions PadGrasp(const std::string& object) {
  SimOptions o = Quiet(object);
  o.grasp.integration = GraspIntegration::kImplicit;
  o.grasp.min_stiffness = 3000;
  o.grasp.min_rot_stiffness = 20;
  return o;
}

TEST(SimPr2, AnImplicitPadGraspHoldsCutleryAgainstThePressAsFirmlyAsAPlate) {
  // The explicit spring is mass-scaled (k = m w^2), so a 30 g fork or spoon gives way under
  // the sponge: ~1 N at a 6 mm press where a plate gives ~4 N. The implicit grasp with the
  // pads' stiffness floors holds them like a plate, stably (the floors made the explicit
  // coupling blow up: robot/README.md).
  const double plate = PressInto(Quiet("round_plate"), 0.006).force;
  ASSERT_GT(plate, 3.0);
  for (const char* object : {"fork", "spoon"}) {
    SCOPED_TRACE(object);
    const Press soft = PressInto(Quiet(object), 0.006);
    const Press pads = PressInto(PadGrasp(object), 0.006);
    EXPECT_LT(soft.force, 0.4 * plate);
    EXPECT_GT(pads.force, 0.8 * plate);
    EXPECT_TRUE(pads.held);
    EXPECT_LT(pads.load, 0.6);  // inside the friction limit: held, not slipping
    EXPECT_LT(pads.yield, soft.yield - 0.002);
  }
  // A plate is held at least as firmly as by the explicit spring.
  const Press plate_pads = PressInto(PadGrasp("round_plate"), 0.006);
  EXPECT_TRUE(plate_pads.held);
  EXPECT_GT(plate_pads.force, plate);
}

TEST(SimPr2, AnImplicitPadGraspStillSlipsWhenShakenHard) {
  // Stiff is not glued: the friction limit still governs (same shake as above).
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, PadGrasp("round_plate"));
  ASSERT_TRUE(ShakeHard(sim));
  const SimMetrics m = sim.Metrics();
  EXPECT_TRUE(!sim.holding() || m.dish_displacement > 0.01 || m.dish_rotation > 0.1)
      << m.dish_displacement << " m, " << m.dish_rotation << " rad";
  EXPECT_GT(m.max_grasp_load, 0.99);
}

TEST(SimPr2, WithTheFootprintRuleASpongeBesideTheForkCentreStillPressesIt) {
  // The sponge face's centre 2.5 cm to the side of the fork's 2.5 cm wide box: the 9 x 6 cm
  // sponge still covers the fork. The centre rule calls that "off the dish" (no press time,
  // so no too-light judgement); the footprint rule counts the press.
  Pr2Model model({.torso_lift = 0.2});
  double press[2];
  for (int mode = 0; mode < 2; ++mode) {
    SimOptions o = Quiet("fork");
    o.sponge_over = mode == 0 ? SpongeOver::kCenter : SpongeOver::kFootprint;
    SimPr2 sim(model, o);
    sim.SetPhase(WashPhase::kScrub);
    const double side = sim.dish().width / 2 + 0.0125;
    SpongeMover sponge(model, sim, side);
    ASSERT_TRUE(sponge.Go(0.10));
    ASSERT_TRUE(sponge.Go(-0.004, 1.0, 2.0));
    press[mode] = sim.Metrics().press_time;
  }
  EXPECT_LT(press[0], 0.05);
  EXPECT_GT(press[1], 1.0);
}

TEST(SimPr2, StiffnessFloorsOnTheExplicitGraspAreRefusedByName) {
  SimOptions o = Quiet();
  o.grasp.min_stiffness = 3000;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("min_stiffness"), std::string::npos) << error;
  EXPECT_NE(error.find("implicit"), std::string::npos) << error;
  o.grasp.integration = GraspIntegration::kImplicit;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.grasp.min_rot_stiffness = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("min_rot_stiffness"), std::string::npos) << error;
}

TEST(SimPr2, SpongePressChangesEffortsAsJacobianTransposePredicts) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  SpongeMover sponge(model, sim);
  const Eigen::Vector3d n = sponge.normal();
  JointState s;
  ASSERT_TRUE(sponge.Go(0.10));
  ASSERT_TRUE(sponge.Go(0.01));  // 1 cm above: no contact
  ASSERT_LT(sim.SpongeForce(), 1e-6);
  ASSERT_TRUE(sim.ReadJointState(&s));
  const JointVector free = MeanEffort(sim, 0.5);
  const ArmVector q_free = s.arm_position(Arm::kLeft);
  ASSERT_TRUE(sponge.Go(-0.006));  // press 6 mm into the dish
  const JointVector pressed = MeanEffort(sim, 0.5);
  const double force = sim.SpongeForce();
  ASSERT_GT(force, 2.0);
  ASSERT_TRUE(sim.ReadJointState(&s));
  // The dish pushes the sponge back along its normal: predicted change -J^T (F n), plus
  // the small gravity change from the 1.6 cm move.
  const ArmVector q_pressed = s.arm_position(Arm::kLeft);
  const ArmVector predicted = model.WrenchTorques(Arm::kLeft, q_pressed, force * n) +
                              model.GravityTorques(Arm::kLeft, q_pressed) * 0.05 -
                              model.GravityTorques(Arm::kLeft, q_free) * 0.05;
  const ArmVector measured = pressed.segment<7>(7) - free.segment<7>(7);
  const double cosine = measured.dot(predicted) / (measured.norm() * predicted.norm());
  EXPECT_GT(cosine, 0.9) << "measured " << measured.transpose() << "\npredicted "
                         << predicted.transpose();
  EXPECT_NEAR(measured.norm() / predicted.norm(), 1.0, 0.35);
  // And the dish side: the right arm feels the push down.
  EXPECT_GT((pressed.head<7>() - free.head<7>()).norm(), 0.5);
}

TEST(SimPr2, DishHandledGentlyStaysButShakenHardSlips) {
  Pr2Model model({.torso_lift = 0.2});
  {
    SimPr2 sim(model, Quiet());
    JointState s;
    ASSERT_TRUE(sim.ReadJointState(&s));
    const ArmVector q0 = s.arm_position(Arm::kRight);
    for (int k = 0; k < 12; ++k) {  // slow wrist sway, 0.15 rad at 2 Hz commands
      ArmVector q = q0;
      q[5] += (k % 2 ? 0.15 : -0.15);
      sim.CommandArm(Arm::kRight, q, 0.5);
      sim.Wait(0.5);
    }
    EXPECT_TRUE(sim.holding());
    EXPECT_LT(sim.Metrics().dish_displacement, 0.005);
  }
  {
    SimPr2 sim(model, Quiet());
    ASSERT_TRUE(ShakeHard(sim));
    const SimMetrics m = sim.Metrics();
    EXPECT_TRUE(!sim.holding() || m.dish_displacement > 0.01 || m.dish_rotation > 0.1)
        << m.dish_displacement << " m, " << m.dish_rotation << " rad";
  }
}

TEST(SimPr2, ADishDroppedBesideTheBasinLandsOnTheFloor) {
  // The room's floor collides with the dish (it used to be drawn only: a dish that left the
  // basin fell for the rest of the episode, 6765 m of box error in one ablation episode).
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  Eigen::Isometry3d target = sim.ToolPose(Arm::kRight);
  const SinkLayout sink;
  target.translation().y() = sink.basin_center.y() - sink.basin_half.y() - 0.2;  // beside it
  const IkResult r = SolveIk(model, Arm::kRight, target, s.arm_position(Arm::kRight));
  ASSERT_TRUE(r.ok()) << r.message;
  sim.CommandArm(Arm::kRight, r.q, 3.0);
  sim.Wait(3.5);
  ASSERT_TRUE(sim.holding());
  ASSERT_TRUE(sim.SetGripper(Arm::kRight, true));
  sim.Wait(2.0);
  EXPECT_FALSE(sim.holding());
  const Eigen::Vector3d dish = sim.DishPose().translation();
  EXPECT_LT(dish.y(), sink.basin_center.y() - sink.basin_half.y());  // it fell outside
  EXPECT_GT(dish.z(), -0.01);                                        // onto the floor
  EXPECT_LT(dish.z(), 0.1);
  // A fall is physics, not a blow-up.
  const SimMetrics m = sim.Metrics();
  EXPECT_FALSE(m.diverged) << "max dish speed " << m.max_dish_speed;
  EXPECT_GT(m.max_dish_speed, 1.0);  // it did fall
  EXPECT_LT(m.max_dish_speed, kDivergedDishSpeed);
}

TEST(SimPr2, DivergenceIsASpeedNoArmOrFallGivesOrAMujocoInstabilityWarning) {
  // The arms' torque limits keep every option setting tried (grasp springs 1e5 rad/s, gains
  // x 20 at a 10 ms step) from blowing the scene up, so the verdict is tested on its own;
  // the episodes above (a normal hold, a drop to the floor) check it stays quiet.
  EXPECT_FALSE(PhysicsDiverged(0.0, 0));
  EXPECT_FALSE(PhysicsDiverged(4.4, 0));  // a 1 m fall
  EXPECT_FALSE(PhysicsDiverged(kDivergedDishSpeed, 0));
  EXPECT_TRUE(PhysicsDiverged(kDivergedDishSpeed + 0.1, 0));
  EXPECT_TRUE(PhysicsDiverged(2300.0, 0));  // the L-BFGS rinse of issue 11
  EXPECT_TRUE(PhysicsDiverged(std::numeric_limits<double>::quiet_NaN(), 0));
  EXPECT_TRUE(PhysicsDiverged(std::numeric_limits<double>::infinity(), 0));
  EXPECT_TRUE(PhysicsDiverged(0.0, 1));
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  sim.Wait(0.5);
  EXPECT_FALSE(sim.Metrics().diverged) << sim.Metrics().max_dish_speed;
}

// The grading-only log of the person's wrench: the scripted push's 30 N inside its window
// (ramped in over 0.15 s), nothing before or after it.
TEST(SimPr2, LogsThePersonsWrenchForGrading) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();
  o.person.enabled = true;  // holds come only from the scripted push: nothing to correct
  SimPr2 sim(model, o);
  const double t0 = sim.Now();
  sim.AddPush({t0 + 1.0, t0 + 2.0, Arm::kLeft, "test", Eigen::Vector3d(1, 0, 0)});
  sim.Wait(3.0);
  EXPECT_EQ(sim.PersonWrenchBetween(t0, t0 + 0.99), Eigen::Vector2d::Zero());
  EXPECT_NEAR(sim.PersonWrenchBetween(t0 + 1.2, t0 + 1.8)[0], o.person.push_force, 1e-9);
  EXPECT_LT(sim.PersonWrenchBetween(t0 + 1.0, t0 + 1.05)[0], o.person.push_force / 2);
  EXPECT_EQ(sim.PersonWrenchBetween(t0 + 2.01, t0 + 3.0), Eigen::Vector2d::Zero());
  EXPECT_EQ(sim.PersonWrenchBetween(t0 + 1.2, t0 + 1.8)[1], 0.0);  // a push has no moment
}

TEST(SimPr2, PersonPushChangesEffortsBeyondThresholdAndQuietSegmentsStayBelow) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();
  o.effort_noise = 0.1;  // realistic noise
  SimPr2 sim(model, o);
  const double t0 = sim.Now();
  sim.AddPush({t0 + 2.0, t0 + 3.0, Arm::kRight, "test", Eigen::Vector3d(0, 0, 1)});
  JointState prev, s;
  ASSERT_TRUE(sim.ReadJointState(&prev));
  const double threshold = 3.0;  // N*m, norm of the 2 Hz change of the 14 efforts
  double max_quiet = 0, max_push = 0;
  for (int k = 0; k < 10; ++k) {
    sim.Wait(0.5);
    ASSERT_TRUE(sim.ReadJointState(&s));
    const double change = (s.effort - prev.effort).norm();
    const bool pushed = sim.AssistedBetween(s.stamp - 0.5, s.stamp + 1e-9);
    (pushed ? max_push : max_quiet) = std::max(pushed ? max_push : max_quiet, change);
    prev = s;
  }
  EXPECT_GT(max_push, threshold);
  EXPECT_LT(max_quiet, threshold);
  EXPECT_EQ(sim.assistance().size(), 1u);
}

TEST(SimPr2, SplashGrowsWhenTheDishIsTiltedUnderTheStream) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = sim.sink().handle;
  const IkResult r = SolveIk(model, Arm::kLeft, t, s.arm_position(Arm::kLeft));
  ASSERT_TRUE(r.ok()) << r.message;
  sim.CommandArm(Arm::kLeft, r.q, 2.0);
  sim.Wait(2.5);
  ASSERT_TRUE(sim.SetFaucet(true));
  sim.Wait(2.0);  // flat and still
  const SimMetrics flat = sim.Metrics();
  ASSERT_GT(flat.rays_hit, 500);
  const double flat_share = static_cast<double>(flat.rays_splashed) / flat.rays_hit;
  ASSERT_TRUE(sim.ReadJointState(&s));
  ArmVector q = s.arm_position(Arm::kRight);
  q[6] += 0.7;  // roll the dish 0.7 rad about the gripper axis
  sim.CommandArm(Arm::kRight, q, 1.0);
  sim.Wait(3.0);
  const SimMetrics tilted = sim.Metrics();
  const double tilted_share = static_cast<double>(tilted.rays_splashed - flat.rays_splashed) /
                              std::max<long long>(1, tilted.rays_hit - flat.rays_hit);
  EXPECT_LT(flat_share, 0.01);
  EXPECT_GT(tilted_share, flat_share + 0.02) << "flat " << flat_share << " tilted " << tilted_share;
  EXPECT_GE(tilted.coverage, flat.coverage);
}

// Brownish pixels of a noiseless head-camera image (the detailed camera tests are in
// sim_camera_test.cc).
int BrownPixels(SimPr2& sim) {
  RgbImage img;
  std::string error;
  EXPECT_TRUE(sim.GetCameraImage(&img, &error)) << error;
  EXPECT_EQ(img.rgb.size(), static_cast<size_t>(img.width * img.height * 3));
  int brown = 0;
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    const int r = img.rgb[i], g = img.rgb[i + 1], b = img.rgb[i + 2];
    brown += (r > b + 40 && g > b + 10 && r < 200);
  }
  return brown;
}

TEST(SimPr2, CameraShowsTheDirt) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();
  o.scene.camera.noise_std = 0;
  SimPr2 dirty(model, o);
  o.surface.dirt_patches = 0;  // a fully clean surface
  SimPr2 clean(model, o);
  const int brown = BrownPixels(dirty), brown_clean = BrownPixels(clean);
  EXPECT_GT(brown, brown_clean + 100) << brown << " vs " << brown_clean;
  EXPECT_LT(brown_clean, 20);  // nothing else in the view is brown
}

TEST(SimPr2, BadOptionsAreErrorsNamingTheValue) {
  Pr2Model model;
  SimOptions o;
  o.object = "teapot";
  EXPECT_THROW(SimPr2(model, o), std::invalid_argument);
  o = SimOptions();
  o.effort_noise = -1;
  try {
    SimPr2 sim(model, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("effort_noise = -1"), std::string::npos) << e.what();
  }
}

TEST(SimPr2, FaucetTurnsOnOnlyWithTheLeftHandAtTheHandle) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  EXPECT_FALSE(sim.SetFaucet(true));
  EXPECT_FALSE(sim.faucet_on());
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = sim.sink().handle;
  const IkResult r = SolveIk(model, Arm::kLeft, t, s.arm_position(Arm::kLeft));
  ASSERT_TRUE(r.ok()) << r.message;
  sim.CommandArm(Arm::kLeft, r.q, 2.0);
  sim.Wait(2.5);
  EXPECT_TRUE(sim.SetFaucet(true));
  EXPECT_TRUE(sim.faucet_on());
}

TEST(SimPr2, AContinuousJointDrivenPastPiReadsBackPastPi) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  ArmVector q = s.arm_position(Arm::kLeft);
  for (double roll : {1.0, 2.0, 3.0, 4.0}) {  // l_wrist_roll, 1 rad/s
    q[6] = roll;
    const CommandReport r = sim.CommandArm(Arm::kLeft, q, 1.0);
    ASSERT_TRUE(r.accepted) << r.error;
    sim.Wait(1.0);
  }
  sim.Wait(0.5);
  ASSERT_TRUE(sim.ReadJointState(&s));
  // The real /joint_states reports the accumulated angle; a wrapped one would be -2.28.
  EXPECT_NEAR(s.position[7 + 6], 4.0, 0.05);
}

TEST(SimPr2, ACommandAcrossPiTurnsTheWristTheShortWay) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  ArmVector q = s.arm_position(Arm::kLeft);
  for (double roll : {1.5, 3.1}) {
    q[6] = roll;
    ASSERT_TRUE(sim.CommandArm(Arm::kLeft, q, 1.0).accepted);
    sim.Wait(1.0);
  }
  sim.Wait(0.5);
  q[6] = -3.1;  // the same as 3.18: 0.08 rad on, not 6.2 rad back through 0
  const CommandReport r = sim.CommandArm(Arm::kLeft, q, 0.5);
  ASSERT_TRUE(r.accepted) << r.error;
  EXPECT_FALSE(r.velocity_clamped);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 100; ++i) {
    sim.Wait(0.01);
    ASSERT_TRUE(sim.ReadJointState(&s));
    lo = std::min(lo, s.position[7 + 6]);
    hi = std::max(hi, s.position[7 + 6]);
  }
  EXPECT_GT(lo, 3.0);
  EXPECT_LT(hi, 3.3);
  EXPECT_NEAR(s.position[7 + 6], 2 * M_PI - 3.1, 0.03);
}

TEST(SimPr2, ReportsWhyTheFaucetDidNotToggle) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  std::string error;
  EXPECT_FALSE(sim.SetFaucet(true, &error));
  EXPECT_NE(error.find("from the faucet handle"), std::string::npos) << error;
  EXPECT_EQ(sim.counts().faucet_failures, 1);
}

TEST(SimPr2, StampsItsBoxAndImageOnItsClock) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  sim.Wait(0.2);
  ObjectBox b;
  RgbImage img;
  std::string error;
  ASSERT_TRUE(sim.GetObjectBox(&b, &error)) << error;
  ASSERT_TRUE(sim.GetCameraImage(&img, &error)) << error;
  // The box is the recognition of a frame taken box_latency ago; the image is taken now.
  EXPECT_NEAR(b.stamp, sim.Now() - Quiet().box_latency, 1e-9);
  EXPECT_DOUBLE_EQ(img.stamp, sim.Now());
}

}  // namespace
}  // namespace assistopt::robot::sim
