// Tests of robot/washing/wash_controller (issue 11).
#include "robot/washing/wash_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "core/random.h"
#include "core/trainer.h"
#include "robot/fake_driver.h"
#include "solvers/registry.h"

namespace assistopt::robot::washing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The simulator's start pose (SimPr2::DefaultStart) solved here: right tool over the basin
// holding a dish, left hand at rest beside it.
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
    state.position << SolveIk(model, Arm::kRight, right, wr, {.seed = 5}).q,
        SolveIk(model, Arm::kLeft, left, wl, {.seed = 5}).q;
    for (int i = 0; i < 14; ++i) state.effort[i] = 0.5 * std::sin(1.0 + i);
    state.stamp = 0;
    const Eigen::Isometry3d tool = model.ForwardKinematics(Arm::kRight, state.position.head<7>());
    box.position = tool * Eigen::Vector3d(0.11, 0, 0.01);
    box.orientation = Eigen::Quaterniond(tool.linear());
    box.size << 0.245, 0.245, 0.022;
    box.stamp = 0;
  }
  Eigen::Vector3d Dirt() const { return BoxPose(box) * Eigen::Vector3d(0.05, 0.02, -0.007); }
};

const Start& TheStart() {
  static const Start* s = new Start();
  return *s;
}

// A fake robot reaching every command at once (state stamped at the command).
struct Robot {
  FakeDriver driver;
  explicit Robot(double timeout = 1.0)
      : driver(TheStart().model, DriverOptions{.state_timeout = timeout}) {
    driver.SetJointState(TheStart().state);
    driver.SetObjectBox(TheStart().box);
    driver.set_track_commands(true);
    driver.set_live_box(true);  // a fresh recognition each step, as a camera gives
  }
};

// A tiny model trained in the test on synthetic washing-layout episodes around the start
// pose: u sways, the torques follow u, the box jitters, and p is 1 while u is far out.
const core::AutoregressiveModel& TrainedModel() {
  static const core::AutoregressiveModel* model = [] {
    const core::Layout layout = core::Layout::Washing();
    core::Dataset data{layout, {}};
    core::Rng rng(7);
    const auto b = TheStart().box.ToArray();
    for (int e = 0; e < 8; ++e) {
      core::Episode ep;
      ep.task = "rinse";
      ep.x.setZero(40, layout.dim());
      const double phase = rng.Uniform(0, 2 * M_PI), amp = rng.Uniform(0.05, 0.3);
      for (int t = 0; t < 40; ++t) {
        const double w = amp * std::sin(0.3 * t + phase);
        for (int j = 0; j < 14; ++j) {
          ep.x(t, 24 + j) = TheStart().state.position[j] + w * std::cos(j) + rng.Normal(0, 0.01);
          ep.x(t, j) = 2.0 * w * std::sin(j + 1.0) + rng.Normal(0, 0.05);
        }
        for (int i = 0; i < 10; ++i) ep.x(t, 14 + i) = b[i] + rng.Normal(0, 0.002);
        ep.x(t, 38) = w > 0.2 ? 1.0 : 0.0;
      }
      data.episodes.push_back(std::move(ep));
    }
    core::TrainerOptions o;
    o.hidden = 8;
    o.epochs = 30;
    o.validation_fraction = 0.0;
    o.adam.learning_rate = 1e-2;
    o.seed = 3;
    return new core::AutoregressiveModel(core::Trainer(o).Train(data).model);
  }();
  return *model;
}

// A hand-set model: all weights zero but the head bias, so p_pred = sigmoid(logit) always.
core::AutoregressiveModel ConstantModel(double logit) {
  const core::Layout layout = core::Layout::Washing();
  core::LstmWeights w(core::LstmShape{layout.dim(), 4, layout.dim()});
  w.flat().setZero();
  w.d(w.flat())[layout.p_index()] = logit;
  return core::AutoregressiveModel(layout, core::Normalizer(layout.dim()), w);
}

OptimizerFactory Nsgd() {
  return [] { return solvers::MakeOptimizer("nsgd"); };
}

PhaseReferences RinseRefs(int steps = 80) {
  const Start& s = TheStart();
  return PhaseReferences::Rinse(s.model, s.state, s.box, SinkGeometry{}, steps);
}
PhaseReferences ScrubRefs(int steps = 150) {
  const Start& s = TheStart();
  return PhaseReferences::Scrub(s.model, s.state, s.box, s.Dirt(), steps);
}

TEST(WashController, RunsTheRinsePhaseAtTwoHertzRecordingEveryStepInsideTheLimits) {
  Robot robot;
  WashController c(TrainedModel(), {}, Nsgd());
  PhaseReferences refs = RinseRefs();
  const PhaseResult r = c.RunPhase(robot.driver, refs);
  ASSERT_EQ(r.status, PhaseStatus::kCompleted);
  ASSERT_EQ(r.steps.size(), 80u);
  EXPECT_DOUBLE_EQ(robot.driver.Now(), 40.0);
  const auto& cmds = robot.driver.commands();
  ASSERT_EQ(cmds.size(), 160u);
  double decide = 0, step = 0;
  for (int k = 0; k < 80; ++k) {
    const StepRecord& s = r.steps[k];
    EXPECT_EQ(s.step, k);
    EXPECT_DOUBLE_EQ(s.time, 0.5 * k);
    ASSERT_EQ(s.x.size(), 39);
    EXPECT_EQ(s.summary.solver, "nsgd");
    EXPECT_EQ(s.summary.iterations, 5);
    EXPECT_FALSE(s.refused || s.aborted || s.optimizer_failed);
    EXPECT_FALSE(s.position_clamped || s.velocity_clamped);
    EXPECT_EQ(JointVector(s.x.segment(24, 14)), s.u_sent);
    for (int i = 0; i < 14; ++i) {
      EXPECT_GE(s.u_sent[i], s.lower[i] - 1e-12);
      EXPECT_LE(s.u_sent[i], s.upper[i] + 1e-12);
    }
    // The left hand runs the faucet's fixed trajectory; u_ref of the right hand is the IK.
    EXPECT_EQ(s.lower.tail<7>(), s.upper.tail<7>());
    // (The driver's sent = from + (target - from) may differ from the target by an ulp.)
    EXPECT_LT((s.u_sent.tail<7>() - s.lower.tail<7>()).cwiseAbs().maxCoeff(), 1e-12);
    if (k >= 10 && k < 70) {
      EXPECT_EQ(ArmVector(s.u_sent.tail<7>()), refs.FixedTarget(k)) << k;
    }
    EXPECT_EQ(ArmVector(s.u_ref.head<7>()), refs.optimized_ref());
    for (int i = 0; i < 10; ++i) EXPECT_EQ(s.s_obj_ref[i], TheStart().box.ToArray()[i]);
    EXPECT_GE(s.p_pred, 0.0);
    EXPECT_LE(s.p_pred, 1.0);
    decide += s.decide_seconds;
    step += s.step_seconds;
  }
  for (size_t i = 0; i < cmds.size(); ++i) {
    EXPECT_DOUBLE_EQ(cmds[i].time, 0.5 * (i / 2));
    EXPECT_DOUBLE_EQ(cmds[i].duration, 0.5);
    EXPECT_TRUE(TheStart().model.WithinLimits(cmds[i].arm, cmds[i].target));
  }
  EXPECT_EQ(r.faucet_failures, 0);
  EXPECT_FALSE(robot.driver.faucet_on());  // on at step 2, off at step 76
  std::printf("rinse, hidden 8, nsgd: Decide %.1f us, control step %.1f us (mean of 80)\n",
              1e6 * decide / 80, 1e6 * step / 80);
}

