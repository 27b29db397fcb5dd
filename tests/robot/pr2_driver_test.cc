#include "robot/pr2_driver.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "robot/fake_driver.h"

namespace assistopt::robot {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

JointState FreshState(double stamp = 0.0) {
  JointState s;
  s.stamp = stamp;
  return s;
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(CommandArm, ClampsCommandsToJointLimits) {
  Pr2Model m;
  FakeDriver d(m);
  d.SetJointState(FreshState());
  ArmVector target = ArmVector::Zero();
  target[1] = 3.0;  // lift upper 1.3963
  target[3] = 0.5;  // elbow upper 0
  // Long duration so that only the position limits bite.
  const CommandReport r = d.CommandArm(Arm::kRight, target, 10.0);
  EXPECT_TRUE(r.accepted) << r.error;
  EXPECT_TRUE(r.position_clamped);
  EXPECT_NEAR(r.sent[1], 1.3963, 1e-12);
  EXPECT_NEAR(r.sent[3], 0.0, 1e-12);
  ASSERT_EQ(d.commands().size(), 1u);
  EXPECT_EQ(d.commands()[0].target, r.sent);
  EXPECT_TRUE(m.WithinLimits(Arm::kRight, d.commands()[0].target));
  EXPECT_EQ(d.counts().commands_sent, 1);
  EXPECT_EQ(d.counts().commands_clamped, 1);
}

TEST(CommandArm, ClampsCommandsToVelocityLimits) {
  Pr2Model m;
  FakeDriver d(m);
  d.SetJointState(FreshState());
  ArmVector target;
  target << -1.5, 1.2, -2.0, -2.0, 3.0, -2.0, 3.0;
  const CommandReport r = d.CommandArm(Arm::kRight, target, 0.5);
  EXPECT_TRUE(r.accepted) << r.error;
  EXPECT_TRUE(r.velocity_clamped);
  const ArmVector max_step = m.limits(Arm::kRight).velocity * 0.5;
  for (int i = 0; i < kArmDof; ++i) EXPECT_LE(std::abs(r.sent[i]), max_step[i] + 1e-12) << i;
  EXPECT_NEAR(r.sent[0], -max_step[0], 1e-12);
}

TEST(CommandArm, RefusesWhenTheStateIsStale) {
  Pr2Model m;
  FakeDriver d(m, {.state_timeout = 0.2});
  d.SetJointState(FreshState());
  EXPECT_TRUE(d.CommandArm(Arm::kRight, ArmVector::Zero(), 0.5).accepted);
  d.Wait(0.25);
  const CommandReport r = d.CommandArm(Arm::kRight, ArmVector::Zero(), 0.5);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(Contains(r.error, "0.25")) << r.error;  // names the age
  EXPECT_TRUE(Contains(r.error, "right")) << r.error;
  EXPECT_EQ(d.commands().size(), 1u);  // the refused one was not sent
  ASSERT_EQ(d.refusals().size(), 1u);  // and the backend was told
  EXPECT_EQ(d.refusals()[0], r.error);
  EXPECT_EQ(d.counts().commands_refused, 1);
}

TEST(CommandArm, RefusesWithoutAnyJointState) {
  Pr2Model m;
  FakeDriver d(m);
  // The old driver skipped the velocity clamp here and sent a 3 rad jump.
  ArmVector target = ArmVector::Zero();
  target[0] = -2.0;
  const CommandReport r = d.CommandArm(Arm::kRight, target, 0.5);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(Contains(r.error, "no joint state")) << r.error;
  EXPECT_TRUE(d.commands().empty());
  JointState s;
  s.stamp = kNan;  // a broken stamp is no stamp
  d.SetJointState(s);
  EXPECT_FALSE(d.CommandArm(Arm::kRight, target, 0.5).accepted);
  EXPECT_TRUE(d.commands().empty());
}

TEST(CommandArm, RefusesNonFiniteTargetsAndBadDurationsWithoutThrowing) {
  Pr2Model m;
  FakeDriver d(m);
  d.SetJointState(FreshState());
  ArmVector bad = ArmVector::Zero();
  bad[2] = kNan;
  CommandReport r = d.CommandArm(Arm::kLeft, bad, 0.5);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(Contains(r.error, "l_upper_arm_roll_joint")) << r.error;
  bad[2] = kInf;
  EXPECT_FALSE(d.CommandArm(Arm::kLeft, bad, 0.5).accepted);
  for (double duration : {0.0, -1.0, 0.01, 61.0, kInf, kNan}) {
    r = d.CommandArm(Arm::kLeft, ArmVector::Zero(), duration);
    EXPECT_FALSE(r.accepted) << duration;
    EXPECT_TRUE(Contains(r.error, "duration")) << r.error;
  }
  EXPECT_TRUE(d.commands().empty());
  EXPECT_TRUE(d.CommandArm(Arm::kLeft, ArmVector::Zero(), 60.0).accepted);  // max_duration
}

TEST(CommandArm, RefusesANonFiniteOrImpossibleMeasuredAngle) {
  Pr2Model m;
  FakeDriver d(m);
  JointState s = FreshState();
  s.position[7 + 3] = kNan;  // left elbow
  d.SetJointState(s);
  CommandReport r = d.CommandArm(Arm::kLeft, ArmVector::Zero(), 0.5);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(Contains(r.error, "l_elbow_flex_joint")) << r.error;
  EXPECT_TRUE(d.CommandArm(Arm::kRight, ArmVector::Zero(), 0.5).accepted);  // other arm fine
  s.position[7 + 3] = 0.2;  // elbow upper limit 0; margin 0.05
  d.SetJointState(s);
  r = d.CommandArm(Arm::kLeft, ArmVector::Zero(), 0.5);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(Contains(r.error, "limit_margin")) << r.error;
  s.position[7 + 3] = 0.03;  // a small overshoot is the limit itself
  d.SetJointState(s);
  r = d.CommandArm(Arm::kLeft, ArmVector::Zero(), 0.5);
  EXPECT_TRUE(r.accepted) << r.error;
  EXPECT_EQ(r.sent[3], 0.0);
}

TEST(CommandArm, ReportsARefusalByTheBackend) {
  Pr2Model m;
  FakeDriver d(m);
  d.SetJointState(FreshState());
  d.set_refuse_commands("safe stop: /joint_states is stale");
  const CommandReport r = d.CommandArm(Arm::kRight, ArmVector::Zero(), 0.5);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(Contains(r.error, "safe stop: /joint_states is stale")) << r.error;
  EXPECT_TRUE(d.commands().empty());
  EXPECT_TRUE(d.refusals().empty());  // the backend knows its own refusals
  EXPECT_EQ(d.counts().commands_refused, 1);
  EXPECT_EQ(d.counts().commands_sent, 0);
}

TEST(CommandArm, UnwrapsContinuousJointsNextToTheCurrentAngle) {
  Pr2Model m;
  FakeDriver d(m);
  JointState s = FreshState();
  s.position[4] = 3.0;  // r_forearm_roll
  d.SetJointState(s);
  ArmVector target = ArmVector::Zero();
  target[4] = -3.0;  // same as 3.28: a short turn, not a 6 rad one
  const CommandReport r = d.CommandArm(Arm::kRight, target, 0.5);
  EXPECT_NEAR(r.sent[4], 2 * M_PI - 3.0, 1e-9);
}

TEST(CommandArm, TurnsAnAccumulatedWristTheShortWayNearPi) {
  Pr2Model m;
  FakeDriver d(m);
  JointState s = FreshState();
  s.position[6] = 3.1 + 4 * M_PI;  // r_wrist_roll, two turns on: the robot reports 15.67
  d.SetJointState(s);
  ArmVector target = ArmVector::Zero();
  target[6] = -3.1;
  const CommandReport r = d.CommandArm(Arm::kRight, target, 0.5);
  ASSERT_TRUE(r.accepted) << r.error;
  EXPECT_FALSE(r.velocity_clamped);  // 0.08 rad, not 6.2 rad (or 31 rad)
  EXPECT_NEAR(r.sent[6], 6 * M_PI - 3.1, 1e-9);
}

TEST(CommandArm, DrivesAContinuousJointPastPiAndReadsItBackThere) {
  Pr2Model m;
  FakeDriver d(m);
  d.SetJointState(FreshState());
  d.set_track_commands(true);  // the fake reports what it was sent, like the robot
  ArmVector target = ArmVector::Zero();
  for (int k = 1; k <= 10; ++k) {
    target[4] = 0.5 * k;  // forearm roll 0.5 .. 5.0 rad
    ASSERT_TRUE(d.CommandArm(Arm::kRight, target, 0.5).accepted);
    d.Wait(0.5);
  }
  JointState s;
  ASSERT_TRUE(d.ReadJointState(&s));
  EXPECT_NEAR(s.position[4], 5.0, 1e-12);  // not 5 - 2 pi
}

TEST(ReadJointState, RefusesAStaleOrMissingState) {
  Pr2Model m;
  FakeDriver d(m, {.state_timeout = 0.2});
  JointState out;
  std::string error;
  EXPECT_FALSE(d.ReadJointState(&out, &error));
  EXPECT_TRUE(Contains(error, "no joint state")) << error;
  d.SetJointState(FreshState());
  EXPECT_TRUE(d.ReadJointState(&out, &error));
  d.Wait(0.3);
  EXPECT_FALSE(d.ReadJointState(&out, &error));
  EXPECT_TRUE(Contains(error, "0.3")) << error;
  EXPECT_EQ(d.counts().reads_refused, 2);
}

TEST(ReadJointState, RefusesNonFiniteValuesNamingTheJoint) {
  Pr2Model m;
  FakeDriver d(m);
  JointState s = FreshState();
  s.effort[9] = kNan;  // l_upper_arm_roll
  d.SetJointState(s);
  JointState out;
  std::string error;
  EXPECT_FALSE(d.ReadJointState(&out, &error));
  EXPECT_TRUE(Contains(error, "effort of l_upper_arm_roll_joint")) << error;
}

TEST(ReadJointStatesSince, WithoutAHistoryGivesTheLatestStateWhenNewerAndRefusesANonFiniteOne) {
  Pr2Model m;
  FakeDriver d(m);
  std::vector<JointState> states;
  std::string error;
  EXPECT_TRUE(d.ReadJointStatesSince(-10, &states, &error));
  EXPECT_TRUE(states.empty());  // nothing received yet (its stamp -1 is after -10, yet not a state)
  d.SetJointState(FreshState());  // stamped 0
  ASSERT_TRUE(d.ReadJointStatesSince(-0.5, &states, &error)) << error;
  ASSERT_EQ(states.size(), 1u);
  EXPECT_TRUE(d.ReadJointStatesSince(0.0, &states, &error));
  EXPECT_TRUE(states.empty());  // not after `since`
  JointState bad = FreshState();
  bad.effort[2] = kNan;
  d.SetJointState(bad);
  EXPECT_FALSE(d.ReadJointStatesSince(-0.5, &states, &error));
  EXPECT_TRUE(Contains(error, "effort of r_upper_arm_roll_joint is not finite")) << error;
  EXPECT_TRUE(states.empty());
  EXPECT_EQ(d.counts().reads_refused, 1);
}

ObjectBox GoodBox(double stamp) {
  ObjectBox b;
  b.position << 0.6, -0.1, 0.9;
  b.size << 0.2, 0.2, 0.03;
  b.stamp = stamp;
  return b;
}

TEST(GetObjectBox, RefusesAStaleBoxNamingTheAge) {
  Pr2Model m;
  FakeDriver d(m, {.box_timeout = 1.0});
  ObjectBox b;
  std::string error;
  EXPECT_FALSE(d.GetObjectBox(&b, &error));  // none set
  d.SetObjectBox(GoodBox(0.0));
  EXPECT_TRUE(d.GetObjectBox(&b, &error)) << error;
  d.Wait(1.5);
  EXPECT_FALSE(d.GetObjectBox(&b, &error));
  EXPECT_TRUE(Contains(error, "object box is 1.5")) << error;
}

TEST(GetObjectBox, RefusesAMalformedBox) {
  Pr2Model m;
  FakeDriver d(m);
  ObjectBox b = GoodBox(0.0), out;
  std::string error;
  b.orientation = Eigen::Quaterniond(0.9, 0.0, 0.0, 0.0);  // not normalised
  d.SetObjectBox(b);
  EXPECT_FALSE(d.GetObjectBox(&out, &error));
  EXPECT_TRUE(Contains(error, "quaternion")) << error;
  b = GoodBox(0.0);
  b.size[1] = kNan;
  d.SetObjectBox(b);
  EXPECT_FALSE(d.GetObjectBox(&out, &error));
  EXPECT_TRUE(Contains(error, "non-finite")) << error;
  b = GoodBox(0.0);
  b.orientation = Eigen::Quaterniond(std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5));
  d.SetObjectBox(b);
  EXPECT_TRUE(d.GetObjectBox(&out, &error)) << error;
}

TEST(GetCameraImage, RefusesAStaleOrMisSizedImage) {
  Pr2Model m;
  FakeDriver d(m, {.image_timeout = 2.0});
  RgbImage img, out;
  std::string error;
  EXPECT_TRUE(d.GetCameraImage(&out, &error)) << error;  // the default 4 x 4
  img.width = 4;
  img.height = 3;
  img.rgb.assign(4 * 4 * 3, 0);  // one row too many
  img.stamp = 0.0;
  d.SetCameraImage(img);
  EXPECT_FALSE(d.GetCameraImage(&out, &error));
  EXPECT_TRUE(Contains(error, "4 x 3 with 48 bytes")) << error;
  img.rgb.resize(4 * 3 * 3);
  d.SetCameraImage(img);
  EXPECT_TRUE(d.GetCameraImage(&out, &error)) << error;
  d.Wait(2.5);
  EXPECT_FALSE(d.GetCameraImage(&out, &error));
  EXPECT_TRUE(Contains(error, "camera image is 2.5")) << error;
  img.stamp = -1.0;  // unknown capture time
  d.SetCameraImage(img);
  EXPECT_FALSE(d.GetCameraImage(&out, &error));
}

TEST(SetFaucet, ReportsAToggleThatDidNotHappen) {
  Pr2Model m;
  FakeDriver d(m);
  std::string error;
  EXPECT_TRUE(d.SetFaucet(true, &error));
  d.set_faucet_works(false);
  EXPECT_FALSE(d.SetFaucet(false, &error));
  EXPECT_TRUE(Contains(error, "SetFaucet(off)")) << error;
  EXPECT_TRUE(d.faucet_on());  // still running
  d.set_gripper_works(false);
  EXPECT_FALSE(d.SetGripper(Arm::kRight, true, &error));
  EXPECT_TRUE(Contains(error, "SetGripper(right, open)")) << error;
  EXPECT_EQ(d.counts().faucet_failures, 1);
  EXPECT_EQ(d.counts().gripper_failures, 1);
}

TEST(DriverOptions, BadValuesAreErrorsNamingThem) {
  std::string error;
  EXPECT_TRUE(DriverOptions{}.IsValid(&error)) << error;
  EXPECT_FALSE((DriverOptions{.min_duration = 0.5, .max_duration = 0.1}).IsValid(&error));
  EXPECT_TRUE(Contains(error, "max_duration")) << error;
  EXPECT_FALSE((DriverOptions{.box_timeout = kNan}).IsValid(&error));
  EXPECT_TRUE(Contains(error, "box_timeout")) << error;
  EXPECT_FALSE((DriverOptions{.limit_margin = -1}).IsValid(&error));
  EXPECT_THROW(FakeDriver(Pr2Model(), {.state_timeout = 0}), std::invalid_argument);
}

// ---- The property: whatever reaches the backend is safe, or nothing does. ----

// A value from a mix of ordinary, extreme and broken ones.
double Pick(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(0, 1);
  const double c = u(rng);
  if (c < 0.70) return lo + (hi - lo) * u(rng);
  if (c < 0.80) return (u(rng) < 0.5 ? -1 : 1) * std::pow(10.0, 1 + 300 * u(rng));
  if (c < 0.85) return kNan;
  if (c < 0.90) return u(rng) < 0.5 ? kInf : -kInf;
  return (u(rng) < 0.5 ? lo : hi) + (u(rng) - 0.5) * 0.2;  // near a limit
}

// A joint state: missing, broken, stale or fresh stamps; angles across (and a few far
// outside) the limits, continuous joints accumulated to +-40 rad; some broken values.
JointState RandomState(std::mt19937_64& rng, const Pr2Model& m, double now) {
  std::uniform_real_distribution<double> u(0, 1);
  JointState s;
  const double sc = u(rng);
  s.stamp = sc < 0.05   ? -1.0
            : sc < 0.08 ? kNan
            : sc < 0.25 ? now - 0.5 - 5 * u(rng)  // stale
                        : now - 0.5 * u(rng);
  for (int i = 0; i < kNumArmJoints; ++i) {
    const JointLimits& lim = m.limits(static_cast<Arm>(i / kArmDof));
    const int j = i % kArmDof;
    const double lo = lim.continuous[j] ? -40.0 : lim.lower[j] - 0.03;
    const double hi = lim.continuous[j] ? 40.0 : lim.upper[j] + 0.03;
    s.position[i] = u(rng) < 0.03 ? Pick(rng, lo, hi) : lo + (hi - lo) * u(rng);
    s.effort[i] = Pick(rng, -30, 30);
  }
  return s;
}

// Targets within 1 rad of the limits, and extreme or broken ones.
ArmVector RandomTarget(std::mt19937_64& rng, const JointLimits& lim) {
  std::uniform_real_distribution<double> u(0, 1);
  ArmVector target;
  for (int j = 0; j < kArmDof; ++j) {
    const double lo = lim.continuous[j] ? -10.0 : lim.lower[j] - 1.0;
    const double hi = lim.continuous[j] ? 10.0 : lim.upper[j] + 1.0;
    target[j] = u(rng) < 0.8 ? lo + (hi - lo) * u(rng) : Pick(rng, lo, hi);
  }
  return target;
}

double RandomDuration(std::mt19937_64& rng, const DriverOptions& o) {
  std::uniform_real_distribution<double> u(0, 1);
  const double dc = u(rng);
  if (dc < 0.6) return 0.05 + 2 * u(rng);
  if (dc < 0.7) return std::pow(10.0, -12 + 10 * u(rng));  // tiny
  if (dc < 0.8) return std::pow(10.0, 1 + 300 * u(rng));   // huge
  if (dc < 0.85) return -u(rng);
  if (dc < 0.9) return u(rng) < 0.5 ? kNan : kInf;
  return o.min_duration + (o.max_duration - o.min_duration) * u(rng);
}

// The contract's verdict, worked out independently of the driver.
bool Legal(const Pr2Model& m, const DriverOptions& o, Arm arm, const JointState& s, double now,
           const ArmVector& target, double duration) {
  const JointLimits& lim = m.limits(arm);
  const ArmVector q = s.arm_position(arm);
  bool legal = target.allFinite() && std::isfinite(duration) && duration >= o.min_duration &&
               duration <= o.max_duration && s.stamp >= 0 && now - s.stamp <= o.state_timeout &&
               q.allFinite();
  for (int j = 0; j < kArmDof && legal; ++j) {
    legal = lim.continuous[j]
                ? std::abs(q[j]) <= kMaxAccumulatedAngle
                : q[j] >= lim.lower[j] - o.limit_margin && q[j] <= lim.upper[j] + o.limit_margin;
  }
  return legal;
}

// Whether a sent target is inside the revolute limits and within reach of the measured
// angle q: v_max * duration, plus at most the overshoot (<= limit_margin) that the clamp
// into the limits takes back; continuous joints also at most pi (the short way).
bool Safe(const JointLimits& lim, const ArmVector& q, const ArmVector& sent, double duration) {
  for (int j = 0; j < kArmDof; ++j) {
    const double step = std::abs(sent[j] - q[j]);
    const double vmax = lim.velocity[j] * duration;
    if (!std::isfinite(sent[j])) return false;
    if (lim.continuous[j]) {
      if (step > std::min(vmax, M_PI) + 1e-9) return false;
      continue;
    }
    if (sent[j] < lim.lower[j] || sent[j] > lim.upper[j]) return false;
    const double over = std::max({0.0, lim.lower[j] - q[j], q[j] - lim.upper[j]});
    if (step > vmax + over + 1e-9) return false;
  }
  return true;
}

TEST(CommandArm, EverySentCommandIsInsideThePositionAndVelocityLimits) {
  const Pr2Model m;
  const DriverOptions o;
  FakeDriver d(m, o);
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(0, 1);
  constexpr int kN = 100000;
  long long sent = 0, refused = 0, backend_refused = 0, wrong_verdict = 0, unsafe = 0;
  std::string first_problem;
  auto problem = [&](int n, const std::string& what) {
    if (first_problem.empty()) first_problem = "case " + std::to_string(n) + ": " + what;
  };
  const auto t0 = std::chrono::steady_clock::now();
  for (int n = 0; n < kN; ++n) {
    d.Wait(0.01);
    const Arm arm = u(rng) < 0.5 ? Arm::kRight : Arm::kLeft;
    const JointState s = RandomState(rng, m, d.Now());
    d.SetJointState(s);
    const ArmVector target = RandomTarget(rng, m.limits(arm));
    const double duration = RandomDuration(rng, o);
    const bool backend_ok = u(rng) > 0.05;
    d.set_refuse_commands(backend_ok ? "" : "scripted refusal");
    const bool legal = Legal(m, o, arm, s, d.Now(), target, duration);

    const size_t before = d.commands().size();
    const CommandReport r = d.CommandArm(arm, target, duration);
    const bool reached = d.commands().size() > before;
    if (r.accepted != (legal && backend_ok) || reached != r.accepted) {
      ++wrong_verdict;
      problem(n, "accepted " + std::to_string(r.accepted) + ", expected " +
                     std::to_string(legal && backend_ok) + ": " + r.error);
    }
    if (!r.accepted) {
      (legal ? backend_refused : refused)++;
      if (r.error.empty()) problem(n, "a refusal without a reason");
      continue;
    }
    ++sent;
    const FakeDriver::Command& c = d.commands().back();
    if (c.arm != arm || c.duration != duration || c.target != r.sent ||
        !Safe(m.limits(arm), s.arm_position(arm), c.target, duration)) {
      ++unsafe;
      problem(n, "an unsafe command reached the backend");
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << kN << " random commands: " << sent << " sent, " << refused
            << " refused by the driver, " << backend_refused << " by the backend; " << seconds
            << " s\n";
  EXPECT_EQ(wrong_verdict, 0) << first_problem;
  EXPECT_EQ(unsafe, 0) << first_problem;
  EXPECT_EQ(d.counts().commands_sent, sent);
  EXPECT_EQ(d.counts().commands_refused, refused + backend_refused);
  // Both outcomes are exercised in bulk.
  EXPECT_GT(sent, kN / 10);
  EXPECT_GT(refused, kN / 10);
  EXPECT_GT(backend_refused, kN / 100);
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
