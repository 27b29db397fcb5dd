// Tests of robot/washing/labeller on hand-made effort traces with known pushes.
#include "robot/washing/labeller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/random.h"
#include "tests/robot/mutation_util.h"

namespace assistopt::robot::washing {
namespace {

// A push: a sustained torque offset on the joints over samples [begin, begin + length).
// It starts and ends between samples, so the truth p (which covers (t-1, t]) is 1 on
// [begin, begin + length], the last step being the one in which the person let go.
struct Push {
  int begin = 0;
  int length = 0;
  Eigen::VectorXd torque;  // 14, N m
};
// A scripted fast move of the robot itself: the command jumps by `delta` at `step`,
// stays for `hold` steps and jumps back (the left hand to the faucet and back).
struct Move {
  int step = 0;
  int hold = 2;
  Eigen::VectorXd delta;  // 14, rad
};
struct Synth {
  int steps = 120;
  uint64_t seed = 1;
  std::vector<Push> pushes;
  std::vector<Move> moves;
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(14);  // N m, e.g. an unseen payload
  // The arm stood at c_0 - start_jump before the trace (the first command moves it).
  Eigen::VectorXd start_jump = Eigen::VectorXd::Zero(14);
};

// The simulated arm's fixed dynamics (the same "robot" for every trace): per-arm coupling
// of the command steps into the torque (now and one step later, the overshoot), the lag
// of the arm behind its command and a Coulomb friction the labeller's features miss.
struct ArmDynamics {
  Eigen::MatrixXd a1 = Eigen::MatrixXd::Zero(14, 14), a2 = Eigen::MatrixXd::Zero(14, 14);
  Eigen::VectorXd bias = Eigen::VectorXd::Zero(14);
  Eigen::VectorXd gravity_share = Eigen::VectorXd::Ones(14);  // 1 - counterbalance
  ArmDynamics() {
    core::Rng rng(12345);
    for (int a = 0; a < 2; ++a)
      for (int j = 0; j < 7; ++j)
        for (int i = 0; i < 7; ++i) {
          const double v = i == j ? rng.Uniform(25, 35) : rng.Uniform(-5, 5);
          a1(7 * a + j, 7 * a + i) = v;
          a2(7 * a + j, 7 * a + i) = -0.3 * v;
        }
    for (int j = 0; j < 14; ++j) bias[j] = rng.Uniform(-2, 2);
    for (int j : {1, 2, 8, 9}) gravity_share[j] = 0.05;
  }
};

Eigen::VectorXd StartPose() {
  Eigen::VectorXd q(14);
  q << -0.3, 0.4, -0.5, -1.2, 0.3, -0.8, 0.2, 0.5, 0.3, 0.6, -1.4, -0.2, -0.6, 0.0;
  return q;
}

// Effort = gravity share * G(q) + bias + A1 dc_t + A2 dc_{t-1} + friction + push + noise.
EffortTrace MakeTrace(const Synth& s, const Pr2Model& model) {
  static const ArmDynamics dyn;
  core::Rng rng(s.seed);
  const int n = s.steps;
  Eigen::VectorXd amp(14), freq(14), phase(14);
  for (int j = 0; j < 14; ++j) {
    amp[j] = rng.Uniform(0.05, 0.2);
    freq[j] = rng.Uniform(0.05, 0.15);
    phase[j] = rng.Uniform(0, 2 * M_PI);
  }
  EffortTrace tr;
  tr.command.resize(n, 14);
  tr.position.resize(n, 14);
  tr.effort.resize(n, 14);
  const Eigen::VectorXd q0 = StartPose();
  for (int t = 0; t < n; ++t) {
    tr.time.push_back(0.5 * (t + 1));
    Eigen::VectorXd c =
        q0 + (amp.array() * (2 * M_PI * freq.array() * 0.5 * t + phase.array()).sin()).matrix();
    for (const Move& m : s.moves)
      if (t >= m.step && t < m.step + m.hold) c += m.delta;
    tr.command.row(t) = c.transpose();
  }
  tr.start_position = tr.command.row(0).transpose() - s.start_jump;
  const PidGains gains = Pr2Model::Gains();
  for (int t = 0; t < n; ++t) {
    const Eigen::VectorXd dc =
        t > 0 ? (tr.command.row(t) - tr.command.row(t - 1)).transpose().eval() : s.start_jump;
    const Eigen::VectorXd dc1 =
        t > 1 ? (tr.command.row(t - 1) - tr.command.row(t - 2)).transpose().eval()
              : (t == 1 ? s.start_jump : Eigen::VectorXd::Zero(14).eval());
    Eigen::VectorXd push = Eigen::VectorXd::Zero(14);
    for (const Push& p : s.pushes)
      if (t >= p.begin && t < p.begin + p.length) push += p.torque;
    Eigen::VectorXd q = tr.command.row(t).transpose() - 0.05 * dc;
    for (int j = 0; j < 14; ++j) {
      q[j] += push[j] / gains.p[j % 7] + rng.Normal(0, 0.001);  // the arm yields to the push
    }
    tr.position.row(t) = q.transpose();
    Eigen::VectorXd g(14);
    g.head<7>() = model.GravityTorques(Arm::kRight, q.head<7>());
    g.tail<7>() = model.GravityTorques(Arm::kLeft, q.tail<7>());
    Eigen::VectorXd tau =
        dyn.gravity_share.cwiseProduct(g) + dyn.bias + dyn.a1 * dc + dyn.a2 * dc1 + push + s.offset;
    for (int j = 0; j < 14; ++j) {
      tau[j] += 0.3 * std::tanh(dc[j] / 0.01) + rng.Normal(0, 0.1);
    }
    tr.effort.row(t) = tau.transpose();
  }
  return tr;
}

std::vector<int> Truth(const Synth& s) {
  std::vector<int> p(s.steps, 0);
  for (const Push& push : s.pushes)
    for (int t = push.begin; t <= push.begin + push.length && t < s.steps; ++t) p[t] = 1;
  return p;
}

// A person pushing the right hand: ~15 N m of change in 2-norm over four joints.
Eigen::VectorXd RightPush(double scale = 1.0) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(14);
  v.head<4>() << 6, -9, 5, 8;
  return scale * v;
}
Eigen::VectorXd LeftPush() {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(14);
  v.segment<4>(7) << -7, 8, 6, -6;
  return v;
}
// The left hand's faucet move: 0.5-0.6 rad on four joints within one step.
Move FaucetMove(int step) {
  Move m;
  m.step = step;
  m.hold = 3;
  m.delta = Eigen::VectorXd::Zero(14);
  m.delta.segment<4>(7) << 0.6, -0.5, 0.5, 0.55;
  return m;
}

std::vector<EffortTrace> PersonOff(const Pr2Model& model, uint64_t first_seed, int count) {
  std::vector<EffortTrace> out;
  for (int i = 0; i < count; ++i) {
    Synth s;
    s.seed = first_seed + i;
    s.moves = {FaucetMove(5 + i % 7), FaucetMove(90 - i % 5)};
    out.push_back(MakeTrace(s, model));
  }
  return out;
}

int Sum(const std::vector<int>& p) {
  int n = 0;
  for (int v : p) n += v;
  return n;
}

class LabellerTest : public ::testing::Test {
 protected:
  Pr2Model model_;
  RobustLabellerModel Calibrated() const {
    return CalibrateRobustLabeller(PersonOff(model_, 100, 10), model_);
  }
};

Synth WithPushes() {
  Synth s;
  s.seed = 7;
  s.pushes = {
      {10, 2, RightPush()}, {30, 4, RightPush(1.2)}, {60, 6, LeftPush()}, {95, 3, RightPush(0.9)}};
  return s;
}

TEST_F(LabellerTest, LiteralFindsEveryPushButOnlyItsEdges) {
  const Synth s = WithPushes();
  const EffortTrace tr = MakeTrace(s, model_);
  const std::vector<int> p = LabelLiteral(tr, {});
  const LabelScores sc = GradeLabels(p, Truth(s));
  EXPECT_EQ(sc.pushes, 4);
  EXPECT_EQ(sc.pushes_detected, 4);
  EXPECT_EQ(sc.fp, 0);
  // Onset and release steps only: 2 of the (length + 1) truth steps of each push.
  EXPECT_EQ(sc.tp, 8);
  EXPECT_EQ(sc.fn, (3 + 5 + 7 + 4) - 8);
  // The max-over-joints norm with a 5 N m scale finds the same edges.
  LiteralLabellerOptions o;
  o.norm = ChangeNorm::kMaxScaled;
  o.threshold = 1.0;
  o.scale = Eigen::VectorXd::Constant(14, 5.0);
  EXPECT_EQ(GradeLabels(LabelLiteral(tr, o), Truth(s)).tp, 8);
}

TEST_F(LabellerTest, LiteralFlagsTheRobotsOwnFastMove) {
  Synth s;
  s.seed = 8;
  s.moves = {FaucetMove(20)};
  const EffortTrace tr = MakeTrace(s, model_);
  const Eigen::VectorXd d = TorqueChangeScore(tr, {});
  EXPECT_GT(d[20], 20.0);  // as on the PR2: 20-30 N m without anybody touching it
  EXPECT_GE(Sum(LabelLiteral(tr, {})), 2);
}

TEST_F(LabellerTest, RobustFindsPushesWithTheirMiddleSteps) {
  const RobustLabellerModel lab = Calibrated();
  const Synth s = WithPushes();
  const RobustLabels r = LabelRobust(MakeTrace(s, model_), lab, model_);
  const LabelScores sc = GradeLabels(r.p, Truth(s));
  EXPECT_EQ(sc.pushes_detected, 4);
  EXPECT_EQ(sc.fp, 0);
  EXPECT_EQ(sc.fn, 0);
  EXPECT_DOUBLE_EQ(sc.f1, 1.0);
}

TEST_F(LabellerTest, RobustIgnoresAFastMoveAndCatchesAPushDuringOne) {
  const RobustLabellerModel lab = Calibrated();
  Synth quiet;
  quiet.seed = 21;
  quiet.moves = {FaucetMove(20), FaucetMove(70)};
  const EffortTrace tr = MakeTrace(quiet, model_);
  ASSERT_GE(Sum(LabelLiteral(tr, {})), 2);  // the literal labeller is fooled here
  const RobustLabels r = LabelRobust(tr, lab, model_);
  EXPECT_EQ(Sum(r.p), 0) << "max score " << r.score.maxCoeff();

  Synth busy = quiet;
  busy.pushes = {{70, 3, LeftPush()}};  // on the moving arm, starting with the move
  const RobustLabels rb = LabelRobust(MakeTrace(busy, model_), lab, model_);
  const LabelScores sc = GradeLabels(rb.p, Truth(busy));
  EXPECT_EQ(sc.pushes_detected, 1);
  EXPECT_EQ(sc.fp, 0);
  EXPECT_EQ(sc.fn, 0);
}

TEST_F(LabellerTest, CalibrationGivesNoFalsePositivesOnFreshPersonOffTraces) {
  const RobustLabellerModel lab = Calibrated();
  EXPECT_EQ(lab.calibration_traces, 10);
  EXPECT_EQ(lab.calibration_steps, 1200);
  EXPECT_GE(lab.on_threshold, 4.0);
  EXPECT_LT(lab.on_threshold, 12.0);
  EXPECT_GE(lab.off_threshold, 0.75 * lab.on_threshold);
  EXPECT_LE(lab.off_threshold, lab.on_threshold);
  std::vector<std::vector<int>> pred, truth;
  double max_score = 0;
  for (const EffortTrace& tr : PersonOff(model_, 500, 20)) {
    const RobustLabels r = LabelRobust(tr, lab, model_);
    pred.push_back(r.p);
    truth.push_back(std::vector<int>(tr.steps(), 0));
    max_score = std::max(max_score, r.score.maxCoeff());
  }
  const LabelScores sc = GradeLabels(pred, truth);
  EXPECT_LE(sc.fp, 2) << "of " << sc.steps << " steps; on " << lab.on_threshold << " max "
                      << max_score;
  std::cout << "calibration: on " << lab.on_threshold << " off " << lab.off_threshold
            << " score q99.9 " << lab.calibration_score_quantile << "; fresh person-off: fp "
            << sc.fp << " / " << sc.steps << ", max score " << max_score << "\n";
}

TEST_F(LabellerTest, TraceMedianAbsorbsAnUnseenPayloadOffset) {
  RobustLabellerModel lab = Calibrated();
  Synth s = WithPushes();
  s.offset[1] = 3.0;  // N m on the right shoulder lift: a heavier dish
  const EffortTrace tr = MakeTrace(s, model_);
  EXPECT_DOUBLE_EQ(GradeLabels(LabelRobust(tr, lab, model_).p, Truth(s)).f1, 1.0);
  lab.subtract_trace_median = false;
  EXPECT_GT(GradeLabels(LabelRobust(tr, lab, model_).p, Truth(s)).fp, 50);
}

TEST_F(LabellerTest, StartPositionExplainsTheFirstMove) {
  const RobustLabellerModel lab = Calibrated();
  Synth s;
  s.seed = 31;
  s.start_jump = FaucetMove(0).delta;  // the first command moves the left hand far
  EffortTrace tr = MakeTrace(s, model_);
  EXPECT_EQ(Sum(LabelRobust(tr, lab, model_).p), 0);
  tr.start_position.resize(0);  // unknown: the first step's transient looks like a push
  EXPECT_GT(LabelRobust(tr, lab, model_).score[0], 3 * lab.on_threshold);
}

TEST_F(LabellerTest, ContinuousJointsAreComparedModuloTwoPi) {
  const RobustLabellerModel lab = Calibrated();
  const Synth s = WithPushes();
  const EffortTrace tr = MakeTrace(s, model_);
  // Another representative of the forearm and wrist rolls (4, 6, 11, 13) from step 40 on,
  // in the commands only, as when a command is unwrapped and the state is not.
  EffortTrace shifted = tr;
  for (int j : {4, 6, 11, 13}) shifted.command.col(j).tail(tr.steps() - 40).array() += 2 * M_PI;
  const RobustLabels a = LabelRobust(tr, lab, model_), b = LabelRobust(shifted, lab, model_);
  EXPECT_EQ(a.p, b.p);
  EXPECT_LT((a.score - b.score).cwiseAbs().maxCoeff(), 1e-6);
  // A revolute joint is not wrapped: the same shift on the elbow is a real move.
  EffortTrace elbow = tr;
  elbow.command.col(3).tail(tr.steps() - 40).array() += 2 * M_PI;
  EXPECT_GT(LabelRobust(elbow, lab, model_).score[40], 10 * lab.on_threshold);
}

TEST_F(LabellerTest, FalsePositiveTargetRuleMeetsItsTargetOnCalibration) {
  const std::vector<EffortTrace> cal = PersonOff(model_, 100, 10);
  RobustLabellerOptions o;
  o.margin = 1.0;  // the bare threshold the rule finds
  o.min_on_threshold = 0.1;
  o.target_false_positive_rate = 0.002;
  const RobustLabellerModel target = CalibrateRobustLabeller(cal, model_, o);
  long long labelled = 0, steps = 0;
  for (const EffortTrace& tr : cal) {
    labelled += Sum(LabelRobust(tr, target, model_).p);
    steps += tr.steps();
  }
  EXPECT_LE(labelled, 0.002 * steps);
  // Slightly lower and the calibration traces get more labels than the target allows.
  RobustLabellerModel lower = target;
  lower.on_threshold *= 0.97;
  lower.off_threshold = std::min(lower.off_threshold, lower.on_threshold);
  long long more = 0;
  for (const EffortTrace& tr : cal) more += Sum(LabelRobust(tr, lower, model_).p);
  EXPECT_GT(more, 0.002 * steps);
  // Minimum duration and hysteresis let it sit below the plain score quantile.
  o.target_false_positive_rate = 0;
  EXPECT_LT(target.on_threshold, CalibrateRobustLabeller(cal, model_, o).on_threshold);
}

TEST(HysteresisTest, OnOffGapMinimumAndRelease) {
  Eigen::VectorXd z(12);
  z << 0, 6, 3, 3, 1, 0, 6, 0, 0, 5, 2.6, 0;
  // Plain hysteresis (on 5, off 2.5): 1-3 stay on through 3 >= 2.5; 6 alone; 9-10.
  EXPECT_EQ(HysteresisLabels(z, 5, 2.5, 1, 0, 0),
            (std::vector<int>{0, 1, 1, 1, 0, 0, 1, 0, 0, 1, 1, 0}));
  // Without hysteresis (off = on) the 3s drop out.
  EXPECT_EQ(HysteresisLabels(z, 5, 5, 1, 0, 0),
            (std::vector<int>{0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0}));
  // Minimum duration 2 drops the lone spike at 6.
  EXPECT_EQ(HysteresisLabels(z, 5, 2.5, 2, 0, 0),
            (std::vector<int>{0, 1, 1, 1, 0, 0, 0, 0, 0, 1, 1, 0}));
  // Gaps of <= 1 step join nothing here; gaps of 2 join all three runs (before the minimum
  // duration, so the lone spike survives as part of one run) ...
  EXPECT_EQ(HysteresisLabels(z, 5, 2.5, 2, 1, 0), HysteresisLabels(z, 5, 2.5, 2, 0, 0));
  EXPECT_EQ(HysteresisLabels(z, 5, 2.5, 2, 2, 0),
            (std::vector<int>{0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0}));
  // ... and the release step follows each run.
  EXPECT_EQ(HysteresisLabels(z, 5, 2.5, 2, 0, 1),
            (std::vector<int>{0, 1, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1}));
}

TEST(SampledRuleTest, RunsGapsAndPaddingAtTheSampleRateThenSteps) {
  // 5 steps x 4 samples; sample s of step t is entry (t, s), in time order 4 t + s.
  auto scores = [](std::initializer_list<int> on) {
    Eigen::MatrixXd z = Eigen::MatrixXd::Zero(5, 4);
    for (int k : on) z(k / 4, k % 4) = 6;
    return z;
  };
  SampleRule rule{.samples = 4, .min_run = 2, .max_gap = 0, .pad_before = 0, .pad_after = 0};
  const Eigen::MatrixXd run =
      scores({5, 6, 7, 8, 9, 10});  // step 1's last three, step 2's first three
  EXPECT_EQ(SampledLabels(run, 5, 2.5, rule), (std::vector<int>{0, 1, 1, 0, 0}));
  rule.pad_before = 2;  // samples 3 and 4: sample 3 is step 0's
  EXPECT_EQ(SampledLabels(run, 5, 2.5, rule), (std::vector<int>{1, 1, 1, 0, 0}));
  rule.pad_before = 0;
  rule.pad_after = 2;  // samples 11 and 12: 12 is step 3's
  EXPECT_EQ(SampledLabels(run, 5, 2.5, rule), (std::vector<int>{0, 1, 1, 1, 0}));
  rule.pad_after = 0;
  // A lone sample is a spike under min_run 2, a run of its own under 1.
  EXPECT_EQ(SampledLabels(scores({17}), 5, 2.5, rule), (std::vector<int>{0, 0, 0, 0, 0}));
  rule.min_run = 1;
  EXPECT_EQ(SampledLabels(scores({17}), 5, 2.5, rule), (std::vector<int>{0, 0, 0, 0, 1}));
  // Two runs of 2 with a gap of 2: each too short for min_run 3 unless the gap is closed.
  rule.min_run = 3;
  const Eigen::MatrixXd two = scores({5, 6, 9, 10});
  EXPECT_EQ(SampledLabels(two, 5, 2.5, rule), (std::vector<int>{0, 0, 0, 0, 0}));
  rule.max_gap = 2;
  EXPECT_EQ(SampledLabels(two, 5, 2.5, rule), (std::vector<int>{0, 1, 1, 0, 0}));
  // Trimming cuts a run's end before the padding and keeps at least its first sample.
  rule = {
      .samples = 4, .min_run = 1, .max_gap = 0, .pad_before = 0, .pad_after = 0, .trim_after = 3};
  EXPECT_EQ(SampledLabels(run, 5, 2.5, rule), (std::vector<int>{0, 1, 0, 0, 0}));  // 5..7 stay
  rule.trim_after = 100;
  EXPECT_EQ(SampledLabels(run, 5, 2.5, rule), (std::vector<int>{0, 1, 0, 0, 0}));  // 5 stays
  rule.pad_after = 4;  // 5 + 4 samples: up to 9, step 2
  EXPECT_EQ(SampledLabels(run, 5, 2.5, rule), (std::vector<int>{0, 1, 1, 0, 0}));
}

TEST(GradeLabelsTest, ExactNumbers) {
  const std::vector<int> pred = {0, 1, 1, 0, 0, 1, 0, 0, 1, 1};
  const std::vector<int> truth = {0, 1, 1, 1, 0, 0, 0, 1, 1, 0};
  const LabelScores a = GradeLabels(pred, truth);
  EXPECT_EQ(a.tp, 3);
  EXPECT_EQ(a.fp, 2);
  EXPECT_EQ(a.fn, 2);
  EXPECT_EQ(a.tn, 3);
  EXPECT_DOUBLE_EQ(a.precision, 0.6);
  EXPECT_DOUBLE_EQ(a.recall, 0.6);
  EXPECT_DOUBLE_EQ(a.f1, 0.6);
  EXPECT_EQ(a.pushes, 2);
  EXPECT_EQ(a.pushes_detected, 2);
  EXPECT_EQ(a.predicted_runs, 3);
  EXPECT_EQ(a.false_alarm_runs, 1);
  // Where the errors are: step 3 is the first push's last, step 7 the second's first; step 9
  // follows a push, step 5 is apart from both.
  EXPECT_EQ(a.fn_last, 1);
  EXPECT_EQ(a.fn_first, 1);
  EXPECT_EQ(a.fn_inner + a.fn_single, 0);
  EXPECT_EQ(a.fp_after, 1);
  EXPECT_EQ(a.fp_apart, 1);
  EXPECT_EQ(a.fp_before, 0);
  // Pooled with an episode whose push is missed.
  const LabelScores b = GradeLabels({pred, {0, 0, 0, 0}}, {truth, {0, 1, 1, 0}});
  EXPECT_EQ(b.steps, 14);
  EXPECT_EQ(b.fn, 4);
  EXPECT_EQ(b.tn, 5);
  EXPECT_DOUBLE_EQ(b.recall, 3.0 / 7.0);
  EXPECT_DOUBLE_EQ(b.f1, 0.5);
  EXPECT_EQ(b.pushes, 3);
  EXPECT_DOUBLE_EQ(b.push_detection_rate, 2.0 / 3.0);
  EXPECT_EQ(b.fn_first, 2);
  EXPECT_EQ(b.fn_last, 2);
  // A missed middle step, a missed one-step push, a false step between a push's end and the
  // next push (after, not before) and one right before a push.
  const LabelScores d = GradeLabels(std::vector<int>{1, 0, 1, 1, 0, 0, 1, 1},
                                    std::vector<int>{1, 1, 1, 0, 1, 0, 0, 1});
  EXPECT_EQ(d.fn_inner, 1);
  EXPECT_EQ(d.fn_single, 1);
  EXPECT_EQ(d.fn_first + d.fn_last, 0);
  EXPECT_EQ(d.fp_after, 1);
  EXPECT_EQ(d.fp_before, 1);
  EXPECT_EQ(d.fp_apart, 0);
  EXPECT_EQ(d.fn_first + d.fn_last + d.fn_inner + d.fn_single, d.fn);
  EXPECT_EQ(d.fp_after + d.fp_before + d.fp_apart, d.fp);
  // Nothing to find and nothing claimed.
  const LabelScores c = GradeLabels(std::vector<int>{0, 0}, std::vector<int>{0, 0});
  EXPECT_DOUBLE_EQ(c.precision, 1.0);
  EXPECT_DOUBLE_EQ(c.recall, 1.0);
  EXPECT_DOUBLE_EQ(c.push_detection_rate, 1.0);
}

// The F1's interval resamples whole episodes: one episode, or episodes that all score the
// same, leave no spread; episodes that differ give one around the pooled F1, and the same
// input gives the same interval.
TEST(GradeLabelsTest, F1IntervalIsAnEpisodeBootstrap) {
  const std::vector<int> pred = {0, 1, 1, 0, 0, 1, 0, 0, 1, 1};
  const std::vector<int> truth = {0, 1, 1, 1, 0, 0, 0, 1, 1, 0};
  const LabelScores one = GradeLabels(pred, truth);
  EXPECT_DOUBLE_EQ(one.f1_lower, one.f1);
  EXPECT_DOUBLE_EQ(one.f1_upper, one.f1);
  const LabelScores same = GradeLabels({pred, pred, pred}, {truth, truth, truth});
  EXPECT_DOUBLE_EQ(same.f1_lower, 0.6);
  EXPECT_DOUBLE_EQ(same.f1_upper, 0.6);
  std::vector<std::vector<int>> p, y;
  for (int e = 0; e < 12; ++e) {
    p.push_back(e % 3 ? truth : std::vector<int>(truth.size(), 0));  // every third one missed
    y.push_back(truth);
  }
  const LabelScores mixed = GradeLabels(p, y);
  EXPECT_LT(mixed.f1_lower, mixed.f1);
  EXPECT_GT(mixed.f1_upper, mixed.f1);
  EXPECT_LE(mixed.f1_upper, 1.0);
  EXPECT_GE(mixed.f1_lower, 0.0);
  const LabelScores again = GradeLabels(p, y);
  EXPECT_EQ(again.f1_lower, mixed.f1_lower);
  EXPECT_EQ(again.f1_upper, mixed.f1_upper);
}

template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(LabellerTest, BadInputNamesTheField) {
  Synth s;
  s.steps = 20;
  EffortTrace tr = MakeTrace(s, model_);
  EffortTrace short_cmd = tr;
  short_cmd.command.conservativeResize(19, 14);
  EXPECT_NE(ErrorOf([&] { LabelLiteral(short_cmd, {}); }).find("EffortTrace.command has 19 rows"),
            std::string::npos);
  EffortTrace nan = tr;
  nan.effort(3, 5) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ErrorOf([&] { LabelLiteral(nan, {}); }).find("EffortTrace.effort(3, 5) is not finite"),
            std::string::npos);
  EffortTrace narrow = tr;
  narrow.position.conservativeResize(20, 13);
  EXPECT_NE(ErrorOf([&] { LabelLiteral(narrow, {}); }).find("EffortTrace.position has 13 columns"),
            std::string::npos);
  EffortTrace back = tr;
  back.time[4] = back.time[3];
  EXPECT_NE(ErrorOf([&] { LabelLiteral(back, {}); }).find("time[4]"), std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              CalibrateRobustLabeller({tr, nan}, model_);
            }).find("person_off[1].effort"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { CalibrateRobustLabeller({tr}, model_); }).find("person-off steps"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              GradeLabels(std::vector<int>{0, 1}, std::vector<int>{0});
            }).find("episode 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              GradeLabels(std::vector<int>{0, 2}, std::vector<int>{0, 1});
            }).find("step 1"),
            std::string::npos);
  RobustLabellerOptions o;
  o.off_ratio = 1.5;
  EXPECT_NE(ErrorOf([&] { CalibrateRobustLabeller({tr}, model_, o); }).find("off_ratio"),
            std::string::npos);
}