// Not a check: prints the cost of a control step at the paper's hidden size (39, random
// weights): medians over 3 scrub phases of 150 steps (wall time, so a loaded machine shows).
TEST(WashController, ReportsTheControlStepTimeAtThePapersHiddenSize) {
  const core::Layout layout = core::Layout::Washing();
  const core::AutoregressiveModel model(layout, core::Normalizer(layout.dim()), 39, 1);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  for (const char* name : {"nsgd", "nlopt:lbfgs", "nlopt:slsqp"}) {
    std::vector<double> decide, step;
    for (int rep = 0; rep < 3; ++rep) {
      Robot robot;
      WashControllerOptions o;
      o.abort_threshold = 1.0;
      WashController c(model, o, [&] { return solvers::MakeOptimizer(name); });
      PhaseReferences refs = ScrubRefs();
      const PhaseResult r = c.RunPhase(robot.driver, refs);
      ASSERT_EQ(r.steps.size(), 150u);
      for (const auto& s : r.steps) {
        decide.push_back(s.decide_seconds);
        step.push_back(s.step_seconds);
      }
    }
    std::printf("scrub, hidden 39, %s: median Decide %.1f us, median control step %.1f us (450)\n",
                name, 1e6 * median(decide), 1e6 * median(step));
  }
}

TEST(WashController, ScrubsForAHundredAndFiftyStepsHoldingTheRightHandStill) {
  Robot robot;
  WashController c(TrainedModel(), {}, Nsgd());
  PhaseReferences refs = ScrubRefs();
  const PhaseResult r = c.RunPhase(robot.driver, refs);
  ASSERT_EQ(r.status, PhaseStatus::kCompleted);
  ASSERT_EQ(r.steps.size(), 150u);
  ASSERT_EQ(robot.driver.commands().size(), 300u);
  for (const auto& cmd : robot.driver.commands()) {
    if (cmd.arm == Arm::kRight) {
      EXPECT_EQ(cmd.target, TheStart().state.arm_position(Arm::kRight));
    }
  }
  // The left hand is the optimised one: it moves, and nsgd lowers the objective on average.
  double gain = 0, moved = 0;
  for (const StepRecord& st : r.steps) {
    gain += st.summary.initial_cost - st.summary.final_cost;
    moved += (st.u_sent.tail<7>() - TheStart().state.position.tail<7>()).norm();
  }
  EXPECT_GT(gain, 0.0);
  EXPECT_GT(moved, 0.0);
  EXPECT_EQ(refs.detections(), 1);  // a fixed dirty point is detected once
}

TEST(WashController, StartAtReferenceMakesTheFirstDecisionHeadForTheReference) {
  // No BP executes the start point at step 0: the measured angles by default, the step-0
  // reference u_ref with start_at_reference (projected into B_0: at most one velocity step).
  for (bool at_reference : {false, true}) {
    Robot robot;
    WashControllerOptions o;
    o.condition = Condition::kNoBp;
    o.start_at_reference = at_reference;
    WashController c(TrainedModel(), o, {});
    PhaseReferences refs = ScrubRefs(3);
    // The sponge hand's step-0 reference (the approach pose above the first press pose).
    const ArmVector target = refs.current().u.segment<7>(7);
    const ArmVector rest = TheStart().state.arm_position(Arm::kLeft);
    ASSERT_GT((target - rest).cwiseAbs().maxCoeff(), 0.1);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    ASSERT_FALSE(r.steps.empty());
    const ArmVector first = r.steps[0].u_decided.segment<7>(7);
    if (!at_reference) {
      EXPECT_LT((first - rest).cwiseAbs().maxCoeff(), 1e-12);
    } else {
      EXPECT_LT((first - target).cwiseAbs().maxCoeff(), 1e-12);  // decided: the reference
      const ArmVector sent = r.steps[0].u_sent.segment<7>(7);
      EXPECT_GT((sent - rest).cwiseAbs().maxCoeff(), 1e-3);  // sent: a step towards it
      for (int j = 0; j < 7; ++j)
        EXPECT_LE(std::abs(sent[j] - rest[j]), std::abs(target[j] - rest[j]) + 1e-12) << j;
    }
  }
}

