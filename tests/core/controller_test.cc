#include "core/controller.h"

#include <gtest/gtest.h>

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

Box UnitBox(int n) { return {Eigen::VectorXd::Constant(n, -1.0), Eigen::VectorXd::Constant(n, 1.0)}; }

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
  options.optimize = false;
  Controller c(model, UnitBox(2), options, nullptr);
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
  options.optimize = false;
  options.abort_threshold = 0.8;
  Controller c(model, UnitBox(2), options, nullptr);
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
  options.optimize = false;
  Controller c(model, UnitBox(2), options, nullptr);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)), std::invalid_argument);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, NAN)), std::invalid_argument);
  EXPECT_THROW(c.Commit(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), 1.5), std::invalid_argument);
  EXPECT_THROW(c.Decide(Eigen::VectorXd::Zero(5), ControlReferences::None(layout)), std::invalid_argument);
  EXPECT_EQ(c.steps(), 0);
}

TEST(Controller, RejectsABoxOfTheWrongSizeAndAMissingOptimizer) {
  const Layout layout = testing::MakeLayout(2, 0, 2);
  const AutoregressiveModel model = testing::RandomModel(layout, 3, 6);
  EXPECT_THROW(Controller(model, UnitBox(3), ControllerOptions{}, nullptr), std::invalid_argument);
  EXPECT_THROW(Controller(model, UnitBox(2), ControllerOptions{}, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::core