TEST_F(LabellerTest, TraceAndLabelsFromARecordedEpisode) {
  const Synth s = WithPushes();
  const EffortTrace tr = MakeTrace(s, model_);
  const core::Layout layout = core::Layout::Washing();
  core::Episode e;
  e.x = core::StepMatrix::Zero(tr.steps(), layout.dim());
  e.x.middleCols(layout.s_robot().begin, 14) = tr.effort;
  e.x.middleCols(layout.u().begin, 14) = tr.position;
  const std::vector<int> truth = Truth(s);
  for (int t = 0; t < tr.steps(); ++t) e.x(t, layout.p_index()) = truth[t] ? 1.0 : 0.0;
  const EffortTrace back = TraceFromEpisode(e, layout, tr.command, tr.time, tr.start_position);
  EXPECT_EQ(back.effort, tr.effort);
  EXPECT_EQ(back.position, tr.position);
  EXPECT_EQ(LabelsFromEpisode(e, layout), truth);
  EXPECT_NE(ErrorOf([&] {
              TraceFromEpisode(e, layout, tr.command.topRows(5), tr.time);
            }).find("TraceFromEpisode.command has 5 rows"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              TraceFromEpisode(e, core::Layout::Toy2d(), tr.command, tr.time);
            }).find("14 torques"),
            std::string::npos);
}