TEST(WashController, GuidedApproachCarriesTheSpongeToItsApproachPoseInEveryCondition) {
  // With guided_approach the sponge arm's box is a point on the approach steps: whatever the
  // condition decides, the arm heads for the approach u_ref at its velocity limit and arrives
  // (the fake driver reaches each command); after the approach the box opens again.
  const Start& s = TheStart();
  const ArmVector rest = s.state.arm_position(Arm::kLeft);
  for (Condition condition : {Condition::kNoBp, Condition::kFullBp}) {
    for (bool guided : {false, true}) {
      SCOPED_TRACE(std::string(ToString(condition)) + (guided ? " guided" : " free"));
      Robot robot;
      WashControllerOptions o;
      o.condition = condition;
      o.guided_approach = guided;
      WashController c(TrainedModel(), o,
                       condition == Condition::kNoBp ? OptimizerFactory{} : Nsgd());
      PhaseReferences refs = ScrubRefs(6);
      const ArmVector approach = refs.approach_ref();
      ASSERT_TRUE(refs.has_approach());
      ASSERT_TRUE(refs.approaching(2));
      ASSERT_FALSE(refs.approaching(3));
      // Reachable within the three approach steps at the velocity limit.
      const ArmVector reach = s.model.limits(Arm::kLeft).velocity * o.period;
      ASSERT_LE(((approach - rest).cwiseAbs().array() / reach.array()).maxCoeff(), 3.0);
      ASSERT_GT((approach - rest).cwiseAbs().maxCoeff(), 0.1);
      const PhaseResult r = c.RunPhase(robot.driver, refs);
      ASSERT_EQ(r.steps.size(), 6u);
      for (int k = 0; k < 6; ++k) {
        const StepRecord& st = r.steps[k];
        const double width = (st.upper.tail<7>() - st.lower.tail<7>()).maxCoeff();
        if (guided && k < 3) {
          EXPECT_EQ(width, 0.0) << k;
          EXPECT_LT((st.u_sent.tail<7>() - st.lower.tail<7>()).cwiseAbs().maxCoeff(), 1e-12) << k;
        } else {
          EXPECT_GT(width, 0.1) << k;
        }
      }
      const double miss = (r.steps[2].u_sent.tail<7>() - approach).cwiseAbs().maxCoeff();
      if (guided) {
        EXPECT_LT(miss, 1e-9);
      } else {
        EXPECT_GT(miss, 1e-6);  // the condition's own decision is not the reference
      }
    }
  }
}

TEST(WashController, AStaleStateIsRefusedAndNothingIsSent) {
  Robot robot(0.5);
  JointState stale = TheStart().state;
  stale.stamp = 0.0;
  robot.driver.SetJointState(stale);
  robot.driver.Wait(2.0);  // the state is now 2 s old
  WashController c(TrainedModel(), {}, Nsgd());
  PhaseReferences refs = RinseRefs();
  const PhaseResult r = c.RunPhase(robot.driver, refs);
  EXPECT_EQ(r.status, PhaseStatus::kStateRefused);
  ASSERT_EQ(r.steps.size(), 4u);  // max_consecutive_refusals
  for (const StepRecord& s : r.steps) {
    EXPECT_TRUE(s.refused);
    EXPECT_NE(s.error.find("old"), std::string::npos) << s.error;
    EXPECT_EQ(s.x.size(), 0);
  }
  EXPECT_TRUE(robot.driver.commands().empty());
}

TEST(WashController, ANonFiniteStateEndsTheStepWithoutACommand) {
  Robot robot;
  JointState bad = TheStart().state;
  bad.effort[5] = kNaN;
  robot.driver.SetJointState(bad);
  WashControllerOptions o;
  o.max_consecutive_refusals = 3;
  WashController c(TrainedModel(), o, Nsgd());
  PhaseReferences refs = ScrubRefs();
  const PhaseResult r = c.RunPhase(robot.driver, refs);
  EXPECT_EQ(r.status, PhaseStatus::kStateRefused);
  EXPECT_EQ(r.refusals, 3);
  EXPECT_TRUE(robot.driver.commands().empty());
}

TEST(WashController, AbortsWhenThePredictedAssistanceReachesTheThresholdAndNotBelowIt) {
  // Hand-set model: p_pred is the same at every step and every u.
  const core::AutoregressiveModel model = ConstantModel(std::log(0.8 / 0.2));
  double p = 0;
  {
    Robot robot;
    WashControllerOptions o;
    o.abort_threshold = 1.0;
    WashController c(model, o, Nsgd());
    PhaseReferences refs = RinseRefs(12);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    ASSERT_EQ(r.status, PhaseStatus::kCompleted);
    p = r.steps[0].p_pred;
    EXPECT_NEAR(p, 0.8, 1e-12);
  }
  for (const double threshold : {p, std::nextafter(p, 1.0)}) {
    Robot robot;
    WashControllerOptions o;
    o.abort_threshold = threshold;
    WashController c(model, o, Nsgd());
    PhaseReferences refs = RinseRefs(12);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    if (threshold == p) {
      EXPECT_EQ(r.status, PhaseStatus::kAborted);
      EXPECT_EQ(r.abort_step, 0);
      EXPECT_TRUE(r.steps.back().aborted);
      EXPECT_TRUE(robot.driver.commands().empty());  // nothing sent at the aborting step
    } else {
      EXPECT_EQ(r.status, PhaseStatus::kCompleted);
      EXPECT_EQ(r.abort_step, -1);
    }
  }
}

TEST(WashController, AbortsAtTheFirstStepWhoseTrainedPredictionReachesTheThreshold) {
  std::vector<double> p;
  {
    Robot robot;
    WashControllerOptions o;
    o.abort_threshold = 1.0;
    WashController c(TrainedModel(), o, Nsgd());
    PhaseReferences refs = RinseRefs(40);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    for (const auto& s : r.steps) p.push_back(s.p_pred);
  }
  // The first step (after step 0) whose p_pred exceeds every earlier one.
  int j = -1;
  for (int k = 1; k < static_cast<int>(p.size()) && j < 0; ++k) {
    if (p[k] > *std::max_element(p.begin(), p.begin() + k)) j = k;
  }
  ASSERT_GT(j, 0);
  Robot robot;
  WashControllerOptions o;
  o.abort_threshold = p[j];
  WashController c(TrainedModel(), o, Nsgd());
  PhaseReferences refs = RinseRefs(40);
  const PhaseResult r = c.RunPhase(robot.driver, refs);
  EXPECT_EQ(r.status, PhaseStatus::kAborted);
  EXPECT_EQ(r.abort_step, j);
  EXPECT_EQ(robot.driver.commands().size(), 2u * j);
  // Just above the largest prediction of the run: no abort.
  Robot robot2;
  o.abort_threshold = std::nextafter(*std::max_element(p.begin(), p.end()), 1.0);
  WashController c2(TrainedModel(), o, Nsgd());
  PhaseReferences refs2 = RinseRefs(40);
  EXPECT_EQ(c2.RunPhase(robot2.driver, refs2).status, PhaseStatus::kCompleted);
}

