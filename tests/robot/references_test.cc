// Tests of robot/washing/references (issue 11).
#include "robot/washing/references.h"

#include <gtest/gtest.h>

#include <cmath>

namespace assistopt::robot::washing {
namespace {

// The simulator's start pose (SimPr2::DefaultStart), solved here so the test needs no simulator:
// the right tool over the basin holding a dish in front of it, the left hand at rest beside.
struct Start {
  Pr2Model model{Pr2ModelOptions{.torso_lift = 0.2}};
  JointState state;
  ObjectBox box;
  Start() {
    Eigen::Isometry3d right = Eigen::Isometry3d::Identity(), left = Eigen::Isometry3d::Identity();
    right.translation() << 0.48, -0.17, 0.86;
    right.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    left.translation() << 0.55, 0.35, 0.95;
    ArmVector wr, wl;
    wr << -0.5, 0.3, -1.2, -1.4, 1.2, -0.8, 0.0;
    wl << 0.3, 0.3, 1.2, -1.4, -1.2, -0.8, 0.0;
    const IkResult r = SolveIk(model, Arm::kRight, right, wr, {.seed = 5});
    const IkResult l = SolveIk(model, Arm::kLeft, left, wl, {.seed = 5});
    EXPECT_TRUE(r.ok() && l.ok());
    state.position << r.q, l.q;
    state.stamp = 0;
    const Eigen::Isometry3d tool = model.ForwardKinematics(Arm::kRight, r.q);
    box.position = tool * Eigen::Vector3d(0.11, 0, 0.01);
    box.orientation = Eigen::Quaterniond(tool.linear());
    box.size << 0.245, 0.245, 0.022;
    box.stamp = 0;
  }
};

double AngleError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
}

TEST(RinseReferences, RightHandUrefReachesTheDishPoseUnderTheSpout) {
  Start s;
  const SinkGeometry sink;
  const PhaseReferences r = PhaseReferences::Rinse(s.model, s.state, s.box, sink, 80);
  ASSERT_TRUE(r.last_ik().ok()) << r.last_ik().message;
  const Eigen::Isometry3d fk = s.model.ForwardKinematics(Arm::kRight, r.optimized_ref());
  EXPECT_LT((fk.translation() - r.tool_target().translation()).norm(), 1e-3);
  EXPECT_LT(AngleError(fk, r.tool_target()), 1e-2);
  // The dish carried by that tool pose sits 0.17 m under the spout.
  const Eigen::Isometry3d tool_to_box =
      s.model.ForwardKinematics(Arm::kRight, s.state.arm_position(Arm::kRight)).inverse() *
      BoxPose(s.box);
  const Eigen::Vector3d dish = (fk * tool_to_box).translation();
  EXPECT_LT((dish - (sink.spout - Eigen::Vector3d(0, 0, 0.17))).norm(), 1e-3);
  EXPECT_TRUE(s.model.WithinLimits(Arm::kRight, r.optimized_ref()));
}

TEST(RinseReferences, LeftHandFollowsTheFaucetTrajectoryAndItsUrefIsTheNextTarget) {
  Start s;
  const SinkGeometry sink;
  PhaseReferences r = PhaseReferences::Rinse(s.model, s.state, s.box, sink, 80);
  EXPECT_EQ(r.optimized_arm(), Arm::kRight);
  EXPECT_EQ(r.fixed_arm(), Arm::kLeft);
  EXPECT_EQ(r.ik_failures(), 0);
  // The initial trajectory's own plan (80 steps, moves of 3): rest -> near the handle over
  // steps 0-2, at the handle at steps 3 and 4, back, rest from step 9 (hold) on.
  const FaucetPlan plan =
      PlanFaucet(s.model, s.state.arm_position(Arm::kLeft), sink, 80, 3, ReferenceOptions{}.ik);
  for (int k = 0; k < 80; ++k) EXPECT_EQ(r.FixedTarget(k), plan.targets[k]) << k;
  const Eigen::Isometry3d at = s.model.ForwardKinematics(Arm::kLeft, r.FixedTarget(3));
  EXPECT_LT((at.translation() - sink.handle).norm(), 1e-3);
  EXPECT_LT(AngleError(at, Eigen::Isometry3d::Identity()), 1e-2);
  EXPECT_EQ(r.FixedTarget(4), r.FixedTarget(3));
  EXPECT_EQ(r.FixedTarget(10), s.state.arm_position(Arm::kLeft));
  // One step of the move is a third of it: no 0.5 s jump to the handle.
  const ArmVector rest = s.state.arm_position(Arm::kLeft);
  EXPECT_LT((r.FixedTarget(0) - rest).cwiseAbs().maxCoeff(),
            0.34 * (r.FixedTarget(2) - rest).cwiseAbs().maxCoeff() + 1e-9);
  const core::ControlReferences& refs = r.Update(0);
  EXPECT_EQ(ArmVector(refs.u.segment<7>(7)), r.FixedTarget(1));
  EXPECT_TRUE(refs.u_mask.all());
  // Faucet on after step 4 (retry 5), off after n - 6 (retry n - 5), as RunRinse.
  EXPECT_EQ(plan.on_step, 4);
  EXPECT_EQ(plan.off_step, 74);
  EXPECT_FALSE(r.FaucetAt(2).has_value());
  EXPECT_EQ(r.FaucetAt(4), std::optional<bool>(true));
  EXPECT_EQ(r.FaucetAt(5), std::optional<bool>(true));
  EXPECT_EQ(r.FaucetAt(74), std::optional<bool>(false));
  EXPECT_EQ(r.FaucetAt(75), std::optional<bool>(false));
  EXPECT_FALSE(r.FaucetAt(40).has_value());
}

TEST(RinseReferences, PIsZeroSRobotIsUnsetAndSObjIsTheStartBox) {
  Start s;
  const PhaseReferences r = PhaseReferences::Rinse(s.model, s.state, s.box, SinkGeometry{}, 80);
  const core::Layout layout = core::Layout::Washing();
  const core::ControlReferences& refs = r.current();
  std::string error;
  ASSERT_TRUE(refs.IsValid(layout, &error)) << error;
  EXPECT_EQ(refs.p, 0.0);
  for (int i = 0; i < 14; ++i) EXPECT_FALSE(refs.s_mask[i]);
  const auto b = s.box.ToArray();
  for (int i = 0; i < 10; ++i) {
    EXPECT_TRUE(refs.s_mask[14 + i]);
    EXPECT_EQ(refs.s[14 + i], b[i]);
  }
}

TEST(ScrubReferences, LeftHandUrefPutsTheSpongeFaceOnTheDirtyPoint) {
  Start s;
  // A point on the far half of the dish's upper surface.
  const Eigen::Isometry3d box = BoxPose(s.box);
  const Eigen::Vector3d dirt = box * Eigen::Vector3d(0.05, 0.02, -0.011 + 0.004);
  const PhaseReferences r = PhaseReferences::Scrub(s.model, s.state, s.box, dirt, 150);
  ASSERT_TRUE(r.last_ik().ok()) << r.last_ik().message;
  EXPECT_EQ(r.optimized_arm(), Arm::kLeft);
  const Eigen::Isometry3d fk = s.model.ForwardKinematics(Arm::kLeft, r.optimized_ref());
  EXPECT_LT((fk.translation() - r.tool_target().translation()).norm(), 1e-3);
  EXPECT_LT(AngleError(fk, r.tool_target()), 1e-2);
  // The sponge face (tool + x * 0.04) is on the dirty point.
  EXPECT_LT((fk * Eigen::Vector3d(0.04, 0, 0) - dirt).norm(), 1e-3);
  // The right hand holds still: its u_ref and fixed target are the start angles.
  EXPECT_EQ(r.FixedTarget(75), s.state.arm_position(Arm::kRight));
  EXPECT_EQ(ArmVector(r.current().u.head<7>()), s.state.arm_position(Arm::kRight));
  EXPECT_TRUE(r.current().u_mask.all());
  EXPECT_FALSE(r.FaucetAt(2).has_value());
}

TEST(ScrubReferences, TheFirstStepsApproachFromAboveTheFirstPressPose) {
  Start s;
  const Eigen::Isometry3d box = BoxPose(s.box);
  const Eigen::Vector3d dirt = box * Eigen::Vector3d(0.05, 0.02, -0.011 + 0.004);
  ReferenceOptions o;
  o.approach_steps = 3;
  o.approach_height = 0.12;
  PhaseReferences r = PhaseReferences::Scrub(s.model, s.state, s.box, dirt, 150, o);
  ASSERT_TRUE(r.has_approach());
  const Eigen::Vector3d n = box.linear().col(2);
  const Eigen::Vector3d face_press =
      s.model.ForwardKinematics(Arm::kLeft, r.optimized_ref()) * Eigen::Vector3d(0.04, 0, 0);
  const Eigen::Vector3d face_above =
      s.model.ForwardKinematics(Arm::kLeft, r.approach_ref()) * Eigen::Vector3d(0.04, 0, 0);
  EXPECT_LT((face_above - (face_press + 0.12 * n)).norm(), 2e-3);
  for (int k = 0; k < 5; ++k) {
    const ArmVector u = r.Update(k).u.segment<7>(7);
    EXPECT_EQ(u, k < 3 ? r.approach_ref() : r.optimized_ref()) << k;
  }
  // approach_steps = 0: the press pose from step 0, as before.
  o.approach_steps = 0;
  const PhaseReferences none = PhaseReferences::Scrub(s.model, s.state, s.box, dirt, 150, o);
  EXPECT_FALSE(none.has_approach());
  EXPECT_EQ(ArmVector(none.current().u.segment<7>(7)), none.optimized_ref());
}

TEST(ScrubReferences, TheDirtIsReDetectedEveryNStepsAndAMissKeepsThePoint) {
  Start s;
  const Eigen::Isometry3d box = BoxPose(s.box);
  int calls = 0;
  std::vector<Eigen::Vector3d> points = {box * Eigen::Vector3d(0.05, 0.02, -0.007),
                                         box * Eigen::Vector3d(0.03, -0.03, -0.007)};
  DirtSource dirt = [&]() -> std::optional<Eigen::Vector3d> {
    const int c = calls++;
    if (c == 2) return std::nullopt;  // the third detection sees nothing
    return points[std::min(c, 1)];
  };
  ReferenceOptions o;
  o.redetect_every = 4;
  PhaseReferences r = PhaseReferences::Scrub(s.model, s.state, s.box, dirt, 150, o);
  EXPECT_EQ(calls, 1);
  for (int k = 1; k < 4; ++k) r.Update(k);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(*r.target_point(), points[0]);
  r.Update(4);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(*r.target_point(), points[1]);
  const ArmVector second = r.optimized_ref();
  const Eigen::Isometry3d fk = s.model.ForwardKinematics(Arm::kLeft, second);
  EXPECT_LT((fk * Eigen::Vector3d(0.04, 0, 0) - points[1]).norm(), 1e-3);
  r.Update(8);  // the miss
  EXPECT_EQ(r.missed_detections(), 1);
  EXPECT_EQ(*r.target_point(), points[1]);
  EXPECT_EQ(r.optimized_ref(), second);
}

TEST(ScrubReferences, WithoutADirtyPointTheOptimisedArmsUrefIsMaskedOff) {
  Start s;
  PhaseReferences r = PhaseReferences::Scrub(
      s.model, s.state, s.box, []() -> std::optional<Eigen::Vector3d> { return std::nullopt; },
      150);
  EXPECT_FALSE(r.has_target());
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(r.current().u_mask[i]);
  for (int i = 7; i < 14; ++i) EXPECT_FALSE(r.current().u_mask[i]);
}

TEST(PhaseReferences, RefusesANonFiniteStart) {
  Start s;
  s.state.position[3] = std::nan("");
  EXPECT_THROW(PhaseReferences::Rinse(s.model, s.state, s.box, SinkGeometry{}, 80),
               std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::robot::washing