TEST_F(LabellerTest, JsonRoundTripAndStrictParsing) {
  const RobustLabellerModel lab = Calibrated();
  const std::string text = RobustLabellerToJson(lab);
  const RobustLabellerModel back = RobustLabellerFromJson(text);
  EXPECT_EQ(back.weights, lab.weights);
  EXPECT_EQ(back.sigma, lab.sigma);
  EXPECT_EQ(back.on_threshold, lab.on_threshold);
  const EffortTrace tr = MakeTrace(WithPushes(), model_);
  EXPECT_EQ(LabelRobust(tr, back, model_).p, LabelRobust(tr, lab, model_).p);

  auto edit = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  EXPECT_NE(ErrorOf([&] {
              RobustLabellerFromJson(edit("\"max_gap\"", "\"bogus\": 1, \"max_gap\""));
            }).find("'bogus': unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              RobustLabellerFromJson(edit("\"min_steps\": 2", "\"min_steps\": \"2\""));
            }).find("'min_steps': must be an integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              RobustLabellerFromJson(edit("\"command_lags\": 3", "\"command_lags\": 9"));
            }).find("features"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              RobustLabellerFromJson(edit("\"sigma\": [\n", "\"sigma\": [1.0,\n"));
            }).find("'sigma'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { RobustLabellerFromJson("{"); }).find("parse error"), std::string::npos);
  // A different torso changes the gravity features: refused.
  const Pr2Model raised(Pr2ModelOptions{.torso_lift = 0.2});
  EXPECT_NE(ErrorOf([&] { LabelRobust(tr, lab, raised); }).find("torso_lift"), std::string::npos);
}

// Adds the joint torques with which the PID resists a force at an arm's tool
// (tau = -J^T [F; 0], J at the measured angles of step t).
void AddToolForce(const Pr2Model& model, Arm arm, int t, const Eigen::Vector3d& force,
                  EffortTrace* tr) {
  const int a = static_cast<int>(arm);
  const ArmVector q = tr->position.row(t).segment<kArmDof>(7 * a).transpose();
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  w.head<3>() = force;
  tr->effort.row(t).segment<kArmDof>(7 * a) -= (model.Jacobian(arm, q).transpose() * w).transpose();
}

// A force between the hands (the sponge on the held dish): +f on the left tool, -f on the
// right one, swinging with the stroke (period 6 steps, amplitude `amplitude` N).
void AddInternalForce(const Pr2Model& model, double amplitude, uint64_t seed, EffortTrace* tr) {
  core::Rng rng(seed);
  const double phase = rng.Uniform(0, 2 * M_PI);
  for (int t = 0; t < tr->steps(); ++t) {
    const Eigen::Vector3d f(0.3 * amplitude * std::sin(2 * M_PI * t / 6 + phase), 0,
                            amplitude * (1 + std::sin(2 * M_PI * t / 6 + phase)));
    AddToolForce(model, Arm::kLeft, t, f, tr);
    AddToolForce(model, Arm::kRight, t, -f, tr);
  }
}

// Person-off scrubbing: the hands' own slow motion and the stroke's force between them (no
// faucet moves in this phase).
std::vector<EffortTrace> ScrubbingPersonOff(const Pr2Model& model, uint64_t first_seed, int count) {
  std::vector<EffortTrace> out;
  for (int i = 0; i < count; ++i) {
    Synth s;
    s.seed = first_seed + i;
    out.push_back(MakeTrace(s, model));
    AddInternalForce(model, 6.0, first_seed + 1000 + i, &out.back());
  }
  return out;
}

TEST_F(LabellerTest, ForceChannelCancelsForcesBetweenTheHandsAndFindsAPerson) {
  const std::vector<EffortTrace> cal = ScrubbingPersonOff(model_, 100, 10);
  RobustLabellerOptions joints, force;
  force.joint_channel = false;
  force.force.enabled = true;
  const RobustLabellerModel by_joints = CalibrateRobustLabeller(cal, model_, joints);
  const RobustLabellerModel by_force = CalibrateRobustLabeller(cal, model_, force);
  ASSERT_EQ(by_force.force_weights.rows(), 3);
  ASSERT_EQ(by_force.force_weights.cols(), ForceFeatureCount(force.features, force.force));

  // A stroke pressing three times harder than any calibration trace, and a person pressing
  // the sponge arm down with 12 N over steps 60-65.
  Synth s;
  s.seed = 41;
  EffortTrace tr = MakeTrace(s, model_);
  AddInternalForce(model_, 18.0, 77, &tr);
  const std::vector<int> none(tr.steps(), 0);
  EXPECT_GT(GradeLabels(LabelRobust(tr, by_joints, model_).p, none).fp, 0)
      << "the joint residuals should see the harder stroke";
  const RobustLabels quiet = LabelRobust(tr, by_force, model_);
  EXPECT_EQ(Sum(quiet.p), 0) << "max force score " << quiet.score.maxCoeff();

  std::vector<int> truth(tr.steps(), 0);
  for (int t = 60; t < 66; ++t) {
    AddToolForce(model_, Arm::kLeft, t, Eigen::Vector3d(0, 0, -12), &tr);
    truth[t] = 1;
  }
  truth[66] = 1;  // the step in which the person let go
  const RobustLabels r = LabelRobust(tr, by_force, model_);
  ASSERT_EQ(r.force_residual.rows(), tr.steps());
  EXPECT_LT(r.force_residual(62, 2), -8.0) << "the person's 12 N down, in N";
  const LabelScores sc = GradeLabels(r.p, truth);
  EXPECT_EQ(sc.pushes_detected, 1);
  EXPECT_EQ(sc.fp, 0);
  EXPECT_GE(sc.recall, 6.0 / 7.0);
}

TEST_F(LabellerTest, SettlingStepsAreNeitherScoredNorCalibratedOn) {
  // The arm lags its command by 0.3 rad at step 50 (a velocity-limited move) and rings for
  // two steps with torques no linear feature explains.
  auto ringing = [&](uint64_t seed) {
    Synth s;
    s.seed = seed;
    EffortTrace tr = MakeTrace(s, model_);
    tr.position(50, 8) = tr.command(50, 8) - 0.3;
    tr.effort.row(50).segment<4>(7) += Eigen::RowVector4d(25, -20, 15, 10);
    tr.effort.row(51).segment<4>(7) += Eigen::RowVector4d(-15, 18, -12, 9);
    tr.effort.row(52).segment<4>(7) += Eigen::RowVector4d(8, -6, 7, -5);
    return tr;
  };
  std::vector<EffortTrace> cal = PersonOff(model_, 100, 10);
  for (int i = 0; i < 3; ++i) cal.push_back(ringing(300 + i));
  RobustLabellerOptions plain, settle;
  settle.settle_error = 0.2;
  settle.settle_steps = 2;
  const RobustLabellerModel lab_plain = CalibrateRobustLabeller(cal, model_, plain);
  const RobustLabellerModel lab_settle = CalibrateRobustLabeller(cal, model_, settle);
  // The ringing inflates the plain calibration's noise and threshold.
  EXPECT_GT(lab_plain.on_threshold * lab_plain.sigma[7],
            lab_settle.on_threshold * lab_settle.sigma[7]);

  Synth s = WithPushes();
  EffortTrace tr = MakeTrace(s, model_);
  tr.position(50, 8) = tr.command(50, 8) - 0.3;
  tr.effort.row(51).segment<4>(7) += Eigen::RowVector4d(-15, 18, -12, 9);
  const RobustLabels r = LabelRobust(tr, lab_settle, model_);
  for (int t : {50, 51, 52}) {
    EXPECT_EQ(r.settling[t], 1) << t;
    EXPECT_EQ(r.score[t], 0) << t;
  }
  EXPECT_EQ(r.settling[53], 0);
  EXPECT_EQ(r.settling[49], 0);
  // Every push is still found, nothing else is labelled.
  const LabelScores sc = GradeLabels(r.p, Truth(s));
  EXPECT_EQ(sc.pushes_detected, 4);
  EXPECT_EQ(sc.fp, 0);
}

TEST_F(LabellerTest, ChannelAndSettlingOptionsAreChecked) {
  RobustLabellerOptions o;
  std::string error;
  o.joint_channel = false;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("nothing to score"), std::string::npos) << error;
  o.force.enabled = true;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.force.damping = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("force.damping"), std::string::npos) << error;
  o.force.damping = 1e-4;
  o.settle_error = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("settle_error"), std::string::npos) << error;
  o.settle_error = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&error));
  o.settle_error = 0.2;
  o.settle_steps = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("settle_steps"), std::string::npos) << error;
}

