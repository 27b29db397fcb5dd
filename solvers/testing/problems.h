// Test problems with known optima, shared by the solver harness
// (tests/solvers/) and the benchmarks (experiments/bench/solvers_bench.cc).
// Header-only so that both can use it; not installed.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/optimizer.h"

namespace assistopt::solvers::testing {

// A problem: the function, the box, a start and what is known of the optimum.
struct Problem {
  std::string name;
  std::shared_ptr<const core::DifferentiableFunction> function;
  core::Box box;
  Eigen::VectorXd start;
  Eigen::VectorXd optimum;    // u*, empty when it is not unique
  double optimal_cost = 0.0;  // f(u*)
};

inline Eigen::VectorXd Constant(int n, double v) { return Eigen::VectorXd::Constant(n, v); }

inline core::Box MakeBox(int n, double lo, double hi) { return {Constant(n, lo), Constant(n, hi)}; }

// f(u) = sum_i w_i (u_i - c_i)^2.
class Quadratic final : public core::DifferentiableFunction {
 public:
  Quadratic(Eigen::VectorXd weights, Eigen::VectorXd centre)
      : w_(std::move(weights)), c_(std::move(centre)) {}
  int NumParameters() const override { return static_cast<int>(c_.size()); }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    const Eigen::Map<const Eigen::VectorXd> x(u, c_.size());
    const Eigen::VectorXd d = x - c_;
    *cost = (w_.array() * d.array().square()).sum();
    if (gradient) Eigen::Map<Eigen::VectorXd>(gradient, c_.size()) = 2.0 * w_.cwiseProduct(d);
    return true;
  }

 private:
  Eigen::VectorXd w_, c_;
};

// Extended Rosenbrock: sum over pairs (u_2i, u_2i+1) of
// 100 (u_2i+1 - u_2i^2)^2 + (1 - u_2i)^2. n even; unique optimum at all ones, f* = 0.
class Rosenbrock final : public core::DifferentiableFunction {
 public:
  explicit Rosenbrock(int n) : n_(n) {
    if (n < 2 || n % 2) throw std::invalid_argument("Rosenbrock needs an even n >= 2");
  }
  int NumParameters() const override { return n_; }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    *cost = 0.0;
    for (int i = 0; i < n_; i += 2) {
      const double a = u[i], b = u[i + 1], r = b - a * a;
      *cost += 100.0 * r * r + (1.0 - a) * (1.0 - a);
      if (gradient) {
        gradient[i] = -400.0 * r * a - 2.0 * (1.0 - a);
        gradient[i + 1] = 200.0 * r;
      }
    }
    return true;
  }

 private:
  int n_;
};

// f(u) = |u - a|^2 with the "assistance rate" constraint
//   c(u) = sigmoid(w.u + b) - p_max <= 0,
// active at the optimum u* = a - t w, t = (w.a + b - logit(p_max)) / |w|^2 > 0.
class AssistanceConstrained final : public core::DifferentiableFunction {
 public:
  AssistanceConstrained(Eigen::VectorXd a, Eigen::VectorXd w, double b, double p_max)
      : a_(std::move(a)), w_(std::move(w)), b_(b), p_max_(p_max) {}
  int NumParameters() const override { return static_cast<int>(a_.size()); }
  int NumConstraints() const override { return 1; }
  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    const Eigen::Map<const Eigen::VectorXd> x(u, a_.size());
    *cost = (x - a_).squaredNorm();
    if (gradient) Eigen::Map<Eigen::VectorXd>(gradient, a_.size()) = 2.0 * (x - a_);
    return true;
  }
  bool EvaluateConstraints(const double* u, double* values, double* jacobian) const override {
    const Eigen::Map<const Eigen::VectorXd> x(u, a_.size());
    const double p = 1.0 / (1.0 + std::exp(-(w_.dot(x) + b_)));
    values[0] = p - p_max_;
    if (jacobian) Eigen::Map<Eigen::VectorXd>(jacobian, a_.size()) = p * (1.0 - p) * w_;
    return true;
  }
  Eigen::VectorXd Optimum() const {
    const double logit = std::log(p_max_ / (1.0 - p_max_));
    const double t = (w_.dot(a_) + b_ - logit) / w_.squaredNorm();
    return t > 0.0 ? Eigen::VectorXd(a_ - t * w_) : a_;
  }

 private:
  Eigen::VectorXd a_, w_;
  double b_, p_max_;
};

