#include "solvers/cem/cem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "solvers/internal/guarded_problem.h"

namespace assistopt::solvers {

bool CemOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  // Upper bounds: far beyond any use, below what would only exhaust memory (a population of
  // 2e9 samples asked for ~30 GB) or make every sample the same bound of the box.
  if (population < 1 || population > 1000000) return fail("population must lie in [1, 1e6]");
  if (elites < 1 || elites > population) return fail("elites must be in [1, population]");
  if (iterations < 0) return fail("iterations must be >= 0 (0 = Budget::max_iterations)");
  if (!(initial_std > 0.0 && initial_std <= 1e6))
    return fail("initial_std must lie in (0, 1e6] (times the box's width where it is finite)");
  if (!(min_std >= 0.0) || !std::isfinite(min_std)) return fail("min_std must be >= 0");
  if (!(smoothing >= 0.0 && smoothing < 1.0)) return fail("smoothing must be in [0, 1)");
  return true;
}

namespace {

// Standard normal draws from mt19937_64 by Box-Muller, so that a seed gives the
// same numbers with every standard library (std::normal_distribution does not).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0.0;
    do {
      u1 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    } while (u1 <= 0.0);
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * 3.14159265358979323846 * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

class CrossEntropy final : public core::Optimizer {
 public:
  explicit CrossEntropy(const CemOptions& options) : options_(options) {
    std::string error;
    if (!options_.IsValid(&error)) throw std::invalid_argument("cem: " + error);
  }

  std::string Name() const override { return "cem"; }

  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget& budget, Eigen::VectorXd* u) override {
    internal::GuardedProblem guard("cem", f, box, budget, u,
                                   {.needs_gradient = false, .on_iteration = iteration_callback()});
    int generations = guard.IterationLimit();
    if (options_.iterations > 0) generations = std::min(generations, options_.iterations);

    const int n = guard.n();
    const int pop = options_.population;
    Eigen::VectorXd mean = guard.start();
    Eigen::VectorXd stddev(n);
    for (int i = 0; i < n; ++i) {
      const double width = box.upper[i] - box.lower[i];
      stddev[i] = std::isfinite(width) ? options_.initial_std * width : options_.initial_std;
    }
    Normal normal(options_.seed);
    Eigen::MatrixXd samples(n, pop);
    std::vector<double> costs(pop);
    std::vector<int> order(pop);
    Eigen::VectorXd elite_mean(n), elite_var(n);

    core::Termination termination = core::Termination::kIterationLimit;
    std::string message;
    int k = 0;
    for (; k < generations; ++k) {
      if (stddev.maxCoeff() < options_.min_std) {
        termination = core::Termination::kConverged;
        message = "sampling std below min_std";
        break;
      }
      int evaluated = 0;
      const int evaluations_before = guard.evaluations();
      for (int j = 0; j < pop; ++j) {
        auto x = samples.col(j);
        if (j == 0 && options_.include_mean) {
          x = mean;
        } else {
          for (int i = 0; i < n; ++i) x[i] = mean[i] + stddev[i] * normal();
        }
        box.Project(x);
        double cost = 0.0;
        costs[j] = guard.Evaluate(x.data(), &cost, nullptr)
                       ? cost
                       : std::numeric_limits<double>::infinity();
        if (guard.StopRequested()) break;
        evaluated = j + 1;
      }
      if (guard.StopRequested()) break;  // the guard names the reason
      // Every sample was the point just evaluated (the guard's cache answered them all): the
      // distribution has collapsed onto one point, typically a corner of the box, and no later
      // generation can sample anything else. Without this stop a huge initial_std ran forever,
      // since cached answers do not count against the evaluation budget.
      if (guard.evaluations() == evaluations_before) {
        termination = core::Termination::kConverged;
        message = "every sample of iteration " + std::to_string(k + 1) + " was the same point";
        break;
      }
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.begin() + evaluated,
                       [&](int a, int b) { return costs[a] < costs[b]; });
      if (!std::isfinite(costs[order[0]])) {
        termination = core::Termination::kNumericalFailure;
        message = "every sample of iteration " + std::to_string(k + 1) + " failed";
        break;
      }
      int ne = 0;
      elite_mean.setZero();
      for (int e = 0; e < options_.elites && e < evaluated; ++e) {
        if (!std::isfinite(costs[order[e]])) break;
        elite_mean += samples.col(order[e]);
        ++ne;
      }
      elite_mean /= ne;
      elite_var.setZero();
      for (int e = 0; e < ne; ++e) {
        elite_var += (samples.col(order[e]) - elite_mean).array().square().matrix();
      }
      elite_var /= ne;
      const double a = options_.smoothing;
      mean = a * mean + (1.0 - a) * elite_mean;
      stddev = a * stddev + (1.0 - a) * elite_var.cwiseSqrt();
      guard.SetIterations(k + 1);
    }
    if (termination == core::Termination::kIterationLimit) {
      message =
          std::to_string(guard.iterations()) + " iterations of " + std::to_string(pop) + " samples";
    }
    return guard.Finish(termination, message, u);
  }

 private:
  CemOptions options_;
};

}  // namespace

std::unique_ptr<core::Optimizer> MakeCem(const CemOptions& options) {
  return std::make_unique<CrossEntropy>(options);
}

}  // namespace assistopt::solvers