TEST_F(LabellerTest, ForceChannelJsonRoundTrip) {
  RobustLabellerOptions o;
  o.force.enabled = true;
  o.settle_error = 0.2;
  const RobustLabellerModel lab =
      CalibrateRobustLabeller(ScrubbingPersonOff(model_, 100, 10), model_, o);
  const std::string text = RobustLabellerToJson(lab);
  const RobustLabellerModel back = RobustLabellerFromJson(text);
  EXPECT_EQ(back.force_weights, lab.force_weights);
  EXPECT_EQ(back.force_sigma, lab.force_sigma);
  EXPECT_EQ(back.settle_error, 0.2);
  EXPECT_TRUE(back.force.enabled);
  EffortTrace tr = MakeTrace(WithPushes(), model_);
  AddInternalForce(model_, 6.0, 5, &tr);
  EXPECT_EQ(LabelRobust(tr, back, model_).p, LabelRobust(tr, lab, model_).p);
  // The force weights' size follows the features: a short row is named.
  std::string bad = text;
  const size_t at = bad.find("\"weights\": [", bad.find("\"force\""));
  ASSERT_NE(at, std::string::npos);
  const size_t row = bad.find('[', bad.find('[', at) + 1);
  bad.insert(row + 1, "1.0, ");
  EXPECT_NE(ErrorOf([&] { RobustLabellerFromJson(bad); }).find("force.weights[0]"),
            std::string::npos);
  // A version-1 file (before the force channel) is refused with the remedy.
  std::string old = text;
  old.replace(old.find("\"version\": 2"), 12, "\"version\": 1");
  EXPECT_NE(ErrorOf([&] { RobustLabellerFromJson(old); }).find("re-run the calibration"),
            std::string::npos);
}

