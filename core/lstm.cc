#include "core/lstm.h"

#include <cmath>

#include "core/random.h"
#include "core/training_fast_math.h"
#include "core/training_kernels.h"

namespace assistopt::core {

Eigen::Index LstmShape::NumWeights() const {
  // 64-bit: hidden 2^29 overflowed the int product (issue 15 D7). The loader bounds the
  // sizes before it asks, so this cannot overflow Eigen::Index.
  const Eigen::Index h4 = 4 * static_cast<Eigen::Index>(hidden);
  return h4 * input + h4 * hidden + h4 + static_cast<Eigen::Index>(output) * hidden + output;
}

template <typename Scalar>
BasicLstmWeights<Scalar>::BasicLstmWeights(const LstmShape& shape)
    : shape_(shape), flat_(FlatVector::Zero(shape.NumWeights())) {
  const Eigen::Index h4 = 4 * shape.hidden;
  w_ = 0;
  u_ = w_ + h4 * shape.input;
  b_ = u_ + h4 * shape.hidden;
  v_ = b_ + h4;
  d_ = v_ + static_cast<Eigen::Index>(shape.output) * shape.hidden;
}

template <typename Scalar>
void BasicLstmWeights<Scalar>::InitializeUniform(Rng& rng) {
  const double k = 1.0 / std::sqrt(static_cast<double>(shape_.hidden));
  for (Eigen::Index i = 0; i < flat_.size(); ++i)
    flat_[i] = static_cast<Scalar>(rng.Uniform(-k, k));
}

template <typename Scalar>
void BasicLstmBatchWorkspace<Scalar>::Resize(const LstmShape& shape, int t, int b) {
  const Eigen::Index tb = static_cast<Eigen::Index>(t) * b;
  steps = t;
  batch = b;
  const int h = shape.hidden;
  if (gates.rows() != 4 * h || gates.cols() != tb) {
    gates.resize(4 * h, tb);
    cell.resize(h, tb);
    tanh_cell.resize(h, tb);
    hidden.resize(h, tb);
    output.resize(shape.output, tb);
    d_hidden.resize(h, tb);
    d_gates.resize(4 * h, tb);
  }
  if (d_h_next.rows() != h || d_h_next.cols() != b) {
    d_h_next.resize(h, b);
    d_c_next.resize(h, b);
    d_c.resize(h, b);
    d_h.resize(h, b);
  }
}

namespace {

// Applies the gate nonlinearities in place: pre-activations in, activations out.
template <typename Block>
void ActivateGates(int h, Block&& a) {
  using S = typename std::decay_t<Block>::Scalar;
  a.topRows(2 * h) = (S(1) + (-a.topRows(2 * h).array()).exp()).inverse().matrix();  // i, f
  a.middleRows(2 * h, h) = FastTanh(a.middleRows(2 * h, h).array()).matrix();        // g
  a.bottomRows(h) = (S(1) + (-a.bottomRows(h).array()).exp()).inverse().matrix();    // o
}

// The element-wise part of the backward at step t (columns t B .. t B + B - 1): d_h, d_c, the
// gradient w.r.t. the four pre-activations and d_c_next (for the step before; untouched at
// t = 0, where the forget rows are 0).
template <typename Scalar>
void CellBackwardEigen(int h, int t, int batch, BasicLstmBatchWorkspace<Scalar>* ws) {
  const Scalar one(1);
  const Eigen::Index col = static_cast<Eigen::Index>(t) * batch;
  const auto a = ws->gates.middleCols(col, batch);
  const auto i = a.topRows(h).array();
  const auto f = a.middleRows(h, h).array();
  const auto g = a.middleRows(2 * h, h).array();
  const auto o = a.bottomRows(h).array();
  const auto tc = ws->tanh_cell.middleCols(col, batch).array();
  auto da = ws->d_gates.middleCols(col, batch);
  ws->d_h.array() = ws->d_hidden.middleCols(col, batch).array() + ws->d_h_next.array();
  const auto dh = ws->d_h.array();
  ws->d_c.array() = dh * o * (one - tc.square()) + ws->d_c_next.array();
  da.bottomRows(h).array() = dh * tc * o * (one - o);
  da.topRows(h).array() = ws->d_c.array() * g * i * (one - i);
  da.middleRows(2 * h, h).array() = ws->d_c.array() * i * (one - g.square());
  if (t > 0) {
    const auto c_prev = ws->cell.middleCols(col - batch, batch).array();
    da.middleRows(h, h).array() = ws->d_c.array() * c_prev * f * (one - f);
    ws->d_c_next.array() = ws->d_c.array() * f;
  } else {
    da.middleRows(h, h).setZero();  // c_0 = 0: the forget gate has no effect at t = 0
  }
}

// True when the float passes may use the order-preserving kernels (training_kernels.h).
template <typename Scalar>
bool UseOrderKernels(const BasicLstmBatchWorkspace<Scalar>& ws) {
  return std::is_same_v<Scalar, float> && ws.order_kernels && training_kernels::Available();
}

}  // namespace

template <typename Scalar>
void LstmForwardBegin(const BasicLstmWeights<Scalar>& weights,
                      const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs,
                      int steps, int batch, BasicLstmBatchWorkspace<Scalar>* ws) {
  const LstmShape& s = weights.shape();
  ws->Resize(s, steps, batch);
  const int h = s.hidden;
  const bool kernels = UseOrderKernels(*ws);
  const Eigen::Index tb = static_cast<Eigen::Index>(steps) * batch;
  // The input projection of every step at once: one large product.
  bool done = false;
  if constexpr (std::is_same_v<Scalar, float>) {
    done = kernels && training_kernels::GemmAdd(4 * h, static_cast<int>(tb), s.input,
                                                weights.W().data(), 4 * h, inputs.data(), 1,
                                                inputs.rows(), ws->gates.data(), 4 * h, true);
  }
  if (!done) ws->gates.noalias() = weights.W() * inputs;
  ws->gates.colwise() += weights.b();
}

template <typename Scalar>
void LstmForwardStep(const BasicLstmWeights<Scalar>& weights, int t,
                     BasicLstmBatchWorkspace<Scalar>* ws) {
  const int h = weights.shape().hidden;
  const int batch = ws->batch;
  const bool kernels = UseOrderKernels(*ws);
  const auto U = weights.U();
  const Eigen::Index col = static_cast<Eigen::Index>(t) * batch;
  auto a = ws->gates.middleCols(col, batch);
  // A few columns per step: matrix-vector products avoid GEMM's packing of U at
  // every step (13% of a training step, measured with perf); the kernel does the
  // batch's products in one pass over U.
  if (t > 0) {
    bool done = false;
    if constexpr (std::is_same_v<Scalar, float>) {
      done = kernels && training_kernels::GemvAdd(4 * h, h, U.data(), 4 * h,
                                                  ws->hidden.col(col - batch).data(), h, batch,
                                                  a.data(), 4 * h);
    }
    if (!done) {
      for (int b = 0; b < batch; ++b) a.col(b).noalias() += U * ws->hidden.col(col - batch + b);
    }
  }
  if constexpr (std::is_same_v<Scalar, float>) {
    if (ws->fast_math) {
      training_fast_math::CellForward(
          h, batch, a.data(), t > 0 ? ws->cell.col(col - batch).data() : nullptr,
          ws->cell.col(col).data(), ws->tanh_cell.col(col).data(), ws->hidden.col(col).data());
      return;
    }
  }
  bool activated = false;
  if constexpr (std::is_same_v<Scalar, float>) {
    activated = kernels && training_kernels::ActivateGates(h, batch, a.data());
  }
  if (!activated) ActivateGates(h, a);
  if constexpr (std::is_same_v<Scalar, float>) {
    if (activated &&
        training_kernels::CellForward(
            h, batch, a.data(), t > 0 ? ws->cell.col(col - batch).data() : nullptr,
            ws->cell.col(col).data(), ws->tanh_cell.col(col).data(), ws->hidden.col(col).data())) {
      return;
    }
  }
  auto c = ws->cell.middleCols(col, batch);
  if (t > 0) {
    c.array() = a.middleRows(h, h).array() * ws->cell.middleCols(col - batch, batch).array() +
                a.topRows(h).array() * a.middleRows(2 * h, h).array();
  } else {
    c.array() = a.topRows(h).array() * a.middleRows(2 * h, h).array();
  }
  ws->tanh_cell.middleCols(col, batch).array() = FastTanh(c.array());
  ws->hidden.middleCols(col, batch).array() =
      a.bottomRows(h).array() * ws->tanh_cell.middleCols(col, batch).array();
}

template <typename Scalar>
void LstmForwardEnd(const BasicLstmWeights<Scalar>& weights, BasicLstmBatchWorkspace<Scalar>* ws) {
  const LstmShape& s = weights.shape();
  const int h = s.hidden;
  const Eigen::Index tb = static_cast<Eigen::Index>(ws->steps) * ws->batch;
  bool done = false;
  if constexpr (std::is_same_v<Scalar, float>) {
    done =
        UseOrderKernels(*ws) &&
        training_kernels::GemmAdd(s.output, static_cast<int>(tb), h, weights.V().data(), s.output,
                                  ws->hidden.data(), 1, h, ws->output.data(), s.output, true);
  }
  if (!done) ws->output.noalias() = weights.V() * ws->hidden;
  ws->output.colwise() += weights.d();
}

template <typename Scalar>
void LstmForward(const BasicLstmWeights<Scalar>& weights,
                 const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs, int steps,
                 int batch, BasicLstmBatchWorkspace<Scalar>* ws) {
  LstmForwardBegin(weights, inputs, steps, batch, ws);
  for (int t = 0; t < steps; ++t) LstmForwardStep(weights, t, ws);
  LstmForwardEnd(weights, ws);
}

template <typename Scalar>
void LstmBackwardBegin(const BasicLstmWeights<Scalar>& weights,
                       const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& d_output,
                       BasicLstmBatchWorkspace<Scalar>* ws,
                       std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>* d_weights) {
  const LstmShape& s = weights.shape();
  const int h = s.hidden;
  const Eigen::Index tb = static_cast<Eigen::Index>(ws->steps) * ws->batch;
  // Head: y = V h + d.
  bool done_v = false, done_h = false;
  if constexpr (std::is_same_v<Scalar, float>) {
    if (UseOrderKernels(*ws)) {
      done_v = training_kernels::GemmAdd(s.output, h, static_cast<int>(tb), d_output.data(),
                                         s.output, ws->hidden.data(), h, 1,
                                         weights.V(*d_weights).data(), s.output, false);
      ws->v_transposed = weights.V().transpose();  // the kernel's A is column-major
      done_h =
          training_kernels::GemmAdd(h, static_cast<int>(tb), s.output, ws->v_transposed.data(), h,
                                    d_output.data(), 1, s.output, ws->d_hidden.data(), h, true);
    }
  }
  if (!done_v) weights.V(*d_weights).noalias() += d_output * ws->hidden.transpose();
  weights.d(*d_weights) += d_output.rowwise().sum();
  if (!done_h) ws->d_hidden.noalias() = weights.V().transpose() * d_output;
  ws->d_h_next.setZero();
  ws->d_c_next.setZero();
}

template <typename Scalar>
void LstmBackwardStep(const BasicLstmWeights<Scalar>& weights, int t,
                      BasicLstmBatchWorkspace<Scalar>* ws) {
  const int h = weights.shape().hidden;
  const int batch = ws->batch;
  const bool kernels = UseOrderKernels(*ws);
  const auto U = weights.U();
  const Eigen::Index col = static_cast<Eigen::Index>(t) * batch;
  auto da = ws->d_gates.middleCols(col, batch);
  bool fused = false;
  if constexpr (std::is_same_v<Scalar, float>) {
    if (ws->fast_math) {
      training_fast_math::CellBackward(
          h, batch, ws->gates.col(col).data(), t > 0 ? ws->cell.col(col - batch).data() : nullptr,
          ws->tanh_cell.col(col).data(), ws->d_hidden.col(col).data(), ws->d_h_next.data(),
          ws->d_h.data(), ws->d_c_next.data(), da.data());
      fused = true;
    }
  }
  if constexpr (std::is_same_v<Scalar, float>) {
    fused = fused || (kernels && training_kernels::CellBackward(
                                     h, batch, ws->gates.col(col).data(),
                                     t > 0 ? ws->cell.col(col - batch).data() : nullptr,
                                     ws->tanh_cell.col(col).data(), ws->d_hidden.col(col).data(),
                                     ws->d_h_next.data(), ws->d_h.data(), ws->d_c.data(),
                                     ws->d_c_next.data(), da.data()));
  }
  if (!fused) CellBackwardEigen(h, t, batch, ws);
  if (t > 0) {
    bool done = false;
    if constexpr (std::is_same_v<Scalar, float>) {
      done = kernels && training_kernels::GemvTransposed(4 * h, h, U.data(), 4 * h, da.data(),
                                                         4 * h, batch, ws->d_h_next.data(), h);
    }
    if (!done) {
      for (int b = 0; b < batch; ++b) ws->d_h_next.col(b).noalias() = U.transpose() * da.col(b);
    }
  }
}

template <typename Scalar>
void LstmBackwardEnd(
    const BasicLstmWeights<Scalar>& weights,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs,
    BasicLstmBatchWorkspace<Scalar>* ws,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>* d_weights,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>* d_inputs) {
  const LstmShape& s = weights.shape();
  const int h = s.hidden;
  const int steps = ws->steps, batch = ws->batch;
  const Eigen::Index tb = static_cast<Eigen::Index>(steps) * batch;
  // The weight gradients over every step at once (GEMMs over T B columns).
  bool done_w = false, done_u = steps <= 1;
  if constexpr (std::is_same_v<Scalar, float>) {
    if (UseOrderKernels(*ws)) {
      done_w = training_kernels::GemmAdd(4 * h, s.input, static_cast<int>(tb), ws->d_gates.data(),
                                         4 * h, inputs.data(), inputs.rows(), 1,
                                         weights.W(*d_weights).data(), 4 * h, false);
      done_u = done_u ||
               training_kernels::GemmAdd(4 * h, h, static_cast<int>(tb - batch),
                                         ws->d_gates.col(batch).data(), 4 * h, ws->hidden.data(), h,
                                         1, weights.U(*d_weights).data(), 4 * h, false);
    }
  }
  if (!done_w) weights.W(*d_weights).noalias() += ws->d_gates * inputs.transpose();
  if (!done_u) {
    weights.U(*d_weights).noalias() +=
        ws->d_gates.rightCols(tb - batch) * ws->hidden.leftCols(tb - batch).transpose();
  }
  weights.b(*d_weights) += ws->d_gates.rowwise().sum();
  if (d_inputs) d_inputs->noalias() = weights.W().transpose() * ws->d_gates;
}

template <typename Scalar>
void LstmBackward(
    const BasicLstmWeights<Scalar>& weights,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& d_output,
    BasicLstmBatchWorkspace<Scalar>* ws,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>* d_weights,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>* d_inputs) {
  LstmBackwardBegin(weights, d_output, ws, d_weights);
  for (int t = ws->steps - 1; t >= 0; --t) LstmBackwardStep(weights, t, ws);
  LstmBackwardEnd(weights, inputs, ws, d_weights, d_inputs);
}

void LstmStep(const LstmWeights& weights, const Eigen::VectorXd& x, const LstmState& in,
              LstmState* out, Eigen::VectorXd* y) {
  const int h = weights.shape().hidden;
  // Per-thread scratch: no allocation once warm.
  thread_local Eigen::VectorXd a;
  a = weights.b();
  a.noalias() += weights.W() * x;
  a.noalias() += weights.U() * in.h;
  ActivateGates(h, a);
  out->c.resize(h);
  out->h.resize(h);
  out->c.array() =
      a.segment(h, h).array() * in.c.array() + a.head(h).array() * a.segment(2 * h, h).array();
  out->h.array() = a.tail(h).array() * FastTanh(out->c.array());
  if (y) {
    *y = weights.d();
    y->noalias() += weights.V() * out->h;
  }
}

// The two precisions the project uses.
template class BasicLstmWeights<double>;
template class BasicLstmWeights<float>;
template struct BasicLstmBatchWorkspace<double>;
template struct BasicLstmBatchWorkspace<float>;
template void LstmForward<double>(const BasicLstmWeights<double>&, const Eigen::MatrixXd&, int, int,
                                  BasicLstmBatchWorkspace<double>*);
template void LstmForward<float>(const BasicLstmWeights<float>&, const Eigen::MatrixXf&, int, int,
                                 BasicLstmBatchWorkspace<float>*);
template void LstmBackward<double>(const BasicLstmWeights<double>&, const Eigen::MatrixXd&,
                                   const Eigen::MatrixXd&, BasicLstmBatchWorkspace<double>*,
                                   Eigen::VectorXd*, Eigen::MatrixXd*);
template void LstmBackward<float>(const BasicLstmWeights<float>&, const Eigen::MatrixXf&,
                                  const Eigen::MatrixXf&, BasicLstmBatchWorkspace<float>*,
                                  Eigen::VectorXf*, Eigen::MatrixXf*);

template void LstmForwardBegin<double>(const BasicLstmWeights<double>&, const Eigen::MatrixXd&, int,
                                       int, BasicLstmBatchWorkspace<double>*);
template void LstmForwardStep<double>(const BasicLstmWeights<double>&, int,
                                      BasicLstmBatchWorkspace<double>*);
template void LstmForwardEnd<double>(const BasicLstmWeights<double>&,
                                     BasicLstmBatchWorkspace<double>*);
template void LstmBackwardBegin<double>(const BasicLstmWeights<double>&, const Eigen::MatrixXd&,
                                        BasicLstmBatchWorkspace<double>*, Eigen::VectorXd*);
template void LstmBackwardStep<double>(const BasicLstmWeights<double>&, int,
                                       BasicLstmBatchWorkspace<double>*);
template void LstmBackwardEnd<double>(const BasicLstmWeights<double>&, const Eigen::MatrixXd&,
                                      BasicLstmBatchWorkspace<double>*, Eigen::VectorXd*,
                                      Eigen::MatrixXd*);
template void LstmForwardBegin<float>(const BasicLstmWeights<float>&, const Eigen::MatrixXf&, int,
                                      int, BasicLstmBatchWorkspace<float>*);
template void LstmForwardStep<float>(const BasicLstmWeights<float>&, int,
                                     BasicLstmBatchWorkspace<float>*);
template void LstmForwardEnd<float>(const BasicLstmWeights<float>&,
                                    BasicLstmBatchWorkspace<float>*);
template void LstmBackwardBegin<float>(const BasicLstmWeights<float>&, const Eigen::MatrixXf&,
                                       BasicLstmBatchWorkspace<float>*, Eigen::VectorXf*);
template void LstmBackwardStep<float>(const BasicLstmWeights<float>&, int,
                                      BasicLstmBatchWorkspace<float>*);
template void LstmBackwardEnd<float>(const BasicLstmWeights<float>&, const Eigen::MatrixXf&,
                                     BasicLstmBatchWorkspace<float>*, Eigen::VectorXf*,
                                     Eigen::MatrixXf*);

}  // namespace assistopt::core
