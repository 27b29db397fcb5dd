#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/dataset_io.h"
#include "robot/fake_driver.h"
#include "robot/sim/sim_pr2.h"
#include "robot/washing/trajectories.h"

namespace assistopt::robot::washing {
namespace {

// A fake robot that reaches every command at once, holding a box in the right hand.
struct FakeRobot {
  Pr2Model model{Pr2ModelOptions{.torso_lift = 0.2}};
  FakeDriver driver{model};
  FakeRobot() {
    JointState s;
    s.position.head<7>() = sim::SimPr2::DefaultStart(model, Arm::kRight);
    s.position.tail<7>() = sim::SimPr2::DefaultStart(model, Arm::kLeft);
    s.stamp = 0;
    driver.SetJointState(s);
    driver.set_track_commands(true);
    ObjectBox b;
    const Eigen::Isometry3d tool =
        model.ForwardKinematics(Arm::kRight, s.arm_position(Arm::kRight));
    b.position = tool * Eigen::Vector3d(0.11, 0, 0.01);
    b.orientation = Eigen::Quaterniond(tool.linear());
    b.size << 0.245, 0.245, 0.022;
    b.stamp = 0;
    driver.SetObjectBox(b);
    driver.set_live_box(true);  // the recogniser keeps seeing the box
  }
};

TEST(RunRinse, RecordsTheWashingLayoutAndTogglesTheFaucet) {
  FakeRobot robot;
  RinseOptions o;
  o.steps = 20;
  o.object = "round_plate";
  const EpisodeRecord r = RunRinse(robot.driver, SinkGeometry{}, o);
  const core::Layout layout = core::Layout::Washing();
  ASSERT_EQ(r.episode.length(), 20);
  ASSERT_EQ(r.episode.x.cols(), layout.dim());
  EXPECT_EQ(r.episode.task, "rinse");
  // A sway target at its extreme can be out of the branch's reach (one branch, no random
  // restarts: trajectories.cc): counted, approached, never a jump (below).
  EXPECT_LE(r.ik_failures, 4);
  EXPECT_EQ(r.faucet_failures, 0);
  EXPECT_FALSE(robot.driver.faucet_on());  // turned on, then off again
  for (int t = 0; t < r.episode.length(); ++t) EXPECT_EQ(r.episode.x(t, layout.p_index()), 0.0);
  // Both hands get one 0.5 s target per 2 Hz step (the faucet hand's moves are spread over
  // 3 steps by PlanFaucet), and consecutive targets stay on one IK branch.
  int right = 0, left = 0;
  ArmVector previous[2];
  bool seen[2] = {false, false};
  for (const auto& c : robot.driver.commands()) {
    EXPECT_TRUE(robot.model.WithinLimits(c.arm, c.target, 1e-9));
    EXPECT_DOUBLE_EQ(c.duration, 0.5);
    const int a = static_cast<int>(c.arm);
    if (seen[a]) EXPECT_LT((c.target - previous[a]).cwiseAbs().maxCoeff(), 0.5);
    previous[a] = c.target;
    seen[a] = true;
    (c.arm == Arm::kRight ? right : left) += 1;
  }
  EXPECT_EQ(right, 20);
  EXPECT_EQ(left, 20);
  // u is the measured angles: the fake reached the last commands.
  const auto& last = robot.driver.commands().back();
  EXPECT_NEAR(r.episode.x(19, layout.u().begin + 7 + 3), last.target[3], 1e-12);
}

TEST(RunRinse, RefusesAStaleStateAtTheStart) {
  FakeRobot robot;
  robot.driver.Wait(5.0);  // the last state is 5 s old
  RinseOptions o;
  o.steps = 20;
  EXPECT_THROW(RunRinse(robot.driver, SinkGeometry{}, o), std::runtime_error);
}

TEST(RunRinse, AFaucetThatDoesNotTurnOnIsReportedNotCompleted) {
  FakeRobot robot;
  robot.driver.set_faucet_works(false);
  RinseOptions o;
  o.steps = 20;
  const EpisodeRecord r = RunRinse(robot.driver, SinkGeometry{}, o);
  EXPECT_EQ(r.episode.outcome, "faucet_failed");
  EXPECT_EQ(r.faucet_failures, 2);  // tried twice, as planned
  EXPECT_NE(r.last_refusal.find("SetFaucet(on)"), std::string::npos) << r.last_refusal;
  EXPECT_EQ(robot.driver.counts().faucet_failures, 2);
}

TEST(RunRinse, AFaucetLeftRunningIsReported) {
  FakeRobot robot;
  RinseOptions o;
  o.steps = 20;
  WashingHooks hooks;
  // Break the faucet once the water is on, before the episode turns it off.
  hooks.assistance = [&](double, double) {
    if (robot.driver.faucet_on()) robot.driver.set_faucet_works(false);
    return 0.0;
  };
  const EpisodeRecord r = RunRinse(robot.driver, SinkGeometry{}, o, hooks);
  EXPECT_EQ(r.episode.outcome, "faucet_failed");
  EXPECT_TRUE(robot.driver.faucet_on());
  EXPECT_EQ(r.faucet_failures, 2);
}

TEST(RunRinse, CompletesWhenEverythingWorks) {
  FakeRobot robot;
  RinseOptions o;
  o.steps = 20;
  const EpisodeRecord r = RunRinse(robot.driver, SinkGeometry{}, o);
  EXPECT_EQ(r.episode.outcome, "completed");
  EXPECT_EQ(r.refused_commands, 0);
  EXPECT_EQ(r.episode.extra.at("refused_commands"), "0");
}

TEST(RunScrub, CountsRefusedCommandsAndKeepsTheLastTargetSent) {
  FakeRobot robot;
  robot.driver.set_live_state(true);  // the robot keeps publishing while it refuses
  ScrubOptions o;
  o.steps = 6;
  robot.driver.set_refuse_commands("safe stop: scripted");
  const EpisodeRecord r = RunScrub(robot.driver, o);
  EXPECT_EQ(r.refused_commands, 12);  // both arms, every step
  EXPECT_EQ(r.episode.outcome, "commands_refused");
  EXPECT_NE(r.last_refusal.find("safe stop: scripted"), std::string::npos) << r.last_refusal;
  EXPECT_TRUE(robot.driver.commands().empty());
  // The recorded targets stay the measured start: nothing new was sent.
  JointState s;
  ASSERT_TRUE(robot.driver.ReadJointState(&s));
  for (const JointVector& c : r.commands) EXPECT_EQ(c, s.position);
}

TEST(RunScrub, HoldsTheRightHandStill) {
  FakeRobot robot;
  ScrubOptions o;
  o.steps = 15;
  const EpisodeRecord r = RunScrub(robot.driver, o);
  ASSERT_EQ(r.episode.length(), 15);
  EXPECT_EQ(r.ik_failures, 0);
  const ArmVector first = robot.driver.commands()[0].target;
  for (const auto& c : robot.driver.commands()) {
    if (c.arm == Arm::kRight) {
      EXPECT_LT((c.target - first).norm(), 1e-12);
    }
  }
}

// Exploration noise moves the optimised arm's commands off the geometric ones by an AR(1)
// offset of about the std, leaves the other arm alone, is the same for the same seed, and is
// off by default.
TEST(RunScrub, ExplorationNoiseOffsetsTheSpongeArmsCommandsOnly) {
  auto commands = [](double std, unsigned long long seed) {
    FakeRobot robot;
    ScrubOptions o;
    o.steps = 40;
    o.seed = seed;
    o.explore_std = std;
    RunScrub(robot.driver, o);
    return robot.driver.commands();
  };
  const auto plain = commands(0.0, 3), noisy = commands(0.05, 3), again = commands(0.05, 3);
  ASSERT_EQ(plain.size(), noisy.size());
  ASSERT_EQ(noisy.size(), again.size());
  double sum_sq = 0;
  int n = 0;
  for (size_t i = 0; i < plain.size(); ++i) {
    EXPECT_EQ(noisy[i].target, again[i].target) << i;  // deterministic by seed
    const ArmVector d = noisy[i].target - plain[i].target;
    if (plain[i].arm == Arm::kRight) {
      EXPECT_LT(d.norm(), 1e-12) << i;  // the dish hand holds still as before
    } else {
      sum_sq += d.squaredNorm();
      n += 7;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_GT(rms, 0.02);  // about the std (joint limits and velocity clamps cut some)
  EXPECT_LT(rms, 0.1);
  ScrubOptions bad;
  bad.explore_std = -0.1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("explore_std = -0.1"), std::string::npos) << error;
  bad.explore_std = 0.05;
  bad.explore_correlation = 1.0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("explore_correlation"), std::string::npos) << error;
}

TEST(RinseOptions, BadValuesAreErrorsNamingThem) {
  FakeRobot robot;
  RinseOptions o;
  o.steps = 3;
  try {
    RunRinse(robot.driver, SinkGeometry{}, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("steps = 3"), std::string::npos) << e.what();
  }
}

// ---- On the simulated PR2. ----

struct SimRun {
  Pr2Model model{Pr2ModelOptions{.torso_lift = 0.2}};
  std::unique_ptr<sim::SimPr2> robot;
  WashingHooks hooks;
  explicit SimRun(unsigned long long seed, bool person = true) {
    sim::SimOptions o;
    o.seed = seed;
    o.person.enabled = person;
    robot = std::make_unique<sim::SimPr2>(model, o);
    hooks.on_phase = [this](WashPhase p) { robot->SetPhase(p); };
    hooks.assistance = [this](double a, double b) {
      return robot->AssistedBetween(a, b) ? 1.0 : 0.0;
    };
  }
  SinkGeometry sink() const { return {robot->sink().spout, robot->sink().handle}; }
};

TEST(SimWashing, CoverageGrowsWhileRinsing) {
  SimRun run(3);
  RinseOptions o;
  o.steps = 16;
  std::vector<double> coverage;
  WashingHooks hooks = run.hooks;
  auto p = hooks.assistance;
  hooks.assistance = [&](double a, double b) {
    coverage.push_back(run.robot->surface().Coverage());
    return p(a, b);
  };
  const EpisodeRecord r = RunRinse(*run.robot, run.sink(), o, hooks);
  EXPECT_EQ(r.faucet_failures, 0);
  EXPECT_EQ(r.refused_commands, 0);
  EXPECT_EQ(r.episode.outcome, "completed") << r.last_refusal;
  ASSERT_EQ(coverage.size(), 16u);
  EXPECT_EQ(coverage[1], 0.0);  // water not yet on
  for (size_t i = 1; i < coverage.size(); ++i) EXPECT_GE(coverage[i], coverage[i - 1]);
  EXPECT_GT(coverage.back(), 0.2);
  const sim::SimMetrics m = run.robot->Metrics();
  EXPECT_GT(m.rays_hit, 100);
  EXPECT_GE(m.splash, 0.0);
  EXPECT_LE(m.splash, 1.0);
  EXPECT_FALSE(run.robot->faucet_on());
}

// K efforts per step from the stream: the last is the step's own, the others the states of
// the period at its evenly spaced instants (zero-order hold), so they differ from it.
TEST(SimWashing, KeepsEffortSamplesInsideEachStep) {
  SimRun run(2, /*person=*/false);
  ScrubOptions o;
  o.steps = 8;
  o.frames = 0;
  o.effort_samples = 5;
  o.sponge_face = sim::SpongeGeometry{}.face();
  const EpisodeRecord r = RunScrub(*run.robot, o, run.hooks);
  const core::Layout layout = core::Layout::Washing();
  ASSERT_EQ(r.sampled_effort.rows(), 8);
  ASSERT_EQ(r.sampled_effort.cols(), 14 * 5);
  EXPECT_EQ(r.sampled_effort.rightCols(14), r.episode.x.middleCols(layout.s_robot().begin, 14));
  EXPECT_GT((r.sampled_effort.leftCols(14) - r.sampled_effort.rightCols(14)).cwiseAbs().maxCoeff(),
            0.01);
  o.effort_samples = 0;
  EXPECT_THROW(RunScrub(*run.robot, o, run.hooks), std::invalid_argument);
}

TEST(SimWashing, DirtShrinksWhileScrubbing) {
  SimRun run(2);
  ScrubOptions o;
  o.steps = 30;
  o.sponge_face = sim::SpongeGeometry{}.face();
  const double before = run.robot->surface().DirtLeft();
  RunScrub(*run.robot, o, run.hooks);
  const sim::SimMetrics m = run.robot->Metrics();
  EXPECT_EQ(before, 1.0);
  EXPECT_LT(m.dirt_left, 0.95);
  EXPECT_GT(m.max_sponge_force, 1.0);
  EXPECT_TRUE(run.robot->holding());
}

// Largest recorded |l_shoulder_pan effort| (2 Hz) over a 20-step rinse.
double MaxLeftPanEffort(int faucet_move_steps) {
  SimRun run(3, /*person=*/false);
  RinseOptions o;
  o.steps = 20;
  o.faucet_move_steps = faucet_move_steps;
  double max_pan = 0;
  const EpisodeRecord r = RunRinse(*run.robot, run.sink(), o, run.hooks);
  EXPECT_EQ(r.faucet_failures, 0);
  const core::Layout layout = core::Layout::Washing();
  for (int t = 0; t < r.episode.length(); ++t)
    max_pan = std::max(max_pan, std::abs(r.episode.x(t, layout.s_robot().begin + 7)));
  return max_pan;
}

TEST(SimWashing, TheLeftHandReachesTheFaucetWithoutSaturatingTheShoulder) {
  const double smooth = MaxLeftPanEffort(3), jump = MaxLeftPanEffort(1);
  RecordProperty("max_pan_effort_3_steps", std::to_string(smooth));
  RecordProperty("max_pan_effort_1_step", std::to_string(jump));
  EXPECT_LT(smooth, 20.0) << "one-step jump: " << jump;  // l_shoulder_pan limit 30 N*m
  EXPECT_GT(jump, smooth);
}

TEST(SimWashing, SameSeedGivesTheSameEpisode) {
  auto episode = [](unsigned long long seed) {
    SimRun run(seed);
    RinseOptions o;
    o.steps = 14;
    o.seed = seed;
    return RunRinse(*run.robot, run.sink(), o, run.hooks).episode.x;
  };
  const core::StepMatrix a = episode(9), b = episode(9), c = episode(10);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

}  // namespace
}  // namespace assistopt::robot::washing
