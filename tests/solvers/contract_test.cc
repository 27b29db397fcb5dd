// Property tests of the solver contract over many random objectives, boxes,
// starts (inside, outside, NaN) and budgets, and objectives that fail: the
// returned u is inside the bounds every time and the Summary says what happened.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

#include "solvers/registry.h"
#include "solvers/testing/problems.h"
#include "tests/solvers/contract_checks.h"

namespace assistopt::solvers::testing {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Wraps a function and fails in one of several ways.
class Faulty final : public core::DifferentiableFunction {
 public:
  enum Mode { kFalseEverywhere, kFalseRegion, kNaNCost, kNaNGradient, kThrowAfter, kSlow };
  Faulty(const core::DifferentiableFunction& inner, Mode mode, int after = 0)
      : inner_(inner), mode_(mode), after_(after) {}
  int NumParameters() const override { return inner_.NumParameters(); }
  int NumConstraints() const override { return inner_.NumConstraints(); }
  bool EvaluateConstraints(const double* u, double* v, double* j) const override {
    return inner_.EvaluateConstraints(u, v, j);
  }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    ++calls_;
    switch (mode_) {
      case kFalseEverywhere:
        return false;
      case kFalseRegion:
        if (u[0] > 0.3) return false;
        break;
      case kNaNCost:
        if (u[0] > 0.3) {
          inner_.Evaluate(u, cost, gradient);
          *cost = kNaN;
          return true;
        }
        break;
      case kNaNGradient:
        if (u[0] > 0.3 && gradient) {
          inner_.Evaluate(u, cost, gradient);
          gradient[0] = kNaN;
          return true;
        }
        break;
      case kThrowAfter:
        if (calls_ > after_) throw std::runtime_error("model file went away");
        break;
      case kSlow:
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        break;
    }
    return inner_.Evaluate(u, cost, gradient);
  }
  int calls() const { return calls_; }

 private:
  const core::DifferentiableFunction& inner_;
  Mode mode_;
  int after_;
  mutable int calls_ = 0;
};

class SolverContract : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<core::Optimizer> Make() const { return MakeOptimizer(GetParam()); }
  // `none` (No BP) evaluates once and stops: budgets and mid-solve exceptions do not apply.
  bool Optimises() const {
    for (const auto& info : RegisteredSolvers())
      if (info.name == GetParam()) return info.optimises;
    return true;
  }
  // f = |u - c|^2 in 3 dims, optimum (1, -0.5, 0.25) inside [-2, 2]^3.
  static Quadratic Simple() {
    Eigen::VectorXd c(3);
    c << 1.0, -0.5, 0.25;
    return Quadratic(Eigen::VectorXd::Ones(3), c);
  }
};

TEST_P(SolverContract, StaysInsideBoundsOnRandomProblems) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto solver = Make();
  for (int trial = 0; trial < 40; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int n = 2 + trial % 5;
    Eigen::VectorXd w(n), c(n), lo(n), hi(n), u(n);
    for (int i = 0; i < n; ++i) {
      w[i] = 0.1 + 2.0 * std::abs(unit(rng));
      c[i] = 3.0 * unit(rng);
      lo[i] = unit(rng) - 0.5;
      hi[i] = lo[i] + 0.05 + 1.5 * std::abs(unit(rng));
      if (trial % 7 == 3 && i == 0) lo[i] = -kInf;  // one-sided boxes too
      if (trial % 7 == 5 && i == 1) hi[i] = kInf;
      u[i] = trial % 3 == 0 ? 10.0 * unit(rng) : unit(rng);  // often outside the box
    }
    if (trial % 11 == 4) u[0] = kNaN;
    const Quadratic f(w, c);
    const core::Box box{lo, hi};
    core::Budget budget;
    budget.max_iterations = trial % 4 == 0 ? 0 : 1 + trial % 9;
    budget.max_evaluations = trial % 4 == 1 ? 0 : 5 + 13 * (trial % 5);
    Eigen::VectorXd projected = u;
    box.Project(projected);
    double initial = 0.0;
    f.Evaluate(projected.data(), &initial, nullptr);
    const core::Summary s = solver->Minimize(f, box, budget, &u);
    ExpectContract(GetParam(), f, box, budget, s, u);
    EXPECT_DOUBLE_EQ(s.initial_cost, initial);
    EXPECT_TRUE(s.Succeeded());
    if (GetParam() != "nsgd") {  // nsgd returns its last iterate
      EXPECT_LE(s.final_cost, s.initial_cost);
    }
  }
}

