// The dense linear solver behind MA27's interface (solvers/internal/dense_ma27.h): what
// Ipopt's Ma27TSolverInterface reads from it, checked against Eigen on random symmetric
// indefinite matrices, and Ipopt's answers with it against its answers with MUMPS.
#include "solvers/internal/dense_ma27.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "solvers/ipopt/ipopt_solver.h"
#include "solvers/testing/problems.h"
#include "tests/solvers/trained_model_problem.h"

namespace assistopt::solvers::internal {
namespace {

// A symmetric matrix as Ipopt hands it over: 1-based triplets of the lower triangle, with
// the diagonal split into two duplicate entries (MA27 sums duplicates).
struct Triplets {
  int n = 0;
  std::vector<int> irn, icn;
  std::vector<double> values;
};

Triplets ToTriplets(const Eigen::MatrixXd& m) {
  Triplets t;
  t.n = static_cast<int>(m.rows());
  for (int j = 0; j < t.n; ++j) {
    for (int i = j; i < t.n; ++i) {
      if (i == j) {
        for (double half : {0.25 * m(i, j), 0.75 * m(i, j)}) {
          t.irn.push_back(i + 1);
          t.icn.push_back(j + 1);
          t.values.push_back(half);
        }
      } else if (m(i, j) != 0.0) {
        // Alternate the triangle the entry is given in: either is MA27's input.
        const bool upper = (i + j) % 2 == 0;
        t.irn.push_back(upper ? j + 1 : i + 1);
        t.icn.push_back(upper ? i + 1 : j + 1);
        t.values.push_back(m(i, j));
      }
    }
  }
  return t;
}

// Analysis, factorization and the solve of m x = b, the way Ma27TSolverInterface calls them.
struct Result {
  int analysis_flag = 0, factor_flag = 0, negative = -1;
  Eigen::VectorXd x;
};

Result Solve(const Triplets& t, const Eigen::VectorXd& b) {
  int icntl[30];
  double cntl[5];
  assistopt_dense_ma27id(icntl, cntl);
  int n = t.n, nz = static_cast<int>(t.values.size()), info[20], nsteps = 0, iflag = 0;
  int liw = 2 * (2 * nz + 3 * n + 1);
  std::vector<int> iw(liw), ikeep(3 * n), iw1(2 * n);
  double ops = 0;
  assistopt_dense_ma27ad(&n, &nz, t.irn.data(), t.icn.data(), iw.data(), &liw, ikeep.data(),
                         iw1.data(), &nsteps, &iflag, icntl, cntl, info, &ops);
  Result r;
  r.analysis_flag = info[0];
  if (info[0] != 0) return r;
  liw = 5 * info[5];
  int la = std::max(nz, 5 * info[4]);
  iw.assign(liw, 0);
  std::vector<double> a(la);
  std::copy(t.values.begin(), t.values.end(), a.begin());
  int maxfrt = 0;
  assistopt_dense_ma27bd(&n, &nz, t.irn.data(), t.icn.data(), a.data(), &la, iw.data(), &liw,
                         ikeep.data(), &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
  r.factor_flag = info[0];
  r.negative = info[14];
  if (info[0] != 0) return r;
  r.x = b;
  std::vector<double> w(maxfrt);
  std::vector<int> iw2(nsteps);
  assistopt_dense_ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, r.x.data(),
                         iw2.data(), &nsteps, icntl, cntl);
  return r;
}

// A KKT-like saddle-point matrix [H J^T; J -delta I]: indefinite, with 2x2 pivots likely.
Eigen::MatrixXd SaddlePoint(int n, int m, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd h(n, n), j(m, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) h(r, c) = normal(*rng);
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < n; ++c) j(r, c) = normal(*rng);
  h = 0.5 * (h + h.transpose()).eval();
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n + m, n + m);
  k.topLeftCorner(n, n) = h;
  k.bottomLeftCorner(m, n) = j;
  k.topRightCorner(n, m) = j.transpose();
  k.bottomRightCorner(m, m) = -1e-3 * Eigen::MatrixXd::Identity(m, m);
  return k;
}

