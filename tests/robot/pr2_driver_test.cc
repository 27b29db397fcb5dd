#include "robot/pr2_driver.h"

#include <gtest/gtest.h>

#include "robot/fake_driver.h"

namespace assistopt::robot {
namespace {

TEST(Pr2Driver, ClampsCommandsToJointLimits) {
  Pr2Model m;
  FakeDriver d(m);
  JointState s;
  s.stamp = 0;
  d.SetJointState(s);
  ArmVector target = ArmVector::Zero();
  target[1] = 3.0;  // lift upper 1.3963
  target[3] = 0.5;  // elbow upper 0
  // Long duration so that only the position limits bite.
  const CommandReport r = d.CommandArm(Arm::kRight, target, 10.0);
  EXPECT_TRUE(r.position_clamped);
  EXPECT_NEAR(r.sent[1], 1.3963, 1e-12);
  EXPECT_NEAR(r.sent[3], 0.0, 1e-12);
  ASSERT_EQ(d.commands().size(), 1u);
  EXPECT_EQ(d.commands()[0].target, r.sent);
  EXPECT_TRUE(m.WithinLimits(Arm::kRight, d.commands()[0].target));
}

TEST(Pr2Driver, ClampsCommandsToVelocityLimits) {
  Pr2Model m;
  FakeDriver d(m);
  JointState s;
  s.stamp = 0;
  d.SetJointState(s);
  ArmVector target;
  target << -1.5, 1.2, -2.0, -2.0, 3.0, -2.0, 3.0;
  const CommandReport r = d.CommandArm(Arm::kRight, target, 0.5);
  EXPECT_TRUE(r.velocity_clamped);
  const ArmVector max_step = m.limits(Arm::kRight).velocity * 0.5;
  for (int i = 0; i < kArmDof; ++i) EXPECT_LE(std::abs(r.sent[i]), max_step[i] + 1e-12) << i;
  EXPECT_NEAR(r.sent[0], -max_step[0], 1e-12);
}

TEST(Pr2Driver, UnwrapsContinuousJointsNextToTheCurrentAngle) {
  Pr2Model m;
  FakeDriver d(m);
  JointState s;
  s.stamp = 0;
  s.position[4] = 3.0;  // r_forearm_roll
  d.SetJointState(s);
  ArmVector target = ArmVector::Zero();
  target[4] = -3.0;  // same as 3.28: a short turn, not a 6 rad one
  const CommandReport r = d.CommandArm(Arm::kRight, target, 0.5);
  EXPECT_NEAR(r.sent[4], 2 * M_PI - 3.0, 1e-9);
}

TEST(Pr2Driver, RefusesAStaleState) {
  Pr2Model m;
  FakeDriver d(m, {.state_timeout = 0.2});
  JointState out;
  std::string error;
  EXPECT_FALSE(d.ReadJointState(&out, &error));
  EXPECT_NE(error.find("no joint state"), std::string::npos);
  JointState s;
  s.stamp = 0.0;
  d.SetJointState(s);
  EXPECT_TRUE(d.ReadJointState(&out, &error));
  d.Wait(0.3);
  EXPECT_FALSE(d.ReadJointState(&out, &error));
  EXPECT_NE(error.find("old"), std::string::npos) << error;
}

TEST(Pr2Driver, RejectsNonFiniteTargetsAndShortDurations) {
  Pr2Model m;
  FakeDriver d(m);
  ArmVector bad = ArmVector::Zero();
  bad[2] = std::nan("");
  EXPECT_THROW(d.CommandArm(Arm::kLeft, bad, 0.5), std::invalid_argument);
  EXPECT_THROW(d.CommandArm(Arm::kLeft, ArmVector::Zero(), 0.0), std::invalid_argument);
  EXPECT_TRUE(d.commands().empty());
}

TEST(ObjectBox, HasTheLayoutOrder) {
  ObjectBox b;
  b.position << 1, 2, 3;
  b.orientation = Eigen::Quaterniond(0, 1, 0, 0);
  b.size << 0.2, 0.1, 0.03;
  const auto a = b.ToArray();
  EXPECT_EQ(a[0], 1);
  EXPECT_EQ(a[3], 0);  // qw
  EXPECT_EQ(a[4], 1);  // qx
  EXPECT_EQ(a[9], 0.03);
}

}  // namespace
}  // namespace assistopt::robot