// K efforts per step from MakeTrace's trace: sample i (1..K) adds a kick of the fresh command
// that fades along the period, 1.5 (K - i) / (K - 1) A1 dc_t (so sample K is the step's own
// effort), its own noise, and the person's torque where a push covers the sample (pushes
// given as [begin, end) in sample time, entry t K + i - 1).
EffortTrace MakeSampledTrace(const Synth& s, const Pr2Model& model, int samples,
                             const std::vector<std::pair<int, int>>& pushes = {},
                             const Eigen::VectorXd& torque = RightPush()) {
  static const ArmDynamics dyn;
  EffortTrace tr = MakeTrace(s, model);
  core::Rng rng(s.seed + 1000);
  tr.sampled_effort.resize(tr.steps(), 14 * samples);
  for (int t = 0; t < tr.steps(); ++t) {
    const Eigen::VectorXd dc =
        t > 0 ? (tr.command.row(t) - tr.command.row(t - 1)).transpose().eval() : s.start_jump;
    for (int i = 1; i <= samples; ++i) {
      Eigen::VectorXd tau = tr.effort.row(t).transpose();
      if (i < samples) {
        tau += 1.5 * (samples - i) / (samples - 1.0) * (dyn.a1 * dc);
        for (int j = 0; j < 14; ++j) tau[j] += rng.Normal(0, 0.1);
      }
      const int at = t * samples + i - 1;
      for (const auto& [b, e] : pushes)
        if (at >= b && at < e) tau += torque;
      tr.sampled_effort.row(t).segment(14 * (i - 1), 14) = tau.transpose();
    }
    tr.effort.row(t) = tr.sampled_effort.row(t).tail(14);
  }
  return tr;
}