// s_robot (1 - p) on the torques, as the training data's filter; counts its calls.
class FilterTransform final : public StateTransform {
 public:
  void Reset() override { ++resets; }
  Eigen::VectorXd Apply(const Eigen::VectorXd& raw_s, double p_prev) override {
    ++calls;
    Eigen::VectorXd s = raw_s;
    s.head(14) *= 1.0 - p_prev;
    return s;
  }
  int resets = 0, calls = 0;
};

TEST(WashController, FeedsTheModelTheTransformedStateWithThePreviousPrediction) {
  Robot robot;
  FilterTransform transform;
  WashController c(TrainedModel(), {}, Nsgd(), &transform);
  PhaseReferences refs = RinseRefs(20);
  const PhaseResult r = c.RunPhase(robot.driver, refs);
  ASSERT_EQ(r.status, PhaseStatus::kCompleted);
  EXPECT_EQ(transform.resets, 1);
  EXPECT_EQ(transform.calls, 20);
  EXPECT_EQ(r.steps[0].x[38], 0.0);  // p_1 = 0
  for (int k = 0; k < 20; ++k) {
    const StepRecord& s = r.steps[k];
    for (int j = 0; j < 14; ++j) {
      EXPECT_DOUBLE_EQ(s.x[j], TheStart().state.effort[j] * (1.0 - s.x[38]));
    }
    if (k > 0) {
      EXPECT_GT(s.x[38], 0.0);  // the model's prediction from step k - 1
    }
  }
}

TEST(WashController, WithZeroFeedbackTheModelIsGivenPZeroWhateverItPredicts) {
  // p_feedback = kZero commits p_ref = 0 with every x_t (and gives it to the filter), while
  // the prediction itself still reaches the abort rule and the record.
  for (PFeedback feedback : {PFeedback::kPredicted, PFeedback::kZero}) {
    Robot robot;
    FilterTransform transform;
    WashControllerOptions o;
    o.p_feedback = feedback;
    WashController c(TrainedModel(), o, Nsgd(), &transform);
    PhaseReferences refs = RinseRefs(10);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    ASSERT_EQ(r.steps.size(), 10u);
    for (int k = 1; k < 10; ++k) {
      const StepRecord& s = r.steps[k];
      EXPECT_GT(r.steps[k - 1].p_pred, 0.0) << k;
      if (feedback == PFeedback::kZero) {
        EXPECT_EQ(s.x[38], 0.0) << k;
        for (int j = 0; j < 14; ++j) EXPECT_DOUBLE_EQ(s.x[j], TheStart().state.effort[j]) << k;
      } else {
        EXPECT_NEAR(s.x[38], r.steps[k - 1].p_pred, 1e-6) << k;  // at u sent, not decided
      }
    }
  }
}

TEST(WashController, WithMeasuredCommitsTheModelIsGivenTheAnglesTheArmReached) {
  // commit_u = kMeasured commits x_t with the angles read at step t + 1 (here the arm never
  // moves: a held arm, a person holding it still), kSent with the command sent at t. Replaying
  // the model on the records with either u gives the p_t each mode fed back.
  for (CommitU commit : {CommitU::kSent, CommitU::kMeasured}) {
    Robot robot;
    robot.driver.set_track_commands(false);
    robot.driver.set_live_state(true);
    WashControllerOptions o;
    o.commit_u = commit;
    WashController c(TrainedModel(), o, Nsgd());
    PhaseReferences refs = RinseRefs(8);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    ASSERT_EQ(r.steps.size(), 8u);
    const core::AutoregressiveModel& model = TrainedModel();
    core::LstmState state = model.InitialState(), next;
    double worst_sent_gap = 0;
    for (int k = 0; k + 1 < 8; ++k) {
      const StepRecord& s = r.steps[k];
      ASSERT_EQ(s.x.size(), 39) << k;
      Eigen::VectorXd x = s.x, y;
      if (commit == CommitU::kMeasured) x.segment(24, 14) = TheStart().state.position;
      worst_sent_gap = std::max(worst_sent_gap, (s.u_sent - TheStart().state.position).norm());
      model.Step(state, x, &next, &y);
      state = next;
      EXPECT_NEAR(r.steps[k + 1].x[38], y[38], 1e-9)
          << (commit == CommitU::kSent ? "sent " : "measured ") << k;
    }
    EXPECT_GT(worst_sent_gap, 1e-3);  // the commands did differ from the angles reached
  }
}

TEST(WashController, MakesReferencesFromTheDriversStateWithThePapersStepCounts) {
  Robot robot;
  WashController c(TrainedModel(), {}, Nsgd());
  EXPECT_EQ(c.MakeRinseReferences(robot.driver, SinkGeometry{}).steps(), 80);
  const Eigen::Vector3d dirt = TheStart().Dirt();
  const PhaseReferences scrub =
      c.MakeScrubReferences(robot.driver, [&]() -> std::optional<Eigen::Vector3d> { return dirt; });
  EXPECT_EQ(scrub.steps(), 150);
  EXPECT_EQ(*scrub.target_point(), dirt);
  Robot stale(0.5);
  stale.driver.Wait(2.0);
  EXPECT_THROW(c.MakeRinseReferences(stale.driver, SinkGeometry{}), std::runtime_error);
}

