// The control objective's one-step forward and backward pass in float (issue 13's control
// step; ControlObjectiveOptions::float_pass). Between two evaluations at one time step only
// the control changes, so Reset folds everything else into the gate pre-activations once,
//
//   a_fixed = b + W_s s_t + w_p p_{t-1} + U h_{t-1},
//
// and an evaluation is a = a_fixed + W_u u, the gates, the cell, the head y = V h + d forward,
// and dL/du = W_u^T da from dL/dy backward (dh = V^T dy). Every product runs through the
// float kernels (core/float_kernels.h) on matrices stored once in their layout: [W_s w_p U],
// W_u and the head as in InferenceLstm (the sigmoid rows halved, so one tanh pass serves
// every gate), V^T and W_u^T (not halved) for the backward pass. All in normalised units;
// the caller converts. No allocation after construction.
#pragma once

#include <Eigen/Core>

#include "core/float_kernels.h"
#include "core/layout.h"
#include "core/lstm.h"

namespace assistopt::core {

class FloatControlPass {
 public:
  // The weights' input is the layout's x = (s, u, p), normalised.
  FloatControlPass(const LstmWeights& weights, const Layout& layout,
                   InferenceKernel kernel = InferenceKernel::kAuto);

  // The time step: normalised state s_n (s_dim), the previous assistance rate, the LSTM
  // state after the history.
  void Reset(const Eigen::VectorXd& s_n, double p_prev, const LstmState& state);
  // y = the model's normalised output (dim) at the normalised control u_n (u_dim).
  void Forward(const double* u_n, Eigen::VectorXd* y);
  // d loss / d u_n (u_dim) from d loss / d y (dim) at the last Forward's point.
  void Backward(const Eigen::VectorXd& dy, double* grad_u_n);

  InferenceKernel kernel() const { return kernel_; }

 private:
  InferenceKernel kernel_ = InferenceKernel::kEigen;
  int h_ = 0, s_dim_ = 0, u_dim_ = 0, out_ = 0;
  FloatPanel fixed_;   // rows_ x (s_dim + 1 + H): [W_s w_p U], sigmoid rows halved
  FloatPanel w_u_;     // rows_ x u_dim, likewise
  FloatPanel head_;    // O (padded) x H: V
  FloatPanel head_t_;  // H (padded) x O: V^T
  FloatPanel w_u_t_;   // u_dim (padded) x 4H: W_u^T, not halved
  Eigen::VectorXf bias_, head_bias_;
  // Set by Reset.
  Eigen::VectorXf fixed_in_, a_fixed_, c_prev_;
  // Forward's caches: the activated gates (i, f, g, o), the cell, tanh(cell), hidden, y.
  Eigen::VectorXf u_n_, gates_, cell_, tanh_cell_, hidden_, y_;
  // Backward's.
  Eigen::VectorXf dy_, dh_, da_, du_;
};

}  // namespace assistopt::core