TEST(DenseMa27, SolvesIndefiniteSystemsAndCountsTheirNegativeEigenvalues) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 17, m = trial % 4;
    const Eigen::MatrixXd k = SaddlePoint(n, m, &rng);
    Eigen::VectorXd b(n + m);
    for (int i = 0; i < b.size(); ++i) b[i] = normal(rng);
    const Result r = Solve(ToTriplets(k), b);
    ASSERT_EQ(r.analysis_flag, 0);
    ASSERT_EQ(r.factor_flag, 0) << "trial " << trial;
    const Eigen::VectorXd exact = k.fullPivLu().solve(b);
    EXPECT_LE((r.x - exact).norm(), 1e-8 * (1.0 + exact.norm())) << "trial " << trial;
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k).eigenvalues();
    EXPECT_EQ(r.negative, (eig.array() < 0.0).count()) << "trial " << trial;
  }
}

TEST(DenseMa27, ReportsASingularMatrixAndShortWorkspacesAsMa27Does) {
  Eigen::MatrixXd singular = Eigen::MatrixXd::Zero(3, 3);
  singular(0, 0) = 1.0;
  singular(1, 1) = 2.0;  // row and column 3 empty
  EXPECT_EQ(Solve(ToTriplets(singular), Eigen::VectorXd::Ones(3)).factor_flag, 3);

  const Triplets t = ToTriplets(Eigen::MatrixXd::Identity(4, 4));
  int n = t.n, nz = static_cast<int>(t.values.size()), info[20], nsteps = 0, maxfrt = 0;
  int icntl[30];
  double cntl[5];
  assistopt_dense_ma27id(icntl, cntl);
  std::vector<int> iw(100), ikeep(12), iw1(8);
  std::vector<double> a(100);
  int la = nz + 4;  // short of the 4 x 4 factor
  int liw = 100;
  assistopt_dense_ma27bd(&n, &nz, t.irn.data(), t.icn.data(), a.data(), &la, iw.data(), &liw,
                         ikeep.data(), &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
  EXPECT_EQ(info[0], -4);
  EXPECT_EQ(info[1], nz + 16 + 4);
  la = 100;
  liw = 3;
  assistopt_dense_ma27bd(&n, &nz, t.irn.data(), t.icn.data(), a.data(), &la, iw.data(), &liw,
                         ikeep.data(), &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
  EXPECT_EQ(info[0], -3);
  EXPECT_EQ(info[1], 4 + 2);
}

TEST(DenseMa27, RefusesIndicesOutOfRangeAndAnOrderAboveItsLimit) {
  Triplets t = ToTriplets(Eigen::MatrixXd::Identity(3, 3));
  t.irn[1] = 4;
  EXPECT_EQ(Solve(t, Eigen::VectorXd::Ones(3)).analysis_flag, 1);
  t = ToTriplets(Eigen::MatrixXd::Identity(3, 3));
  t.n = kDenseMa27MaxOrder + 1;
  EXPECT_EQ(Solve(t, Eigen::VectorXd::Ones(3)).analysis_flag, -1);
}

// Ipopt through the dense solver finds what it finds through MUMPS (same iterates up to
// rounding), on the constrained test problem and on the trained model's p constraint.
TEST(DenseMa27, IpoptGivesTheSameAnswersWithItAsWithMumps) {
  IpoptOptions dense, mumps;
  mumps.linear_solver = "mumps";
  const testing::Problem p = testing::AssistanceConstraintProblem();
  Eigen::VectorXd u_dense = p.start, u_mumps = p.start;
  const core::Summary sd =
      MakeIpopt(dense)->Minimize(*p.function, p.box, {.max_iterations = 100}, &u_dense);
  const core::Summary sm =
      MakeIpopt(mumps)->Minimize(*p.function, p.box, {.max_iterations = 100}, &u_mumps);
  EXPECT_EQ(sd.termination, core::Termination::kConverged) << sd.message;
  EXPECT_EQ(sd.iterations, sm.iterations);
  EXPECT_LE((u_dense - u_mumps).norm(), 1e-10);
  EXPECT_LT((u_dense - p.optimum).norm(), 1e-5);

  const auto model = testing::MakeTrainedModelObjective(true, 0.3);
  const core::Box box = testing::MakeBox(2, -1, 1);
  u_dense = Eigen::VectorXd::Zero(2);
  u_mumps = u_dense;
  const core::Summary md =
      MakeIpopt(dense)->Minimize(*model.objective, box, {.max_iterations = 200}, &u_dense);
  const core::Summary mm =
      MakeIpopt(mumps)->Minimize(*model.objective, box, {.max_iterations = 200}, &u_mumps);
  EXPECT_EQ(md.termination, mm.termination) << md.message << " / " << mm.message;
  EXPECT_EQ(md.iterations, mm.iterations);
  EXPECT_LE((u_dense - u_mumps).norm(), 1e-8);
}

}  // namespace
}  // namespace assistopt::solvers::internal