TEST(WashController, RetriesAfterAnAbortAtMostMaxRetriesTimes) {
  const core::AutoregressiveModel model = ConstantModel(3.0);  // p = 0.95
  Robot robot;
  WashController c(model, {}, Nsgd());
  int recoveries = 0;
  const WashRunResult r = c.RunWithRetries(
      robot.driver, [](Pr2Driver&) { return RinseRefs(); },
      [&](Pr2Driver&) { return ++recoveries > 0; });
  EXPECT_EQ(r.status, PhaseStatus::kAborted);
  EXPECT_EQ(r.attempts.size(), 3u);
  EXPECT_EQ(r.aborts, 3);
  EXPECT_EQ(r.recoveries, 2);
  EXPECT_EQ(recoveries, 2);
  // A failed recovery stops at once.
  const WashRunResult f = c.RunWithRetries(
      robot.driver, [](Pr2Driver&) { return RinseRefs(); }, [](Pr2Driver&) { return false; });
  EXPECT_EQ(f.attempts.size(), 1u);
  EXPECT_EQ(f.failed_recoveries, 1);
  // Below the threshold it completes at the first attempt.
  const core::AutoregressiveModel calm = ConstantModel(-3.0);
  WashController ok(calm, {}, Nsgd());
  const WashRunResult g = ok.RunWithRetries(
      robot.driver, [](Pr2Driver&) { return RinseRefs(12); }, [](Pr2Driver&) { return true; });
  EXPECT_EQ(g.status, PhaseStatus::kCompleted);
  EXPECT_EQ(g.aborts, 0);
}

// The objective value and gradient of each condition equal the sum of exactly its terms.
TEST(Conditions, EachConditionsObjectiveIsTheSumOfExactlyTheTermsItNames) {
  const core::AutoregressiveModel& model = TrainedModel();
  PhaseReferences refs = ScrubRefs();
  const core::ControlReferences full = refs.current();
  core::ControllerOptions base;
  base.objective.beta_s = 0.7;
  base.objective.beta_u = 1.3;
  base.objective.beta_p = 0.4;
  const Eigen::VectorXd s = model.normalizer().offset().head(24);
  core::LstmState state = model.InitialState();
  state.h.setConstant(0.1);
  // Single-term objectives with the base's beta for that term only.
  auto single = [&](char term) {
    core::ControlObjectiveOptions o = base.objective;
    o.beta_s = term == 's' ? base.objective.beta_s : 0.0;
    o.beta_u = term == 'u' ? base.objective.beta_u : 0.0;
    o.beta_p = term == 'p' ? base.objective.beta_p : 0.0;
    return o;
  };
  core::Rng rng(11);
  for (Condition cond : {Condition::kBpWithoutP, Condition::kBpWithoutU, Condition::kBpWithoutS,
                         Condition::kFullBp}) {
    const ConditionTerms t = TermsOf(cond);
    const core::ControllerOptions co = ApplyCondition(cond, base);
    ASSERT_TRUE(t.optimize);
    core::ControlReferences r = full;
    ApplyCondition(cond, &r);
    core::ControlObjective obj(model, co.objective);
    obj.Reset(state, s, 0.2, r);
    std::vector<std::unique_ptr<core::ControlObjective>> terms;
    for (char term : {'s', 'u', 'p'}) {
      if ((term == 's' && t.s) || (term == 'u' && t.u) || (term == 'p' && t.p)) {
        terms.push_back(std::make_unique<core::ControlObjective>(model, single(term)));
        terms.back()->Reset(state, s, 0.2, full);
      }
    }
    EXPECT_EQ(static_cast<int>(terms.size()), t.s + t.u + t.p);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd u = TheStart().state.position;
      for (int i = 0; i < 14; ++i) u[i] += rng.Uniform(-0.3, 0.3);
      double value = 0, sum = 0, v = 0;
      Eigen::VectorXd g(14), gsum = Eigen::VectorXd::Zero(14), gi(14);
      ASSERT_TRUE(obj.Evaluate(u.data(), &value, g.data()));
      for (auto& term : terms) {
        ASSERT_TRUE(term->Evaluate(u.data(), &v, gi.data()));
        sum += v;
        gsum += gi;
      }
      EXPECT_NEAR(value, sum, 1e-10 * (1 + std::abs(sum))) << ToString(cond);
      EXPECT_LT((g - gsum).norm(), 1e-9 * (1 + gsum.norm())) << ToString(cond);
      // A disabled term's reference changes nothing; an enabled one's changes the value.
      core::ControlReferences moved = r;
      moved.u.array() += 0.2;
      moved.s.array() += 0.05;
      core::ControlObjective obj_u(model, co.objective), obj_s(model, co.objective),
          obj_p(model, co.objective);
      core::ControlReferences ru = r, rs = r, rp = r;
      ru.u = moved.u;
      rs.s = moved.s;
      rp.p = 0.5;
      obj_u.Reset(state, s, 0.2, ru);
      obj_s.Reset(state, s, 0.2, rs);
      obj_p.Reset(state, s, 0.2, rp);
      double vu = 0, vs = 0, vp = 0;
      obj_u.Evaluate(u.data(), &vu, nullptr);
      obj_s.Evaluate(u.data(), &vs, nullptr);
      obj_p.Evaluate(u.data(), &vp, nullptr);
      EXPECT_EQ(vu != value, t.u) << ToString(cond);
      EXPECT_EQ(vs != value, t.s) << ToString(cond);
      EXPECT_EQ(vp != value, t.p) << ToString(cond);
    }
  }
}

