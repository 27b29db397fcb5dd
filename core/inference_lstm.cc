#include "core/inference_lstm.h"

#include <string>

namespace assistopt::core {

std::vector<InferenceKernel> InferenceLstm::AvailableKernels() {
  std::vector<InferenceKernel> out;
  for (InferenceKernel k :
       {InferenceKernel::kAvx512, InferenceKernel::kAvx2, InferenceKernel::kEigen})
    if (CpuHas(k)) out.push_back(k);
  return out;
}

InferenceLstm::InferenceLstm(const LstmWeights& weights, InferenceKernel kernel)
    : shape_(weights.shape()) {
  kernel_ = ResolveKernel(kernel, "InferenceLstm");
  const int h = shape_.hidden, in = shape_.input;
  rows_ = PaddedRows(4 * h);
  Eigen::MatrixXf wu(4 * h, in + h);
  wu << weights.W().cast<float>(), weights.U().cast<float>();
  bias_ = Eigen::VectorXf::Zero(rows_);
  bias_.head(4 * h) = weights.b().cast<float>();
  HalveSigmoidGateRows(h, wu);
  HalveSigmoidGateRows(h, bias_);
  wu_.Assign(wu, kernel_);
  const int out_rows = PaddedRows(shape_.output);
  head_.Assign(weights.V().cast<float>(), kernel_);
  head_bias_ = Eigen::VectorXf::Zero(out_rows);
  head_bias_.head(shape_.output) = weights.d().cast<float>();
  xh_.resize(in + h);
  a_.resize(rows_);
  c_.resize(h);
  h_.resize(h);
  y_.resize(out_rows);
  scratch_ = InitialState();
  xf_.resize(in);
  yf_.resize(shape_.output);
}

FloatLstmState InferenceLstm::InitialState() const {
  return {Eigen::VectorXf::Zero(shape_.hidden), Eigen::VectorXf::Zero(shape_.hidden)};
}

void InferenceLstm::Step(const FloatLstmState& in, const Eigen::VectorXf& x, FloatLstmState* out,
                         Eigen::VectorXf* y) const {
  const int h = shape_.hidden, n_in = shape_.input;
  xh_.head(n_in) = x;
  xh_.tail(h) = in.h;
  a_ = bias_;
  Product(kernel_, wu_, xh_.data(), a_.data());
  Tanh(kernel_, a_.data(), 4 * h);  // every gate in one pass
  const auto t = a_.head(4 * h).array();
  const auto i = 0.5f * (1.0f + t.segment(0, h));
  const auto f = 0.5f * (1.0f + t.segment(h, h));
  const auto g = t.segment(2 * h, h);
  const auto o = 0.5f * (1.0f + t.segment(3 * h, h));
  c_.array() = f * in.c.array() + i * g;
  h_ = c_;
  Tanh(kernel_, h_.data(), h);
  h_.array() *= o;
  out->c = c_;
  out->h = h_;
  if (y) {
    y_ = head_bias_;
    Product(kernel_, head_, h_.data(), y_.data());
    *y = y_.head(shape_.output);
  }
}

void InferenceLstm::Step(const LstmState& in, const Eigen::VectorXd& x, LstmState* out,
                         Eigen::VectorXd* y) const {
  scratch_.h = in.h.cast<float>();
  scratch_.c = in.c.cast<float>();
  xf_ = x.cast<float>();
  Step(scratch_, xf_, &scratch_, &yf_);
  out->h = scratch_.h.cast<double>();
  out->c = scratch_.c.cast<double>();
  if (y) *y = yf_.cast<double>();
}

}  // namespace assistopt::core
