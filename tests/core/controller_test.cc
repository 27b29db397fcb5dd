#include "core/controller.h"

#include <gtest/gtest.h>

#include "core/no_optimizer.h"
#include "core/trainer.h"
#include "tests/core/test_util.h"

namespace assistopt::core {
namespace {

// The paper's Algorithm 2 inner loop, kept minimal here (solvers/ has the real one).
class PlainNormalizedGradient final : public Optimizer {
 public:
  explicit PlainNormalizedGradient(double eps) : eps_(eps) {}
  std::string Name() const override { return "test-nsgd"; }
  Summary Minimize(const DifferentiableFunction& f, const Box& box, const Budget& budget,
                   Eigen::VectorXd* u) override {
    Summary s;
    s.solver = Name();
    box.Project(*u);
    Eigen::VectorXd g(u->size());
    double cost;
    f.Evaluate(u->data(), &cost, g.data());
    s.initial_cost = cost;
    for (int it = 0; it < budget.max_iterations; ++it) {
      const double n = g.norm();
      if (n == 0) break;
      *u -= eps_ * g / n;
      box.Project(*u);
      f.Evaluate(u->data(), &cost, g.data());
      ++s.iterations;
    }
    s.final_cost = cost;
    s.termination = Termination::kIterationLimit;
    return s;
  }

 private:
  double eps_;
};

Box UnitBox(int n) {
  return {Eigen::VectorXd::Constant(n, -1.0), Eigen::VectorXd::Constant(n, 1.0)};
}

ControlReferences GoalRefs(const Layout& layout, double ux, double uy) {
  ControlReferences r = ControlReferences::None(layout);
  r.u << ux, uy;
  r.u_mask.setConstant(true);
  return r;
}

TEST(Controller, NoBpExecutesTheModelsOwnPredictionInsideTheBox) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 6, 3);
  ControllerOptions options;
  NoOptimizer none;
  Controller c(model, UnitBox(2), options, &none);
  c.Reset(Eigen::Vector2d(0.2, 0.1));
  Eigen::VectorXd s(2);
  s << 0.0, 0.0;
  ControlDecision d = c.Step(s, ControlReferences::None(layout));
  EXPECT_EQ(d.u, Eigen::Vector2d(0.2, 0.1));  // step 1 executes u_0
  // From step 2 on, the executed control is the previous prediction, clamped.
  Eigen::VectorXd predicted = d.x_pred.segment(2, 2);
  UnitBox(2).Project(predicted);
  d = c.Step(s, ControlReferences::None(layout));
  EXPECT_EQ(d.u, predicted);
}

TEST(Controller, OptimisationLowersTheObjectiveAndRespectsTheBox) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 6, 4);
  PlainNormalizedGradient nsgd(0.1);
  ControllerOptions options;
  options.budget.max_iterations = 5;
  Box box{Eigen::Vector2d(-0.3, -0.3), Eigen::Vector2d(0.3, 0.3)};
  Controller c(model, box, options, &nsgd);
  c.Reset(Eigen::Vector2d::Zero());
  Rng rng(7);
  for (int t = 0; t < 30; ++t) {
    Eigen::VectorXd s(2);
    s << rng.Normal(), rng.Normal();
    const ControlDecision d = c.Step(s, GoalRefs(layout, 5.0, -5.0));
    EXPECT_TRUE(box.Contains(d.u)) << "step " << t << ": " << d.u.transpose();
    EXPECT_LE(d.summary.final_cost, d.summary.initial_cost + 1e-12) << "step " << t;
    EXPECT_GE(d.p_pred, 0.0);
    EXPECT_LE(d.p_pred, 1.0);
  }
  EXPECT_EQ(c.steps(), 30);
}