std::vector<EffortTrace> SampledPersonOff(const Pr2Model& model, uint64_t first_seed, int count,
                                          int samples) {
  std::vector<EffortTrace> out;
  for (int i = 0; i < count; ++i) {
    Synth s;
    s.seed = first_seed + i;
    s.moves = {FaucetMove(5 + i % 7), FaucetMove(90 - i % 5)};
    out.push_back(MakeSampledTrace(s, model, samples));
  }
  return out;
}

TEST_F(LabellerTest, SampledLabellerDatesPushesInsideTheStep) {
  constexpr int kSamples = 5;
  RobustLabellerOptions o;
  o.sample_rule = {
      .samples = kSamples, .min_run = 2, .max_gap = 1, .pad_before = 0, .pad_after = 0};
  const std::vector<EffortTrace> off = SampledPersonOff(model_, 100, 10, kSamples);
  const RobustLabellerModel lab = CalibrateRobustLabeller(off, model_, o);
  ASSERT_EQ(lab.sample_weights.size(), kSamples - 1u);
  Synth quiet;
  quiet.seed = 300;
  quiet.moves = {FaucetMove(20), FaucetMove(70)};
  EXPECT_EQ(Sum(LabelRobust(MakeSampledTrace(quiet, model_, kSamples), lab, model_).p), 0);
  // Each sample has its own weights: with the step's weights for every sample the fresh
  // command's kick in the early samples reads as a person.
  RobustLabellerModel shared = lab;
  for (Eigen::MatrixXd& w : shared.sample_weights) w = lab.weights;
  EXPECT_GT(Sum(LabelRobust(MakeSampledTrace(quiet, model_, kSamples), shared, model_).p), 0);

  // A hold over samples 1-4 of step 40 (let go before its step sample) and one from sample
  // 2 of step 70 to sample 2 of step 72.
  const EffortTrace pushed = MakeSampledTrace(quiet, model_, kSamples, {{200, 204}, {351, 362}});
  std::vector<int> truth(quiet.steps, 0);
  for (int t : {40, 70, 71, 72}) truth[t] = 1;
  const RobustLabels r = LabelRobust(pushed, lab, model_);
  EXPECT_EQ(r.p, truth);
  EXPECT_EQ(r.sample_score.rows(), quiet.steps);
  EXPECT_EQ(r.sample_score.cols(), kSamples);
  EXPECT_GT(r.sample_score(40, 0), lab.on_threshold);
  EXPECT_LT(r.sample_score(40, kSamples - 1), lab.off_threshold);
  // The 2 Hz rule, calibrated on the same traces, sees only the step samples: the first
  // hold never reaches one.
  const RobustLabellerModel step_rate = CalibrateRobustLabeller(off, model_, {});
  EXPECT_EQ(LabelRobust(pushed, step_rate, model_).p[40], 0);
}