TEST(Conditions, NoBpExecutesTheModelsPredictionWithoutASolver) {
  const core::ControllerOptions co = ApplyCondition(Condition::kNoBp, core::ControllerOptions{});
  EXPECT_FALSE(TermsOf(Condition::kNoBp).optimize);
  EXPECT_EQ(co.start, core::StartPoint::kPredicted);
  Robot robot;
  WashControllerOptions o;
  o.condition = Condition::kNoBp;
  WashController c(TrainedModel(), o, nullptr);  // no optimiser needed
  PhaseReferences refs = RinseRefs(20);
  const PhaseResult r = c.RunPhase(robot.driver, refs);
  ASSERT_EQ(r.status, PhaseStatus::kCompleted);
  // Step k > 0 executes the model's prediction of u_k from step k - 1 (projected into B_k).
  core::LstmState state = TrainedModel().InitialState(), next;
  Eigen::VectorXd x_next;
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(r.steps[k].summary.solver, "none");
    EXPECT_EQ(r.steps[k].summary.iterations, 0);
    if (k > 0) {
      JointVector predicted = x_next.segment(24, 14);
      core::Box b{r.steps[k].lower, r.steps[k].upper};
      Eigen::VectorXd pv = predicted;
      b.Project(pv);
      EXPECT_LT((JointVector(pv) - r.steps[k].u_sent).norm(), 1e-9) << k;
    }
    TrainedModel().Step(state, r.steps[k].x, &next, &x_next);
    state = next;
  }
  for (const char* name : {"no_bp", "bp_without_p", "bp_without_u", "bp_without_s", "full_bp"})
    EXPECT_STREQ(ToString(ParseCondition(name)), name);
  EXPECT_THROW(ParseCondition("bp"), std::invalid_argument);
}

// The imitation anchor: a_t is the model's own rollout (fed its predicted u with the real s
// and p), the optimised arm stays within the radius of it, and a vanishing radius makes full BP
// run No BP's motion while without it full BP moves away.
TEST(WashController, TheAnchorHoldsTheOptimisedArmNearTheModelsOwnRollout) {
  auto run = [](Condition condition, double radius) {
    Robot robot;
    WashControllerOptions o;
    o.condition = condition;
    o.anchor_radius = radius;
    WashController c(TrainedModel(), o, Nsgd());
    PhaseReferences refs = RinseRefs(30);
    PhaseResult r = c.RunPhase(robot.driver, refs);
    EXPECT_EQ(r.status, PhaseStatus::kCompleted);
    return r;
  };
  const PhaseResult no_bp = run(Condition::kNoBp, 0.0);
  const PhaseResult free_bp = run(Condition::kFullBp, 0.0);
  const PhaseResult tiny = run(Condition::kFullBp, 1e-9);
  const double radius = 0.004;
  const PhaseResult held = run(Condition::kFullBp, radius);
  ASSERT_EQ(no_bp.steps.size(), 30u);
  ASSERT_EQ(tiny.steps.size(), 30u);
  ASSERT_EQ(held.steps.size(), 30u);
  double free_gap = 0, tiny_gap = 0, held_gap = 0;
  for (int k = 0; k < 30; ++k) {
    free_gap = std::max(free_gap, (free_bp.steps[k].u_sent - no_bp.steps[k].u_sent).norm());
    tiny_gap = std::max(tiny_gap, (tiny.steps[k].u_sent - no_bp.steps[k].u_sent).norm());
    held_gap = std::max(held_gap, (held.steps[k].u_sent - no_bp.steps[k].u_sent).norm());
    EXPECT_EQ(no_bp.steps[k].anchor, JointVector::Zero());  // No BP: no anchor
  }
  EXPECT_GT(free_gap, 1e-3);  // full BP leaves the No BP motion ...
  EXPECT_LT(tiny_gap, 1e-6);  // ... and with a vanishing radius it cannot
  EXPECT_GT(held_gap, 1e-4);
  // a_t is the shadow rollout: a_0 = the start angles, a_{t+1} = the model's u after
  // (s_t, a_t, p_t) with the committed x_t's s and p, projected into B_{t+1} (where the model's
  // u lies outside it, a_{t+1} is the box's end on that side); the right (optimised) arm's box is
  // within `radius` of a_t and the sent command inside that box.
  const core::AutoregressiveModel& m = TrainedModel();
  core::LstmState state = m.InitialState(), next;
  Eigen::VectorXd predicted = TheStart().state.position, x_next;
  int outside = 0;
  for (int k = 0; k < 30; ++k) {
    const StepRecord& s = held.steps[k];
    for (int j = 0; j < 14; ++j) {
      const double a = s.anchor[j], p = predicted[j];
      EXPECT_GE(a, s.lower[j] - 1e-12) << k << " " << j;
      EXPECT_LE(a, s.upper[j] + 1e-12) << k << " " << j;
      if (std::abs(a - p) > 1e-12) {  // projected: a is the box's end facing p
        ++outside;
        EXPECT_NEAR(a, p > a ? s.upper[j] : s.lower[j], 1e-12) << k << " " << j;
      }
    }
    for (int j = 0; j < 7; ++j) {
      EXPECT_GE(s.lower[j], s.anchor[j] - radius - 1e-12) << k;
      EXPECT_LE(s.upper[j], s.anchor[j] + radius + 1e-12) << k;
      EXPECT_GE(s.u_sent[j], s.lower[j] - 1e-12) << k;
      EXPECT_LE(s.u_sent[j], s.upper[j] + 1e-12) << k;
    }
    EXPECT_EQ(s.lower.tail<7>(), s.upper.tail<7>());  // the faucet arm stays pinned
    Eigen::VectorXd shadow_x = s.x;
    shadow_x.segment(24, 14) = s.anchor;
    m.Step(state, shadow_x, &next, &x_next);
    state = next;
    predicted = x_next.segment(24, 14);
  }
  EXPECT_GT(outside, 0);  // this model's rollout leaves the limits: the projection is exercised
  // Bad radii are refused by name.
  std::string error;
  WashControllerOptions bad;
  bad.anchor_radius = -0.1;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("anchor_radius"), std::string::npos) << error;
  bad.anchor_radius = kNaN;
  EXPECT_FALSE(bad.IsValid(&error));
  bad.anchor_radius = 0.05;
  bad.commit_u = CommitU::kMeasured;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("commit_u"), std::string::npos) << error;
}