TEST(Controller, SameInputsGiveIdenticalControls) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 6, 5);
  auto run = [&] {
    PlainNormalizedGradient nsgd(0.05);
    Controller c(model, UnitBox(2), ControllerOptions{}, &nsgd);
    c.Reset(Eigen::Vector2d(0.5, 0.5));
    std::vector<Eigen::VectorXd> us;
    Rng rng(8);
    for (int t = 0; t < 20; ++t) {
      Eigen::VectorXd s(2);
      s << rng.Normal(), rng.Normal();
      us.push_back(c.Step(s, GoalRefs(layout, 1.0, 0.0)).u);
    }
    return us;
  };
  EXPECT_EQ(run(), run());
}

TEST(Controller, AbortsWhenPredictedAssistanceReachesTheThreshold) {
  // Train on the synthetic system where p = 1 exactly when x > 1.
  const Dataset data = testing::SyntheticDataset(60, 25, 1);
  TrainerOptions t;
  t.hidden = 12;
  t.epochs = 80;
  t.adam.learning_rate = 5e-3;
  const AutoregressiveModel model = Trainer(t).Train(data).model;
  ControllerOptions options;
  NoOptimizer none;
  options.abort_threshold = 0.8;
  Controller c(model, UnitBox(2), options, &none);
  // Drive along +x from x = 0: the abort must come once x passes 1, not before.
  c.Reset(Eigen::Vector2d(1.0, 0.0));
  int abort_step = -1;
  for (int t = 0; t < 12; ++t) {
    Eigen::VectorXd s(2);
    s << 0.2 * t, 0.0;
    const ControlDecision d = c.Decide(s, ControlReferences::None(model.layout()));
    c.Commit(s, Eigen::Vector2d(1.0, 0.0));
    if (d.abort) {
      abort_step = t;
      break;
    }
  }
  // x_{t+1} = 0.2 (t + 1) > 1 first at t = 5.
  EXPECT_GE(abort_step, 4);
  EXPECT_LE(abort_step, 6);
}

TEST(Controller, CommitRejectsWrongSizesNonFiniteValuesAndABadLabel) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 3, 7);
  ControllerOptions options;
  NoOptimizer none;
  Controller c(model, UnitBox(2), options, &none);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)), std::invalid_argument);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, NAN)),
               std::invalid_argument);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), 1.5),
               std::invalid_argument);
  EXPECT_THROW(c.Decide(Eigen::VectorXd::Zero(5), ControlReferences::None(layout)),
               std::invalid_argument);
  EXPECT_EQ(c.steps(), 0);
}

TEST(Controller, RejectsABoxOfTheWrongSizeAndAMissingOptimizer) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 3, 6);
  EXPECT_THROW(Controller(model, UnitBox(3), ControllerOptions{}, nullptr), std::invalid_argument);
  EXPECT_THROW(Controller(model, UnitBox(2), ControllerOptions{}, nullptr), std::invalid_argument);
}

TEST(Controller, AnEnsembleOfOneModelTwiceDecidesExactlyAsTheModelAlone) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 6, 4);
  PlainNormalizedGradient nsgd_a(0.1), nsgd_b(0.1);
  ControllerOptions options;
  options.budget.max_iterations = 5;
  Controller single(model, UnitBox(2), options, &nsgd_a);
  Controller twice(std::vector<const AutoregressiveModel*>{&model, &model}, UnitBox(2), options,
                   &nsgd_b);
  EXPECT_EQ(twice.ensemble_size(), 2);
  single.Reset(Eigen::Vector2d(0.1, 0.0));
  twice.Reset(Eigen::Vector2d(0.1, 0.0));
  Rng rng(3);
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd s(2);
    s << rng.Normal(), rng.Normal();
    const ControlDecision a = single.Step(s, GoalRefs(layout, 0.5, -0.2));
    const ControlDecision b = twice.Step(s, GoalRefs(layout, 0.5, -0.2));
    ASSERT_EQ(a.u, b.u) << "step " << t;  // halves of equal values sum exactly
    ASSERT_EQ(a.p_pred, b.p_pred) << "step " << t;
  }
}