TEST_P(SolverContract, ReportsAnObjectiveThatAlwaysFails) {
  const Quadratic inner = Simple();
  const Faulty f(inner, Faulty::kFalseEverywhere);
  const core::Box box = MakeBox(3, -2.0, 2.0);
  Eigen::VectorXd u = Constant(3, 5.0);
  const core::Summary s = Make()->Minimize(f, box, {.max_iterations = 10}, &u);
  EXPECT_EQ(s.termination, core::Termination::kNumericalFailure) << s.message;
  EXPECT_EQ(u, Constant(3, 2.0));  // the projected start
  EXPECT_TRUE(std::isnan(s.final_cost));
  EXPECT_TRUE(std::isnan(s.initial_cost));
  EXPECT_GE(s.evaluations, 1);
  EXPECT_LE(s.evaluations, 2000);
}

TEST_P(SolverContract, KeepsAFeasiblePointWhenTheObjectiveFailsInARegion) {
  const Quadratic inner = Simple();  // optimum u_0 = 1 lies in the failing region u_0 > 0.3
  bool uses_gradient = true;         // a derivative-free solver never sees a NaN gradient
  for (const auto& info : RegisteredSolvers()) {
    if (info.name == GetParam()) uses_gradient = info.uses_gradient;
  }
  for (const auto mode : {Faulty::kFalseRegion, Faulty::kNaNCost, Faulty::kNaNGradient}) {
    SCOPED_TRACE("mode " + std::to_string(mode));
    const Faulty f(inner, mode);
    const core::Box box = MakeBox(3, -2.0, 2.0);
    Eigen::VectorXd u = Constant(3, -1.0);
    const core::Budget budget{.max_iterations = 0, .max_evaluations = 500};
    const core::Summary s = Make()->Minimize(f, box, budget, &u);
    ExpectContract(GetParam(), f, box, budget, s, u);
    double cost = 0.0;
    Eigen::VectorXd g(3);
    EXPECT_TRUE(f.Evaluate(u.data(), &cost, uses_gradient ? g.data() : nullptr) &&
                std::isfinite(cost) && (!uses_gradient || g.allFinite()))
        << "returned a point where the objective fails: " << u.transpose();
    EXPECT_LE(s.final_cost, s.initial_cost);
  }
}

TEST_P(SolverContract, RethrowsAnObjectiveExceptionAfterStoppingTheBackend) {
  if (!Optimises()) GTEST_SKIP() << GetParam() << " evaluates once and stops";
  const Rosenbrock inner(4);  // no solver converges in 3 evaluations
  const Faulty f(inner, Faulty::kThrowAfter, 3);
  const core::Box box = MakeBox(4, -2.0, 2.0);
  Eigen::VectorXd u = Constant(4, -7.0);
  EXPECT_THROW(Make()->Minimize(f, box, {.max_iterations = 0, .max_evaluations = 1000}, &u),
               std::runtime_error);
  EXPECT_EQ(f.calls(), 4);  // no evaluation after the throw
  EXPECT_TRUE(u.allFinite());
  EXPECT_TRUE(box.Contains(u));
}

TEST_P(SolverContract, HonoursAnEvaluationBudget) {
  if (!Optimises()) GTEST_SKIP() << GetParam() << " evaluates once and stops";
  const Problem p = RosenbrockProblem(4);
  for (const int max_evaluations : {1, 3, 17}) {
    Eigen::VectorXd u = p.start;
    const core::Budget budget{.max_iterations = 0, .max_evaluations = max_evaluations};
    const core::Summary s = Make()->Minimize(*p.function, p.box, budget, &u);
    ExpectContract(GetParam(), *p.function, p.box, budget, s, u);
    EXPECT_EQ(s.termination, core::Termination::kEvaluationLimit) << s.message;
  }
}

TEST_P(SolverContract, HonoursAnIterationBudget) {
  if (!Optimises()) GTEST_SKIP() << GetParam() << " evaluates once and stops";
  const Problem p = RosenbrockProblem(4);
  Eigen::VectorXd u = p.start;
  const core::Budget budget{.max_iterations = 3};
  const core::Summary s = Make()->Minimize(*p.function, p.box, budget, &u);
  ExpectContract(GetParam(), *p.function, p.box, budget, s, u);
  EXPECT_EQ(s.termination, core::Termination::kIterationLimit) << s.message;
  EXPECT_EQ(s.iterations, 3);
}

TEST_P(SolverContract, HonoursAWallTimeBudget) {
  if (!Optimises()) GTEST_SKIP() << GetParam() << " evaluates once and stops";
  const Problem p = RosenbrockProblem(4);
  const Faulty slow(*p.function, Faulty::kSlow);  // 2 ms per evaluation
  Eigen::VectorXd u = p.start;
  const core::Budget budget{.max_iterations = 0, .max_seconds = 0.05};
  const core::Summary s = Make()->Minimize(slow, p.box, budget, &u);
  ExpectContract(GetParam(), slow, p.box, budget, s, u);
  EXPECT_EQ(s.termination, core::Termination::kTimeLimit) << s.message;
  EXPECT_LT(s.seconds,
            0.05 + 0.15);  // one evaluation past the limit, plus slack for a loaded machine
}

