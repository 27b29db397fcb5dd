#include "robot/ik.h"

#include <gtest/gtest.h>

#include "core/random.h"

namespace assistopt::robot {
namespace {

TEST(SolveIk, RoundTripsRandomReachablePoses) {
  Pr2Model m({.torso_lift = 0.2});
  core::Rng rng(11);
  int ok = 0, total = 0;
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    const JointLimits& l = m.limits(arm);
    for (int trial = 0; trial < 100; ++trial) {
      ArmVector q_true, q_start;
      for (int i = 0; i < kArmDof; ++i) {
        const double lo = l.continuous[i] ? -M_PI : l.lower[i],
                     hi = l.continuous[i] ? M_PI : l.upper[i];
        q_true[i] = rng.Uniform(lo, hi);
        // Warm start: the current angles, somewhere near (as in a 2 Hz stream, up to ~0.3 rad).
        q_start[i] = std::clamp(q_true[i] + rng.Uniform(-0.3, 0.3), lo, hi);
      }
      const Eigen::Isometry3d target = m.ForwardKinematics(arm, q_true);
      const IkResult r =
          SolveIk(m, arm, target, q_start, {.seed = static_cast<unsigned long long>(trial)});
      ++total;
      if (!r.ok()) continue;
      ++ok;
      const Eigen::Isometry3d got = m.ForwardKinematics(arm, r.q);
      EXPECT_LT((got.translation() - target.translation()).norm(), 1e-3);
      const Eigen::AngleAxisd aa(got.linear() * target.linear().transpose());
      EXPECT_LT(std::abs(aa.angle()), 0.01);
      EXPECT_TRUE(m.WithinLimits(arm, r.q, 1e-9));
    }
  }
  EXPECT_EQ(ok, total);
}

TEST(SolveIk, ReportsAnUnreachableTarget) {
  Pr2Model m;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() << 2.0, -0.2, 0.8;  // 2 m in front: beyond the 0.9 m reach
  const IkResult r = SolveIk(m, Arm::kRight, target, ArmVector::Zero(), {.max_restarts = 2});
  EXPECT_EQ(r.status, IkStatus::kUnreachable);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("unreachable"), std::string::npos);
  EXPECT_GT(r.position_error, 0.9);
  EXPECT_TRUE(m.WithinLimits(Arm::kRight, r.q));
}

TEST(SolveIk, RejectsBadOptionsWithTheValue) {
  Pr2Model m;
  try {
    SolveIk(m, Arm::kRight, Eigen::Isometry3d::Identity(), ArmVector::Zero(),
            {.position_tolerance = -1});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("position_tolerance = -1"), std::string::npos) << e.what();
  }
}

TEST(SolveIk, WarmStartNearTheSolutionNeedsOneStart) {
  Pr2Model m;
  ArmVector q;
  q << -0.3, 0.4, -1.0, -1.2, 0.5, -0.8, 0.2;
  const IkResult r =
      SolveIk(m, Arm::kRight, m.ForwardKinematics(Arm::kRight, q), q + ArmVector::Constant(0.05));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.starts, 1);
}

}  // namespace
}  // namespace assistopt::robot
