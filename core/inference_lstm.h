// A float inference path for the LSTM step (issue 13): the same cell as core/lstm.h,
//
//   a = [W U] [x; h_prev] + b,  i, f, o = sigma(a_i, a_f, a_o),  g = tanh(a_g),
//   c = f * c_prev + i * g,     h = o * tanh(c),                 y = V h + d,
//
// with the weights copied once into float: W and U side by side as one (4H, padded to 16) x
// (I + H) column-major block, so a step is one matrix-vector product over [x; h] plus the
// head (padded likewise). Every gate goes through one tanh pass: sigma(z) = (1 + tanh(z/2))/2,
// the i, f, o rows being pre-scaled by 1/2; tanh(z) = 1 - 2 / (exp(2z) + 1) with 2z clamped
// to [-40, 40] (tanh is +-1 in float long before) and the reciprocal by rcp + one Newton step.
//
// Kernels (core/float_kernels.h, shared with the control objective's float pass), chosen at
// construction: AVX-512 (hand-written, compiled for that target only and used when the CPU
// has it: the project otherwise builds with -mno-avx512f, because GCC 12 warns inside Eigen's
// AVX-512 code), AVX2 + FMA (hand-written; the build's -march=native), or Eigen's float
// products (any other CPU). The product keeps one accumulator register per 8 or 16 rows of an
// 80-row block while the columns stream by. No allocation after construction; state in float.
//
// For inference only (rollouts, predictions, the model step of a controller that needs no
// gradient): the double path (lstm.h) is what the trainer and the control objective's
// derivatives use and check against finite differences. Agreement with the double step is
// tested for every kernel the machine has (tests/core/inference_lstm_test.cc): outputs
// within 2e-5 (relative) over 200 steps of a trained-scale model.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/float_kernels.h"
#include "core/lstm.h"

namespace assistopt::core {

struct FloatLstmState {
  Eigen::VectorXf h;
  Eigen::VectorXf c;
};

class InferenceLstm {
 public:
  // kAuto picks the fastest kernel this build and CPU have; asking for one they lack throws
  // std::invalid_argument naming it.
  explicit InferenceLstm(const LstmWeights& weights,
                         InferenceKernel kernel = InferenceKernel::kAuto);

  const LstmShape& shape() const { return shape_; }
  InferenceKernel kernel() const { return kernel_; }
  FloatLstmState InitialState() const;

  // One step from `in` (may alias `out`): `out` gets the new state, `y` the head's output.
  // Sizes must match the shape (unchecked in release builds: this is the hot path).
  void Step(const FloatLstmState& in, const Eigen::VectorXf& x, FloatLstmState* out,
            Eigen::VectorXf* y) const;

  // The same step from and to double (converts x, the state and y).
  void Step(const LstmState& in, const Eigen::VectorXd& x, LstmState* out,
            Eigen::VectorXd* y) const;

  // The kernels this build and CPU can run (kEigen always).
  static std::vector<InferenceKernel> AvailableKernels();

 private:
  LstmShape shape_;
  InferenceKernel kernel_ = InferenceKernel::kEigen;
  int rows_ = 0;          // 4H rounded up to a multiple of 16
  FloatPanel wu_;         // rows_ x (I + H): [W U], the sigmoid rows halved
  Eigen::VectorXf bias_;  // rows_, likewise
  FloatPanel head_;       // O (rounded up to 16) x H
  Eigen::VectorXf head_bias_;
  // Scratch (mutable: Step is logically const; one InferenceLstm per thread).
  mutable Eigen::VectorXf xh_, a_, c_, h_, y_;
  mutable FloatLstmState scratch_;
  mutable Eigen::VectorXf xf_, yf_;
};

}  // namespace assistopt::core