// A stand-in for core::ControlObjective over a small model of the paper's form,
// used until a trained AutoregressiveModel is available to the solver tests: a
// tanh recurrent cell over the 39-dim input x_k = (s_t [24], u_k [14], p_t [1])
// (s_t and p_t held at the current observation), H steps ahead,
//   h_k = tanh(A h_k-1 + B x_k + c),  (s_k, logit p_k) = V h_k + d,
//   L = 1/H sum_k [ beta_s |s_k - s_ref_k|^2 / 24 + beta_p BCE(p_k, 0) + beta_u |u_k - u_ref|^2 /
//   14 ],
// minimised over u = (u_1 .. u_H), 14 H parameters. With with_constraint the
// mean predicted assistance rate is a constraint: mean_k p_k - p_max <= 0.
class RecurrentObjective final : public core::DifferentiableFunction {
 public:
  static constexpr int kStateDim = 24, kControlDim = 14, kInputDim = 39;

  struct Config {
    int horizon = 1;
    int hidden = 32;
    double beta_s = 1.0, beta_p = 0.1, beta_u = 0.01;
    bool with_constraint = false;
    double p_max = 0.2;
    unsigned seed = 7;
  };

  explicit RecurrentObjective(const Config& config) : cfg_(config) {
    std::mt19937 rng(cfg_.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    auto fill = [&](Eigen::MatrixXd& m, int r, int c, double scale) {
      m.resize(r, c);
      for (int i = 0; i < r; ++i)
        for (int j = 0; j < c; ++j) m(i, j) = scale * normal(rng);
    };
    const int nh = cfg_.hidden;
    Eigen::MatrixXd tmp;
    fill(a_, nh, nh, 0.5 / std::sqrt(nh));
    fill(b_, nh, kInputDim, 1.5 / std::sqrt(kInputDim));
    fill(tmp, nh, 1, 0.1);
    c_ = tmp.col(0);
    fill(v_, kStateDim + 1, nh, 1.0 / std::sqrt(nh));
    fill(tmp, kStateDim + 1, 1, 0.1);
    d_ = tmp.col(0);
    fill(tmp, nh, 1, 0.3);
    h0_ = tmp.col(0);
    fill(tmp, kInputDim, 1, 0.5);
    x_fixed_ = tmp.col(0);
    s_ref_.assign(cfg_.horizon, Eigen::VectorXd::Zero(kStateDim));
    for (auto& r : s_ref_) {
      fill(tmp, kStateDim, 1, 0.3);
      r = tmp.col(0);
    }
    u_ref_ = Eigen::VectorXd::Zero(kControlDim);
  }

  // Sets the references to the model's own prediction at u_true, so that (with
  // beta_p = beta_u = 0) f(u_true) = 0 = min f.
  void TrackControls(const Eigen::VectorXd& u_true) {
    Forward(u_true.data());
    for (int k = 0; k < cfg_.horizon; ++k) s_ref_[k] = out_[k].head(kStateDim);
  }

  int NumParameters() const override { return kControlDim * cfg_.horizon; }
  int NumConstraints() const override { return cfg_.with_constraint ? 1 : 0; }

  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    Forward(u);
    const int H = cfg_.horizon;
    double total = 0.0;
    for (int k = 0; k < H; ++k) {
      const Eigen::VectorXd ds = out_[k].head(kStateDim) - s_ref_[k];
      const double z = out_[k][kStateDim];
      const double softplus = z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z));
      const Eigen::Map<const Eigen::VectorXd> uk(u + k * kControlDim, kControlDim);
      total += cfg_.beta_s * ds.squaredNorm() / kStateDim + cfg_.beta_p * softplus +
               cfg_.beta_u * (uk - u_ref_).squaredNorm() / kControlDim;
      if (gradient) {
        adj_[k].resize(kStateDim + 1);
        adj_[k].head(kStateDim) = 2.0 * cfg_.beta_s * ds / (kStateDim * H);
        adj_[k][kStateDim] = cfg_.beta_p * Sigmoid(z) / H;
      }
    }
    *cost = total / H;
    if (gradient) {
      Backward(gradient);
      for (int k = 0; k < H; ++k) {
        const Eigen::Map<const Eigen::VectorXd> uk(u + k * kControlDim, kControlDim);
        Eigen::Map<Eigen::VectorXd>(gradient + k * kControlDim, kControlDim) +=
            2.0 * cfg_.beta_u * (uk - u_ref_) / (kControlDim * H);
      }
    }
    return std::isfinite(*cost);
  }

  bool EvaluateConstraints(const double* u, double* values, double* jacobian) const override {
    if (!cfg_.with_constraint) return true;
    Forward(u);
    const int H = cfg_.horizon;
    double mean = 0.0;
    for (int k = 0; k < H; ++k) {
      const double p = Sigmoid(out_[k][kStateDim]);
      mean += p / H;
      adj_[k] = Eigen::VectorXd::Zero(kStateDim + 1);
      adj_[k][kStateDim] = p * (1.0 - p) / H;
    }
    values[0] = mean - cfg_.p_max;
    if (jacobian) Backward(jacobian);
    return true;
  }

 private:
  static double Sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

  void Forward(const double* u) const {
    const int H = cfg_.horizon;
    h_.resize(H + 1);
    out_.resize(H);
    adj_.resize(H);
    h_[0] = h0_;
    Eigen::VectorXd x = x_fixed_;
    for (int k = 0; k < H; ++k) {
      x.segment(kStateDim, kControlDim) =
          Eigen::Map<const Eigen::VectorXd>(u + k * kControlDim, kControlDim);
      h_[k + 1] = (a_ * h_[k] + b_ * x + c_).array().tanh().matrix();
      out_[k] = v_ * h_[k + 1] + d_;
    }
  }

  // Pulls the output adjoints adj_[k] = dL/d out_k back to dL/du into g.
  void Backward(double* g) const {
    const int H = cfg_.horizon;
    Eigen::VectorXd dh = Eigen::VectorXd::Zero(cfg_.hidden);
    for (int k = H - 1; k >= 0; --k) {
      dh += v_.transpose() * adj_[k];
      const Eigen::VectorXd delta = (1.0 - h_[k + 1].array().square()).matrix().cwiseProduct(dh);
      Eigen::Map<Eigen::VectorXd>(g + k * kControlDim, kControlDim) =
          b_.middleCols(kStateDim, kControlDim).transpose() * delta;
      dh = a_.transpose() * delta;
    }
  }

  Config cfg_;
  Eigen::MatrixXd a_, b_, v_;
  Eigen::VectorXd c_, d_, h0_, x_fixed_, u_ref_;
  std::vector<Eigen::VectorXd> s_ref_;
  mutable std::vector<Eigen::VectorXd> h_, out_, adj_;
};

