// Shared helpers for the core tests: small random models and synthetic data.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "core/episode.h"
#include "core/layout.h"
#include "core/model.h"
#include "core/random.h"

namespace assistopt::core::testing {

// A layout with the given group sizes and generated names.
inline Layout MakeLayout(int s_robot, int s_obj, int u) {
  std::vector<std::string> a, b, c;
  for (int i = 0; i < s_robot; ++i) a.push_back("r" + std::to_string(i));
  for (int i = 0; i < s_obj; ++i) b.push_back("o" + std::to_string(i));
  for (int i = 0; i < u; ++i) c.push_back("u" + std::to_string(i));
  return Layout(a, b, c);
}

// A random model whose normaliser is not the identity (so that scaling is tested too).
inline AutoregressiveModel RandomModel(const Layout& layout, int hidden, uint64_t seed) {
  Rng rng(seed);
  Eigen::VectorXd offset(layout.dim()), scale(layout.dim());
  for (int i = 0; i < layout.dim(); ++i) {
    offset[i] = rng.Uniform(-1, 1);
    scale[i] = rng.Uniform(0.5, 2.0);
  }
  offset[layout.p_index()] = 0.0;
  scale[layout.p_index()] = 1.0;
  AutoregressiveModel model(layout, Normalizer(offset, scale), hidden, seed + 1);
  // Larger weights than the default make the derivative checks non-trivial.
  model.mutable_weights().flat() *= 2.0;
  return model;
}

// Central-difference derivative of f at x along coordinate i.
template <typename F>
double CentralDifference(F&& f, Eigen::VectorXd x, Eigen::Index i, double h) {
  const double x0 = x[i];
  x[i] = x0 + h;
  const double fp = f(x);
  x[i] = x0 - h;
  const double fm = f(x);
  return (fp - fm) / (2.0 * h);
}

// Relative error scaled so that tiny derivatives are compared absolutely.
inline double RelativeError(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

// A system with known dynamics and a known assistance rule:
//   position s_{t+1} = s_t + dt u_t, heading turns by a fixed rate,
//   u_t = speed (cos th_t, sin th_t), p_t = 1 exactly when s_t.x > 1.
inline Dataset SyntheticDataset(int episodes, int steps, uint64_t seed) {
  Dataset data{Layout({"x", "y"}, {}, {"ux", "uy"}), {}};
  Rng rng(seed);
  for (int e = 0; e < episodes; ++e) {
    Episode ep;
    ep.task = "synthetic";
    ep.seed = static_cast<long long>(e);
    ep.x.resize(steps, 5);
    double x = rng.Uniform(-1, 1), y = rng.Uniform(-1, 1), th = rng.Uniform(0, 2 * M_PI);
    const double rate = rng.Uniform(0.1, 0.3);
    for (int t = 0; t < steps; ++t) {
      const double ux = std::cos(th), uy = std::sin(th);
      ep.x.row(t) << x, y, ux, uy, x > 1.0 ? 1.0 : 0.0;
      x += 0.2 * ux;
      y += 0.2 * uy;
      th += rate;
    }
    data.episodes.push_back(ep);
  }
  return data;
}

}  // namespace assistopt::core::testing
