// The test problems carry their own answers: check their derivatives by finite
// differences and their claimed optima.
#include "solvers/testing/problems.h"

#include <gtest/gtest.h>

#include "tests/solvers/trained_model_problem.h"

namespace assistopt::solvers::testing {
namespace {

void ExpectGradientMatchesFiniteDifferences(const core::DifferentiableFunction& f,
                                            const Eigen::VectorXd& u) {
  const int n = f.NumParameters(), m = f.NumConstraints();
  Eigen::VectorXd g(n), jac(m * n), c(m), cp(m), cm(m);
  double cost = 0;
  ASSERT_TRUE(f.Evaluate(u.data(), &cost, g.data()));
  if (m > 0) {
    ASSERT_TRUE(f.EvaluateConstraints(u.data(), c.data(), jac.data()));
  }
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd up = u, um = u;
    up[i] += h;
    um[i] -= h;
    double fp = 0, fm = 0;
    f.Evaluate(up.data(), &fp, nullptr);
    f.Evaluate(um.data(), &fm, nullptr);
    const double fd = (fp - fm) / (2 * h);
    EXPECT_NEAR(g[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "df/du" << i;
    if (m > 0) {
      f.EvaluateConstraints(up.data(), cp.data(), nullptr);
      f.EvaluateConstraints(um.data(), cm.data(), nullptr);
      for (int j = 0; j < m; ++j) {
        EXPECT_NEAR(jac[j * n + i], (cp[j] - cm[j]) / (2 * h), 1e-7) << "dc" << j << "/du" << i;
      }
    }
  }
}

TEST(TestProblems, GradientsMatchFiniteDifferences) {
  for (const Problem& p : {BoundedQuadratic(), RosenbrockProblem(4), AssistanceConstraintProblem(),
                           ModelTrackingProblem(), TrainedModelProblem()}) {
    SCOPED_TRACE(p.name);
    Eigen::VectorXd u = p.start;
    for (int i = 0; i < u.size(); ++i) u[i] += 0.1 * std::sin(3.0 * i + 1.0);
    ExpectGradientMatchesFiniteDifferences(*p.function, u);
  }
}

TEST(TestProblems, RecurrentObjectiveGradientsMatchOverAHorizon) {
  RecurrentObjective::Config cfg;
  cfg.horizon = 3;
  cfg.with_constraint = true;
  const RecurrentObjective f(cfg);
  Eigen::VectorXd u(f.NumParameters());
  for (int i = 0; i < u.size(); ++i) u[i] = 0.4 * std::cos(0.7 * i);
  ExpectGradientMatchesFiniteDifferences(f, u);
}

TEST(TestProblems, ClaimedOptimaHold) {
  const Problem q = BoundedQuadratic();
  double cost = 0;
  q.function->Evaluate(q.optimum.data(), &cost, nullptr);
  EXPECT_DOUBLE_EQ(cost, q.optimal_cost);
  EXPECT_EQ((q.optimum.array() == 1.0 || q.optimum.array() == -1.0).count(), 3);  // on bounds

  const Problem c = AssistanceConstraintProblem();
  Eigen::VectorXd value(1), jac(4), g(4);
  c.function->EvaluateConstraints(c.optimum.data(), value.data(), jac.data());
  c.function->Evaluate(c.optimum.data(), &cost, g.data());
  EXPECT_NEAR(value[0], 0.0, 1e-12);  // active
  EXPECT_NEAR((g.normalized() + jac.normalized()).norm(), 0.0,
              1e-9);  // KKT: grad f = -lambda grad c
  Eigen::VectorXd free_opt(4);
  free_opt << 1.0, 0.5, -0.5, 1.0;
  c.function->EvaluateConstraints(free_opt.data(), value.data(), nullptr);
  EXPECT_GT(value[0], 0.0);  // the unconstrained optimum violates it

  const Problem m = ModelTrackingProblem();
  Eigen::VectorXd u_true(14);
  for (int i = 0; i < 14; ++i) u_true[i] = 0.6 * std::sin(1.7 * i + 0.3);
  m.function->Evaluate(u_true.data(), &cost, nullptr);
  EXPECT_NEAR(cost, 0.0, 1e-14);
}

}  // namespace
}  // namespace assistopt::solvers::testing
