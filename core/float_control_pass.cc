#include "core/float_control_pass.h"

namespace assistopt::core {

FloatControlPass::FloatControlPass(const LstmWeights& weights, const Layout& layout,
                                   InferenceKernel kernel)
    : kernel_(ResolveKernel(kernel, "FloatControlPass")),
      h_(weights.shape().hidden),
      s_dim_(layout.s_dim()),
      u_dim_(layout.u_dim()),
      out_(weights.shape().output) {
  const int rows = PaddedRows(4 * h_);
  const auto W = weights.W();
  const Range u = layout.u();
  Eigen::MatrixXf fixed(4 * h_, s_dim_ + 1 + h_);
  fixed << W.leftCols(s_dim_).cast<float>(), W.col(layout.p_index()).cast<float>(),
      weights.U().cast<float>();
  Eigen::MatrixXf w_u = W.middleCols(u.begin, u_dim_).cast<float>();
  bias_ = Eigen::VectorXf::Zero(rows);
  bias_.head(4 * h_) = weights.b().cast<float>();
  HalveSigmoidGateRows(h_, fixed);
  HalveSigmoidGateRows(h_, w_u);
  HalveSigmoidGateRows(h_, bias_);
  fixed_.Assign(fixed, kernel_);
  w_u_.Assign(w_u, kernel_);
  head_.Assign(weights.V().cast<float>(), kernel_);
  head_bias_ = Eigen::VectorXf::Zero(PaddedRows(out_));
  head_bias_.head(out_) = weights.d().cast<float>();
  head_t_.Assign(weights.V().transpose().cast<float>(), kernel_);
  w_u_t_.Assign(W.middleCols(u.begin, u_dim_).transpose().cast<float>(), kernel_);

  fixed_in_.setZero(s_dim_ + 1 + h_);
  a_fixed_ = bias_;
  c_prev_.setZero(h_);
  u_n_.setZero(u_dim_);
  gates_.setZero(rows);
  for (auto* v : {&cell_, &tanh_cell_, &hidden_}) v->setZero(h_);
  y_.setZero(PaddedRows(out_));
  dy_.setZero(out_);
  dh_.setZero(PaddedRows(h_));
  da_.setZero(4 * h_);
  du_.setZero(PaddedRows(u_dim_));
}

void FloatControlPass::Reset(const Eigen::VectorXd& s_n, double p_prev, const LstmState& state) {
  fixed_in_.head(s_dim_) = s_n.cast<float>();
  fixed_in_[s_dim_] = static_cast<float>(p_prev);
  fixed_in_.tail(h_) = state.h.cast<float>();
  a_fixed_ = bias_;
  Product(kernel_, fixed_, fixed_in_.data(), a_fixed_.data());
  c_prev_ = state.c.cast<float>();
}

void FloatControlPass::Forward(const double* u_n, Eigen::VectorXd* y) {
  for (int i = 0; i < u_dim_; ++i) u_n_[i] = static_cast<float>(u_n[i]);
  gates_ = a_fixed_;
  Product(kernel_, w_u_, u_n_.data(), gates_.data());
  Tanh(kernel_, gates_.data(), 4 * h_);  // every gate in one pass
  auto t = gates_.head(4 * h_).array();
  t.head(2 * h_) = 0.5f * (1.0f + t.head(2 * h_));  // i, f
  t.tail(h_) = 0.5f * (1.0f + t.tail(h_));          // o
  cell_.array() = t.segment(h_, h_) * c_prev_.array() + t.head(h_) * t.segment(2 * h_, h_);
  tanh_cell_ = cell_;
  Tanh(kernel_, tanh_cell_.data(), h_);
  hidden_.array() = t.tail(h_) * tanh_cell_.array();
  y_ = head_bias_;
  Product(kernel_, head_, hidden_.data(), y_.data());
  *y = y_.head(out_).cast<double>();
}

void FloatControlPass::Backward(const Eigen::VectorXd& dy, double* grad_u_n) {
  dy_ = dy.cast<float>();
  dh_.setZero();
  Product(kernel_, head_t_, dy_.data(), dh_.data());
  const auto t = gates_.head(4 * h_).array();
  const auto ig = t.head(h_), fg = t.segment(h_, h_), gg = t.segment(2 * h_, h_), og = t.tail(h_);
  const auto dh = dh_.head(h_).array();
  const auto tc = tanh_cell_.array();
  const auto dc = dh * og * (1.0f - tc * tc);
  da_.head(h_).array() = dc * gg * ig * (1.0f - ig);
  da_.segment(h_, h_).array() = dc * c_prev_.array() * fg * (1.0f - fg);
  da_.segment(2 * h_, h_).array() = dc * ig * (1.0f - gg * gg);
  da_.tail(h_).array() = dh * tc * og * (1.0f - og);
  du_.setZero();
  Product(kernel_, w_u_t_, da_.data(), du_.data());
  for (int i = 0; i < u_dim_; ++i) grad_u_n[i] = du_[i];
}

}  // namespace assistopt::core