TEST_P(SolverContract, RejectsBrokenInputs) {
  const Quadratic f = Simple();
  auto solver = Make();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3), wrong = Eigen::VectorXd::Zero(2);
  const core::Box box = MakeBox(3, -1.0, 1.0);
  EXPECT_THROW(solver->Minimize(f, box, {}, nullptr), std::invalid_argument);
  EXPECT_THROW(solver->Minimize(f, box, {}, &wrong), std::invalid_argument);
  EXPECT_THROW(solver->Minimize(f, MakeBox(2, -1.0, 1.0), {}, &u), std::invalid_argument);
  EXPECT_THROW(solver->Minimize(f, MakeBox(3, 1.0, -1.0), {}, &u), std::invalid_argument);
  EXPECT_THROW(solver->Minimize(f, box, {.max_iterations = 0}, &u), std::invalid_argument);
}

TEST_P(SolverContract, TheIterationCallbackTracesEveryIterationWithoutChangingTheResult) {
  const Problem p = RosenbrockProblem(4);
  const core::Budget budget{.max_iterations = 6};
  Eigen::VectorXd plain_u = p.start, traced_u = p.start;
  const core::Summary plain = Make()->Minimize(*p.function, p.box, budget, &plain_u);
  auto traced_solver = Make();
  std::vector<core::IterationState> trace;
  std::vector<Eigen::VectorXd> points;
  traced_solver->SetIterationCallback([&](const core::IterationState& s) {
    trace.push_back(s);
    points.push_back(s.best_u ? *s.best_u : Eigen::VectorXd());
  });
  const core::Summary traced = traced_solver->Minimize(*p.function, p.box, budget, &traced_u);
  // Observation only: the same point and cost with and without the callback.
  EXPECT_EQ(traced_u, plain_u);
  EXPECT_EQ(traced.final_cost, plain.final_cost);
  EXPECT_EQ(traced.iterations, plain.iterations);
  if (!Optimises()) {
    EXPECT_TRUE(trace.empty());
    return;
  }
  ASSERT_FALSE(trace.empty()) << traced.iterations << " iterations, no callback";
  EXPECT_EQ(trace.back().iteration, traced.iterations);
  for (size_t i = 0; i < trace.size(); ++i) {
    SCOPED_TRACE("call " + std::to_string(i));
    if (i > 0) {
      EXPECT_GT(trace[i].iteration, trace[i - 1].iteration);
      EXPECT_LE(trace[i].best_cost, trace[i - 1].best_cost);  // unconstrained: the best so far
      EXPECT_GE(trace[i].evaluations, trace[i - 1].evaluations);
    }
    ASSERT_EQ(points[i].size(), 4);
    EXPECT_TRUE(p.box.Contains(points[i]));
  }
  EXPECT_GE(trace.back().best_cost, traced.final_cost);
}

TEST_P(SolverContract, AThrowingIterationCallbackIsRethrownAfterTheBackendStops) {
  if (!Optimises()) GTEST_SKIP() << GetParam() << " does not iterate";
  const Problem p = RosenbrockProblem(4);
  auto solver = Make();
  int calls = 0;
  solver->SetIterationCallback([&calls](const core::IterationState&) {
    if (++calls == 2) throw std::runtime_error("trace full");
  });
  Eigen::VectorXd u = p.start;
  EXPECT_THROW(solver->Minimize(*p.function, p.box, {.max_iterations = 50}, &u),
               std::runtime_error);
  EXPECT_EQ(calls, 2);  // stopped at the throw
  EXPECT_TRUE(u.allFinite());
  EXPECT_TRUE(p.box.Contains(u));
}

TEST_P(SolverContract, NameIsTheRegistryName) { EXPECT_EQ(Make()->Name(), GetParam()); }

TEST(NoneSolver, LeavesTheProjectedStartAndReportsItsCost) {
  Eigen::VectorXd c(3);
  c << 1.0, -0.5, 0.25;
  const Quadratic f(Eigen::VectorXd::Ones(3), c);
  auto none = MakeOptimizer("none");
  Eigen::VectorXd u = Eigen::Vector3d(5.0, std::nan(""), -0.5);
  const core::Summary s = none->Minimize(f, MakeBox(3, -2.0, 2.0), {}, &u);
  EXPECT_EQ(u, Eigen::Vector3d(2.0, 0.0, -0.5));  // clipped, NaN -> the box centre
  EXPECT_EQ(s.termination, core::Termination::kConverged);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_EQ(s.evaluations, 1);
  double cost = 0.0;
  f.Evaluate(u.data(), &cost, nullptr);
  EXPECT_EQ(s.initial_cost, cost);
  EXPECT_EQ(s.final_cost, cost);
  EXPECT_THROW(MakeOptimizer("none", {{"epsilon", "1"}}), std::invalid_argument);
}

std::string SafeName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(AllSolvers, SolverContract, ::testing::ValuesIn(RegisteredSolverNames()),
                         SafeName);

}  // namespace
}  // namespace assistopt::solvers::testing