// Hostile input (2026-12-24): a config could ask for 2^31 steps, a horizon of 2^31 (bad_alloc
// naming nothing), 2^31 iterations or retries, and 1e308 rad of anchor.
TEST(WashControllerOptions, CountsAndRadiiAreBoundedAndNamed) {
  const std::vector<std::pair<std::function<void(WashControllerOptions&)>, std::string>> cases = {
      {[](WashControllerOptions& o) { o.scrub_steps = 2147483647; },
       "rinse_steps and scrub_steps must be in [1, 100000]"},
      {[](WashControllerOptions& o) { o.rinse_steps = 0; }, "must be in [1, 100000]"},
      {[](WashControllerOptions& o) { o.controller.objective.horizon = 2147483647; },
       "horizon = 2147483647 is above 50"},
      {[](WashControllerOptions& o) { o.controller.budget.max_iterations = 2147483647; },
       "iterations = 2147483647 is outside [1, 10000]"},
      {[](WashControllerOptions& o) { o.controller.budget.max_iterations = 0; },
       "iterations = 0 is outside"},
      {[](WashControllerOptions& o) { o.max_retries = 2147483647; }, "max_retries = 2147483647"},
      {[](WashControllerOptions& o) { o.anchor_radius = 1e308; }, "anchor_radius = 1e+308"},
      {[](WashControllerOptions& o) { o.controller.objective.max_delta = 2147483647; },
       "max_delta must be in [0, 1e6]"},
  };
  std::string error;
  for (const auto& [mutate, expected] : cases) {
    WashControllerOptions o;
    mutate(o);
    EXPECT_FALSE(o.IsValid(&error)) << expected;
    EXPECT_NE(error.find(expected), std::string::npos) << error;
  }
  EXPECT_TRUE(WashControllerOptions().IsValid(&error)) << error;
  core::Budget negative;
  negative.max_evaluations = -1;  // read as "no limit" before
  EXPECT_FALSE(negative.IsValid(&error));
  EXPECT_NE(error.find("must be >= 0"), std::string::npos) << error;
}

TEST(WashController, TheSameSeedGivesTheSameEpisode) {
  auto run = [] {
    Robot robot;
    WashController c(TrainedModel(), {}, Nsgd());
    PhaseReferences refs = ScrubRefs(30);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    std::vector<double> out;
    for (const auto& cmd : robot.driver.commands())
      out.insert(out.end(), cmd.target.data(), cmd.target.data() + 7);
    for (const auto& s : r.steps) out.push_back(s.p_pred);
    return out;
  };
  EXPECT_EQ(run(), run());
}

TEST(WashController, AnyRegisteredSolverDrivesTheLoopInsideTheBounds) {
  for (const std::string& name : solvers::RegisteredSolverNames()) {
    Robot robot;
    WashController c(TrainedModel(), {}, [&] { return solvers::MakeOptimizer(name); });
    PhaseReferences refs = ScrubRefs(4);
    const PhaseResult r = c.RunPhase(robot.driver, refs);
    EXPECT_EQ(r.status, PhaseStatus::kCompleted) << name;
    EXPECT_EQ(r.driver_clamps, 0) << name;
    for (const auto& s : r.steps) EXPECT_EQ(s.summary.solver, name);
  }
}

TEST(WashController, TheStepBoxPinsTheFixedArmAndLimitsTheOptimisedArmsSpeed) {
  const Pr2Model& m = TheStart().model;
  JointVector q = TheStart().state.position;
  q[3] = -2.3;  // near the elbow's lower limit -2.3213
  ArmVector fixed = q.tail<7>();
  fixed[0] += 5.0;  // too far for one step: clamped into the velocity window
  const core::Box b = WashController::StepBox(m, q, Arm::kLeft, fixed, 0.5, 1.0);
  const JointLimits& lim = m.limits(Arm::kRight);
  EXPECT_DOUBLE_EQ(b.lower[3], lim.lower[3]);
  EXPECT_DOUBLE_EQ(b.upper[3], -2.3 + lim.velocity[3] * 0.5);
  EXPECT_DOUBLE_EQ(b.lower[0], q[0] - lim.velocity[0] * 0.5);
  for (int j = 7; j < 14; ++j) EXPECT_EQ(b.lower[j], b.upper[j]);
  EXPECT_DOUBLE_EQ(b.upper[7], q[7] + m.limits(Arm::kLeft).velocity[0] * 0.5);
  EXPECT_EQ(b.lower[8], q[8]);
}

// ---- Safety: random states, models and solvers ----

// A driver whose state is random at every tick: inside or outside the limits, NaN, stale;
// boxes random, NaN or refused.
class RandomDriver final : public Pr2Driver {
 public:
  RandomDriver(const Pr2Model& model, uint64_t seed) : Pr2Driver(model, {}), rng_(seed) { Next(); }
  double Now() const override { return now_; }
  void Wait(double seconds) override {
    now_ += seconds;
    Next();
  }
  long long commands = 0, non_finite = 0;

 protected:
  JointState LatestJointState() override { return state_; }
  bool SendArmCommand(Arm, const ArmVector& target, double, std::string*) override {
    ++commands;
    if (!target.allFinite()) ++non_finite;
    return true;
  }
  bool ReadObjectBox(ObjectBox* box, std::string* error) override {
    if (box_refused_) {
      *error = "no box";
      return false;
    }
    *box = box_;
    return true;
  }
  bool ReadCameraImage(RgbImage*, std::string* error) override {
    *error = "no camera";
    return false;
  }
  bool WriteFaucet(bool, std::string*) override { return true; }
  bool WriteGripper(Arm, bool, std::string*) override { return true; }

 private:
  double Maybe(double v) {
    const double r = rng_.Uniform();
    if (r < 0.003) return kNaN;
    if (r < 0.005) return std::numeric_limits<double>::infinity();
    return v;
  }
  void Next() {
    for (Arm arm : {Arm::kRight, Arm::kLeft}) {
      const JointLimits& lim = model().limits(arm);
      for (int j = 0; j < 7; ++j) {
        const int i = 7 * static_cast<int>(arm) + j;
        double q =
            lim.continuous[j] ? rng_.Uniform(-10, 10) : rng_.Uniform(lim.lower[j], lim.upper[j]);
        if (rng_.Uniform() < 0.05) q += rng_.Uniform(-1, 1);  // outside the limits
        state_.position[i] = Maybe(q);
        state_.effort[i] = Maybe(rng_.Normal(0, 10));
      }
    }
    state_.stamp = rng_.Uniform() < 0.02 ? now_ - 5.0 : now_;
    box_.position =
        Eigen::Vector3d(Maybe(rng_.Uniform(0, 1)), rng_.Uniform(-1, 1), rng_.Uniform(0, 2));
    box_.orientation =  // random but valid: the driver refuses an unnormalised quaternion
        Eigen::Quaterniond(rng_.Normal(), rng_.Normal(), rng_.Normal(), rng_.Normal()).normalized();
    box_.size = Eigen::Vector3d(rng_.Uniform(0, 0.3), rng_.Uniform(0, 0.3), rng_.Uniform(0, 0.1));
    box_.stamp = now_;
    box_refused_ = rng_.Uniform() < 0.01;
  }
  core::Rng rng_;
  JointState state_;
  ObjectBox box_;
  bool box_refused_ = false;
  double now_ = 0;
};