TEST(Controller, AnEnsembleStartsFromTheMeanPredictionAndReportsTheMeanAssistance) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel m1 = testing::RandomModel(layout, 5, 11),
                            m2 = testing::RandomModel(layout, 5, 12);
  ControllerOptions options;
  // No BP: the executed control is the start point, so each step can be checked.
  NoOptimizer none;
  const Eigen::Vector2d u0(0.3, -0.1);
  const Box wide{Eigen::Vector2d::Constant(-5.0), Eigen::Vector2d::Constant(5.0)};
  Controller c1(m1, wide, options, &none), c2(m2, wide, options, &none);
  Controller both(std::vector<const AutoregressiveModel*>{&m1, &m2}, wide, options, &none);
  for (Controller* c : {&c1, &c2, &both}) c->Reset(u0);
  // A member's p at a given u: a controller whose box is that single point, replaying the history.
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> history;
  auto p_at = [&](const AutoregressiveModel& m, const Eigen::VectorXd& s,
                  const Eigen::VectorXd& u) {
    Controller probe(m, Box{u, u}, options, &none);
    probe.Reset(u);
    for (const auto& [hs, hu] : history) probe.Commit(hs, hu);
    return probe.Decide(s, ControlReferences::None(layout)).p_pred;
  };
  Rng rng(5);
  int compared = 0;
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd s(2);
    s << rng.Normal(), rng.Normal();
    const ControlReferences refs = ControlReferences::None(layout);
    const ControlDecision e = both.Decide(s, refs);
    const Eigen::VectorXd u1 = c1.Decide(s, refs).u, u2 = c2.Decide(s, refs).u;
    if (t == 0) {
      EXPECT_EQ(e.u, Eigen::VectorXd(u0));
    } else if ((u1.array().abs() < 5.0).all() && (u2.array().abs() < 5.0).all()) {
      // Neither member's prediction was clamped, so the mean of theirs is the ensemble's start.
      EXPECT_LT((e.u - 0.5 * (u1 + u2)).norm(), 1e-12) << "step " << t;
      ++compared;
    }
    EXPECT_NEAR(e.p_pred, 0.5 * (p_at(m1, s, e.u) + p_at(m2, s, e.u)), 1e-12) << "step " << t;
    for (Controller* c : {&c1, &c2, &both}) c->Commit(s, e.u);
    history.emplace_back(s, e.u);
  }
  EXPECT_GT(compared, 3);
}

TEST(Controller, ANullOptimizerIsRefusedNoBpIsTheNoneSolver) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 3, 5);
  EXPECT_THROW(Controller(model, UnitBox(2), ControllerOptions{}, nullptr), std::invalid_argument);
  NoOptimizer none;
  Controller c(model, UnitBox(2), ControllerOptions{}, &none);
  c.Reset(Eigen::Vector2d(3.0, -0.5));  // outside the box: projected, then kept
  const ControlDecision d = c.Step(Eigen::Vector2d::Zero(), ControlReferences::None(layout));
  EXPECT_EQ(d.u, Eigen::Vector2d(1.0, -0.5));
  EXPECT_EQ(d.summary.solver, "none");
  EXPECT_EQ(d.summary.iterations, 0);
  EXPECT_EQ(d.summary.evaluations, 1);
}

TEST(Controller, AnEnsembleRejectsNoModelsANullModelAndMixedLayouts) {
  const Layout a = testing::MakeLayout(2, 0, 2), b = testing::MakeLayout(3, 0, 2);
  const AutoregressiveModel ma = testing::RandomModel(a, 3, 1), mb = testing::RandomModel(b, 3, 2);
  ControllerOptions options;
  NoOptimizer none;
  using Models = std::vector<const AutoregressiveModel*>;
  EXPECT_THROW(Controller(Models{}, UnitBox(2), options, &none), std::invalid_argument);
  EXPECT_THROW(Controller(Models{&ma, nullptr}, UnitBox(2), options, &none), std::invalid_argument);
  EXPECT_THROW(Controller(Models{&ma, &mb}, UnitBox(2), options, &none), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::core