TEST_F(LabellerTest, SampledLabellerChecksTheSampleCountAndRoundTripsAsJson) {
  RobustLabellerOptions o;
  o.force.enabled = true;
  o.sample_rule.samples = 3;
  const std::vector<EffortTrace> off = SampledPersonOff(model_, 100, 6, 3);
  const RobustLabellerModel lab = CalibrateRobustLabeller(off, model_, o);
  // Calibration and labelling need traces of as many samples per step.
  std::vector<EffortTrace> mixed = off;
  mixed[4] = MakeTrace(Synth{}, model_);
  EXPECT_NE(ErrorOf([&] {
              CalibrateRobustLabeller(mixed, model_, o);
            }).find("person_off[4] carries 1 effort samples per step, sample_rule.samples is 3"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LabelRobust(MakeTrace(Synth{}, model_), lab, model_);
            }).find("the trace carries 1 effort samples per step"),
            std::string::npos);
  EffortTrace ragged = off[0];
  ragged.sampled_effort.conservativeResize(Eigen::NoChange, 30);
  EXPECT_NE(ErrorOf([&] { ValidateTrace(ragged); }).find("EffortTrace.sampled_effort is 120 x 30"),
            std::string::npos);
  o.sample_rule.min_run = 0;
  EXPECT_NE(ErrorOf([&] { CalibrateRobustLabeller(off, model_, o); }).find("sample_rule.min_run"),
            std::string::npos);

  const std::string text = RobustLabellerToJson(lab);
  const RobustLabellerModel back = RobustLabellerFromJson(text);
  EXPECT_EQ(back.sample_rule.samples, 3);
  EXPECT_EQ(back.sample_weights, lab.sample_weights);
  EXPECT_EQ(back.sample_sigma, lab.sample_sigma);
  EXPECT_EQ(back.sample_force_weights, lab.sample_force_weights);
  EXPECT_EQ(back.sample_force_sigma, lab.sample_force_sigma);
  const EffortTrace fresh = SampledPersonOff(model_, 400, 1, 3)[0];
  EXPECT_EQ(LabelRobust(fresh, back, model_).p, LabelRobust(fresh, lab, model_).p);
  // A sigma list one short is named.
  std::string bad = text;
  const size_t at = bad.find("\"sigma\": [", bad.find("\"samples\": {"));
  ASSERT_NE(at, std::string::npos);
  const size_t first = bad.find('[', bad.find('[', at) + 1);
  bad.erase(first + 1, bad.find(',', first) - first);
  EXPECT_NE(ErrorOf([&] { RobustLabellerFromJson(bad); }).find("samples.sigma[0]"),
            std::string::npos);
}

// The labeller file is read back by every prepare report and by users: a damaged one is an
// error naming a field, never a crash or a labeller that labels with garbage.
TEST_F(LabellerTest, AThousandMutatedSampledLabellerFilesLoadOrFailCleanly) {
  RobustLabellerOptions o;
  o.force.enabled = true;
  o.sample_rule.samples = 3;
  const std::string text =
      RobustLabellerToJson(CalibrateRobustLabeller(SampledPersonOff(model_, 100, 6, 3), model_, o));
  std::mt19937_64 rng(17);
  int refused = 0;
  for (int i = 0; i < 1000; ++i) {
    try {
      const RobustLabellerModel m = RobustLabellerFromJson(testing::Mutate(text, &rng));
      std::string error;
      EXPECT_TRUE(m.IsValid(&error)) << error;  // what loads is a usable labeller
    } catch (const std::runtime_error& e) {
      ++refused;
      EXPECT_LT(std::string(e.what()).size(), 2000u);
    }
  }
  EXPECT_GT(refused, 300);
}

}  // namespace
}  // namespace assistopt::robot::washing