// Breaks the solver contract on purpose: NaN, far out of the box, random, or throws.
class AdversarialOptimizer final : public core::Optimizer {
 public:
  explicit AdversarialOptimizer(uint64_t seed) : rng_(seed) {}
  std::string Name() const override { return "adversarial"; }
  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget&, Eigen::VectorXd* u) override {
    Eigen::VectorXd g(u->size());
    double cost = 0;
    f.Evaluate(u->data(), &cost, g.data());
    core::Summary s;
    s.solver = Name();
    switch (rng_.Below(5)) {
      case 0:
        u->setConstant(kNaN);
        break;
      case 1:
        for (int i = 0; i < u->size(); ++i) (*u)[i] = rng_.Uniform() < 0.5 ? -1e9 : 1e9;
        break;
      case 2:
        for (int i = 0; i < u->size(); ++i)
          (*u)[i] = box.lower[i] + rng_.Uniform(-1, 2) * (box.upper[i] - box.lower[i]) - g[i];
        break;
      case 3:
        throw std::runtime_error("adversarial solver gives up");
      default:
        (*u)[rng_.Below(u->size())] = kNaN;
        break;
    }
    return s;
  }

 private:
  core::Rng rng_;
};

TEST(WashControllerSafety, NeverSendsATargetOutsideTheLimitsOverAHundredThousandRandomSteps) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::Layout layout = core::Layout::Washing();
  // Random models with wild outputs (weights scaled up), so gradients are random too.
  std::vector<core::AutoregressiveModel> models;
  for (int i = 0; i < 6; ++i) {
    core::AutoregressiveModel m(layout, core::Normalizer(layout.dim()), 6, 100 + i);
    m.mutable_weights().flat() *= 1.0 + 4.0 * i;
    models.push_back(std::move(m));
  }
  const PhaseReferences rinse = RinseRefs(), scrub = ScrubRefs();
  RandomDriver driver(TheStart().model, 5);
  core::Rng rng(9);
  long long steps = 0, refused = 0, aborted = 0, sent_steps = 0, clamps = 0, failures = 0;
  long long outside_box = 0, accepted = 0;
  int phases = 0;
  while (steps < 100000) {
    WashControllerOptions o;
    o.condition = static_cast<Condition>(phases % 5);
    o.abort_threshold = phases % 3 == 0 ? 0.8 : 1.0;
    o.max_consecutive_refusals = 1000;
    const bool adversarial = phases % 2 == 0;
    const uint64_t seed = phases;
    OptimizerFactory make =
        adversarial
            ? OptimizerFactory([seed] { return std::make_unique<AdversarialOptimizer>(seed); })
            : Nsgd();
    WashController c(models[phases % models.size()], o, make);
    PhaseReferences refs = phases % 4 < 2 ? rinse : scrub;
    const PhaseResult r = c.RunPhase(driver, refs);
    for (const StepRecord& s : r.steps) {
      ++steps;
      refused += s.refused;
      aborted += s.aborted;
      failures += s.optimizer_failed;
      accepted += s.commands_accepted;
      if (s.refused || s.aborted) continue;
      ++sent_steps;
      clamps += s.position_clamped || s.velocity_clamped;
      for (int i = 0; i < 14; ++i) {
        if (!(s.u_sent[i] >= s.lower[i] - 1e-12 && s.u_sent[i] <= s.upper[i] + 1e-12)) {
          ++outside_box;
        }
      }
    }
    ++phases;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "safety: %lld steps in %d phases (%lld refused, %lld aborted, %lld sent, %lld solver "
      "failures), %lld arm commands, %.2f s\n",
      steps, phases, refused, aborted, sent_steps, failures, driver.commands, seconds);
  EXPECT_GE(steps, 100000);
  EXPECT_EQ(driver.non_finite, 0);
  EXPECT_EQ(clamps, 0);  // the driver never had to clamp: every target was inside the limits
  EXPECT_EQ(outside_box, 0);
  EXPECT_EQ(driver.commands, accepted);  // every command that reached the robot is recorded
  EXPECT_GT(refused, 1000);
  EXPECT_GT(failures, 1000);
  EXPECT_GT(sent_steps, 50000);
}

TEST(LivePreprocessTransform, AppliesTheModelsStoredPreprocessingLikeTheLivePreprocessor) {
  const core::Layout layout = core::Layout::Washing();
  core::AutoregressiveModel model(layout, core::Normalizer(layout.dim()), 4, 1);
  EXPECT_THROW(LivePreprocessTransform{model}, std::runtime_error);  // no preprocessing stored
  PreprocessConfig config;  // 3-frame average, s_robot (1 - p) with the fed p
  StorePreprocessConfig(model, config);
  LivePreprocessTransform transform(model);
  LivePreprocessor reference(config, layout);
  core::Rng rng(3);
  for (int t = 0; t < 6; ++t) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(layout.dim());
    for (int j = 0; j < layout.s_dim(); ++j) x[j] = rng.Normal(0, 5);
    const double p_prev = t == 3 ? 0.75 : 0.1 * t;
    x[layout.p_index()] = p_prev;
    const Eigen::VectorXd expected = reference.Step(x).head(layout.s_dim());
    EXPECT_EQ(transform.Apply(x.head(layout.s_dim()), p_prev), expected) << "step " << t;
  }
  EXPECT_THROW(transform.Apply(Eigen::VectorXd::Zero(3), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::robot::washing
