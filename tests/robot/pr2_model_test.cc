#include "robot/pr2_model.h"

#include <gtest/gtest.h>

#include "core/random.h"

namespace assistopt::robot {
namespace {

ArmVector RandomWithinLimits(const Pr2Model& m, Arm arm, core::Rng& rng) {
  ArmVector q;
  for (int i = 0; i < kArmDof; ++i) {
    const auto& l = m.limits(arm);
    q[i] = l.continuous[i] ? rng.Uniform(-M_PI, M_PI) : rng.Uniform(l.lower[i], l.upper[i]);
  }
  return q;
}

TEST(Pr2Model, ToolFrameAtZeroMatchesKdl) {
  Pr2Model m;
  const Eigen::Isometry3d t = m.ForwardKinematics(Arm::kRight, ArmVector::Zero());
  // Tolerance 0.1 mm against the KDL/MuJoCo value (0.951, -0.188, 0.7907).
  EXPECT_NEAR(t.translation().x(), 0.951, 1e-4);
  EXPECT_NEAR(t.translation().y(), -0.188, 1e-4);
  EXPECT_NEAR(t.translation().z(), 0.7907, 1e-4);
  EXPECT_TRUE(t.linear().isIdentity(1e-12));
  const Eigen::Isometry3d l = m.ForwardKinematics(Arm::kLeft, ArmVector::Zero());
  EXPECT_NEAR(l.translation().y(), 0.188, 1e-12);
}

TEST(Pr2Model, TorsoLiftRaisesTheToolFrame) {
  Pr2Model m({.torso_lift = 0.2});
  EXPECT_NEAR(m.ForwardKinematics(Arm::kRight, ArmVector::Zero()).translation().z(), 0.9907, 1e-4);
  EXPECT_THROW(Pr2Model({.torso_lift = 0.5}), std::invalid_argument);
}

TEST(Pr2Model, GravityTorquesAtZeroMatchKdl) {
  Pr2Model m;
  ArmVector expected;
  expected << 0, -49.28, -0.95, -11.22, 0, -0.77, 0;
  const ArmVector tau = m.GravityTorques(Arm::kRight, ArmVector::Zero());
  // Tolerance 0.02 N*m (the reference values have two decimals).
  for (int i = 0; i < kArmDof; ++i) EXPECT_NEAR(tau[i], expected[i], 0.02) << "joint " << i;
}

TEST(Pr2Model, GravityTorquesAtBentPoseMatchKdl) {
  Pr2Model m;
  ArmVector q;
  q << 0, 0, -M_PI / 2, -M_PI / 2, 0, 0, 0;
  ArmVector expected;
  expected << 0, -38.53, 11.21, 0, -0.24, 0, 0;
  const ArmVector tau = m.GravityTorques(Arm::kRight, q);
  for (int i = 0; i < kArmDof; ++i) EXPECT_NEAR(tau[i], expected[i], 0.05) << "joint " << i;
}

TEST(Pr2Model, ToolReactionGivesTheLeverArms) {
  Pr2Model m;
  const ArmVector tau = m.WrenchTorques(Arm::kRight, ArmVector::Zero(), Eigen::Vector3d(0, 0, 10));
  EXPECT_NEAR(tau[1], 9.01, 1e-9);
  EXPECT_NEAR(tau[3], 5.01, 1e-9);
  EXPECT_NEAR(tau[5], 1.80, 1e-9);
}

TEST(Pr2Model, JacobianMatchesFiniteDifferences) {
  Pr2Model m({.torso_lift = 0.1});
  core::Rng rng(7);
  const double h = 1e-6;
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    for (int trial = 0; trial < 20; ++trial) {
      const ArmVector q = RandomWithinLimits(m, arm, rng);
      const ArmJacobian j = m.Jacobian(arm, q);
      const Eigen::Isometry3d t0 = m.ForwardKinematics(arm, q);
      for (int i = 0; i < kArmDof; ++i) {
        ArmVector qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const Eigen::Isometry3d tp = m.ForwardKinematics(arm, qp),
                                tm = m.ForwardKinematics(arm, qm);
        const Eigen::Vector3d dp = (tp.translation() - tm.translation()) / (2 * h);
        const Eigen::AngleAxisd aa(tp.linear() * tm.linear().transpose());
        const Eigen::Vector3d dw = aa.angle() * aa.axis() / (2 * h);
        // Central differences: error O(h^2) plus rounding O(eps/h) ~ 1e-10.
        EXPECT_LT((dp - j.block<3, 1>(0, i)).norm(), 1e-7);
        EXPECT_LT((dw - j.block<3, 1>(3, i)).norm(), 1e-7);
      }
      (void)t0;
    }
  }
}

TEST(Pr2Model, GravityIsMinusJacobianTransposeOfWeight) {
  // A payload's gravity torque equals the reaction torque of its weight at the tool.
  Pr2Model m;
  core::Rng rng(3);
  const ArmVector q = RandomWithinLimits(m, Arm::kLeft, rng);
  const ArmVector with =
      m.GravityTorques(Arm::kLeft, q, {.mass = 0.5, .com = Eigen::Vector3d::Zero()});
  const ArmVector without = m.GravityTorques(Arm::kLeft, q);
  const ArmVector expected = m.WrenchTorques(Arm::kLeft, q, Eigen::Vector3d(0, 0, -0.5 * 9.81));
  EXPECT_LT((with - without - expected).norm(), 1e-9);
}

TEST(Pr2Model, LimitsAreMirroredForTheLeftArm) {
  Pr2Model m;
  EXPECT_NEAR(m.limits(Arm::kRight).lower[0], -2.2854, 1e-4);
  EXPECT_NEAR(m.limits(Arm::kRight).upper[0], 0.7146, 1e-4);
  EXPECT_NEAR(m.limits(Arm::kLeft).lower[0], -0.7146, 1e-4);
  EXPECT_NEAR(m.limits(Arm::kLeft).upper[2], 3.9, 1e-9);
  EXPECT_DOUBLE_EQ(m.limits(Arm::kLeft).velocity[1], 2.082);
  EXPECT_DOUBLE_EQ(m.limits(Arm::kLeft).effort[6], 10.0);
  EXPECT_EQ(JointName(Arm::kLeft, 3), "l_elbow_flex_joint");
}

TEST(Pr2Model, ContinuousJointsWrapAndUnwrap) {
  Pr2Model m;
  ArmVector q = ArmVector::Zero();
  q[4] = 3 * M_PI + 0.1;
  q[6] = -7.0;
  q[0] = 5.0;  // revolute: not wrapped
  const ArmVector w = m.Wrap(Arm::kRight, q);
  EXPECT_NEAR(w[4], -M_PI + 0.1, 1e-12);
  EXPECT_NEAR(w[6], -7.0 + 2 * M_PI, 1e-12);
  EXPECT_EQ(w[0], 5.0);
  ArmVector ref = ArmVector::Zero();
  ref[4] = 6.0;
  EXPECT_NEAR(m.UnwrapNear(Arm::kRight, w, ref)[4], M_PI + 0.1, 1e-12);
  EXPECT_LT(
      (m.ForwardKinematics(Arm::kRight, w).matrix() - m.ForwardKinematics(Arm::kRight, q).matrix())
          .norm(),
      1e-9);
}

}  // namespace
}  // namespace assistopt::robot
