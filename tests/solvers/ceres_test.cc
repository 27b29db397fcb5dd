#include <gtest/gtest.h>

#include <limits>

#include "solvers/ceres/ceres_solver.h"
#include "solvers/testing/problems.h"
#include "tests/solvers/contract_checks.h"

namespace assistopt::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Counts the points it is evaluated at that lie outside [lower, upper].
class BoxWatcher final : public core::DifferentiableFunction {
 public:
  BoxWatcher(const core::DifferentiableFunction& f, core::Box box) : f_(f), box_(std::move(box)) {}
  int NumParameters() const override { return f_.NumParameters(); }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    if (!box_.Contains(Eigen::Map<const Eigen::VectorXd>(u, NumParameters()))) ++outside;
    return f_.Evaluate(u, cost, gradient);
  }
  mutable int outside = 0;

 private:
  const core::DifferentiableFunction& f_;
  core::Box box_;
};

TEST(CeresSolver, ReachesAnOptimumOnABoundThroughTheChangeOfVariables) {
  const testing::Problem p = testing::BoundedQuadratic();
  const BoxWatcher f(*p.function, p.box);
  Eigen::VectorXd u = p.start;
  const core::Budget budget{.max_iterations = 200};
  const core::Summary s = MakeCeres()->Minimize(f, p.box, budget, &u);
  testing::ExpectContract("ceres:lbfgs", f, p.box, budget, s, u);
  EXPECT_LT((u - p.optimum).lpNorm<Eigen::Infinity>(), 1e-5);
  EXPECT_EQ(f.outside, 0);  // every evaluated point lies inside the box
}

TEST(CeresSolver, LeavesABoundWhenStartedOnIt) {
  // The optimum is interior; the start is on u_max, where dT/dz = 0.
  const testing::Quadratic q(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Constant(2, 0.2));
  Eigen::VectorXd u = Eigen::VectorXd::Constant(2, 1.0);
  MakeCeres()->Minimize(q, testing::MakeBox(2, -1, 1), {.max_iterations = 100}, &u);
  EXPECT_LT((u - Eigen::VectorXd::Constant(2, 0.2)).norm(), 1e-6);
}

TEST(CeresSolver, HandlesOneSidedAndInfiniteBounds) {
  Eigen::VectorXd c(3);
  c << -2.0, 3.0, 0.7;
  const testing::Quadratic q(Eigen::VectorXd::Ones(3), c);
  core::Box box{Eigen::VectorXd(3), Eigen::VectorXd(3)};
  box.lower << 0.0, -kInf, -kInf;  // u0 >= 0: optimum on the bound
  box.upper << kInf, 1.0, kInf;    // u1 <= 1: optimum on the bound; u2 free
  const BoxWatcher f(q, box);
  Eigen::VectorXd u = Eigen::VectorXd::Constant(3, 0.5);
  const core::Summary s = MakeCeres()->Minimize(f, box, {.max_iterations = 200}, &u);
  Eigen::VectorXd expected(3);
  expected << 0.0, 1.0, 0.7;
  EXPECT_LT((u - expected).lpNorm<Eigen::Infinity>(), 1e-4) << s.message;
  EXPECT_EQ(f.outside, 0);
}

TEST(CeresSolver, KeepsFixedDimensionsFixed) {
  const testing::Quadratic q(Eigen::VectorXd::Ones(2), Eigen::VectorXd::Zero(2));
  core::Box box = testing::MakeBox(2, -1, 1);
  box.lower[1] = box.upper[1] = 0.5;
  Eigen::VectorXd u = Eigen::VectorXd::Constant(2, 0.5);
  MakeCeres()->Minimize(q, box, {.max_iterations = 100}, &u);
  EXPECT_EQ(u[1], 0.5);
  EXPECT_NEAR(u[0], 0.0, 1e-6);
}

TEST(CeresSolver, RejectsInvalidOptions) {
  CeresOptions o;
  std::string error;
  o.lbfgs_rank = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o = CeresOptions{};
  o.boundary_margin = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(MakeCeres(o), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::solvers