// --- The harness problems -------------------------------------------------

// A separable quadratic in 5 dims whose optimum lies on bounds in 3 of them.
inline Problem BoundedQuadratic() {
  Eigen::VectorXd w(5), c(5);
  w << 1.0, 2.0, 0.5, 4.0, 1.5;
  c << 1.7, -0.3, -2.5, 0.4, 1.2;
  Problem p{"bounded_quadratic",      std::make_shared<Quadratic>(w, c), MakeBox(5, -1.0, 1.0),
            Eigen::VectorXd::Zero(5), c.cwiseMax(-1.0).cwiseMin(1.0),    0.0};
  p.optimal_cost = (w.array() * (p.optimum - c).array().square()).sum();
  return p;
}

inline Problem RosenbrockProblem(int n) {
  Eigen::VectorXd start(n);
  for (int i = 0; i < n; ++i) start[i] = i % 2 ? 1.0 : -1.2;
  return {"rosenbrock" + std::to_string(n),
          std::make_shared<Rosenbrock>(n),
          MakeBox(n, -2.0, 2.0),
          start,
          Constant(n, 1.0),
          0.0};
}

// p <= p_max active at the optimum (the unconstrained optimum a has p = 0.73).
inline Problem AssistanceConstraintProblem() {
  Eigen::VectorXd a(4), w(4);
  a << 1.0, 0.5, -0.5, 1.0;
  w << 1.0, 1.0, 0.0, -0.5;
  auto f = std::make_shared<AssistanceConstrained>(a, w, 0.0, 0.3);
  const Eigen::VectorXd opt = f->Optimum();
  return {"assistance_constraint",  f,   MakeBox(4, -3.0, 3.0),
          Eigen::VectorXd::Zero(4), opt, (opt - a).squaredNorm()};
}

// The stand-in model objective (H = 1, 14 controls) tracking its own prediction
// at a hidden u_true, so min f = 0.
inline Problem ModelTrackingProblem() {
  RecurrentObjective::Config cfg;
  cfg.beta_p = 0.0;
  cfg.beta_u = 0.0;
  auto f = std::make_shared<RecurrentObjective>(cfg);
  Eigen::VectorXd u_true(RecurrentObjective::kControlDim);
  for (int i = 0; i < u_true.size(); ++i) u_true[i] = 0.6 * std::sin(1.7 * i + 0.3);
  f->TrackControls(u_true);
  return {"model_tracking",
          f,
          MakeBox(RecurrentObjective::kControlDim, -1.0, 1.0),
          Eigen::VectorXd::Zero(RecurrentObjective::kControlDim),
          Eigen::VectorXd(),
          0.0};
}

}  // namespace assistopt::solvers::testing
