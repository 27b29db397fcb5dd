// The training loss (paper eq. 3-7):
//   L = alpha_s MSE(s_pred, s) + alpha_u MSE(u_pred, u) + alpha_p BCE(p_pred, p)
// over the valid steps x_2..x_T of a batch, in normalised units. MSE is the mean
// over valid steps and dimensions (PyTorch's MSELoss), BCE the mean over valid
// steps, computed from the p logit for numerical stability.
#pragma once

#include <Eigen/Core>
#include <string>
#include <type_traits>

#include "core/layout.h"

namespace assistopt::core {

struct LossWeights {
  double alpha_s = 1.0;  // paper alpha_s (value not given; 1 = equal weights)
  double alpha_u = 1.0;  // paper alpha_u
  double alpha_p = 1.0;  // paper alpha_p

  bool IsValid(std::string* error) const;
};

struct LossTerms {
  double s = 0.0;      // MSE(s)
  double u = 0.0;      // MSE(u)
  double p = 0.0;      // BCE(p)
  double total = 0.0;  // weighted sum
};

// `outputs` and `targets` are dim x N (outputs: normalised s, u and the p logit;
// targets: normalised s, u and the 0/1 label p); `mask` has N entries, 1 for a
// valid column and 0 for padding. Writes dL/d outputs into *d_outputs when non-null.
// The arithmetic is double either way: float outputs are read as doubles and the
// gradient rounded to float once, as a float pass's outputs cast to double and the double
// gradient cast back would be (the same bits, without the two copies).
template <typename Scalar>
LossTerms TrainingLoss(
    const Layout& layout, const LossWeights& weights,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& outputs,
    const Eigen::MatrixXd& targets, const Eigen::VectorXd& mask,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>* d_outputs);

// log(1 + exp(z)) without overflow.
inline double Softplus(double z) {
  return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z));
}

}  // namespace assistopt::core
