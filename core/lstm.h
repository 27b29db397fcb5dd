// A one-layer LSTM with a linear output head (paper section 2.4, Hochreiter 1997):
//
//   a_t = W x_t + U h_{t-1} + b                       (4H gates, order i, f, g, o)
//   i = sigma(a_i), f = sigma(a_f), g = tanh(a_g), o = sigma(a_o)
//   c_t = f * c_{t-1} + i * g,   h_t = o * tanh(c_t)
//   y_t = V h_t + d                                   (the prediction of x_{t+1})
//
// The weights live in one flat vector (for Adam, files and checksums); a
// workspace holds activations and backprop caches and is reused across calls so
// that the hot loop does not allocate. Gradients are analytic (BPTT), for the
// weights and for the inputs.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>
#include <vector>

namespace assistopt::core {

class Rng;

struct LstmShape {
  int input = 0;
  int hidden = 0;
  int output = 0;

  bool operator==(const LstmShape&) const = default;
  // Number of scalars in the flat weight vector.
  Eigen::Index NumWeights() const;
};

// Views into the flat weight vector (column-major blocks, in this order).
// Scalar is double everywhere except inside the trainer, which may run in float.
template <typename Scalar>
class BasicLstmWeights {
 public:
  using FlatVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Map<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>;
  using ConstMatrix = Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>;
  using Vector = Eigen::Map<FlatVector>;
  using ConstVector = Eigen::Map<const FlatVector>;

  BasicLstmWeights() = default;
  explicit BasicLstmWeights(const LstmShape& shape);

  // PyTorch's default initialisation: every weight and bias uniform in
  // [-1/sqrt(H), 1/sqrt(H)] (the head likewise with its fan-in H).
  void InitializeUniform(Rng& rng);

  const LstmShape& shape() const { return shape_; }
  FlatVector& flat() { return flat_; }
  const FlatVector& flat() const { return flat_; }

  ConstMatrix W() const { return {flat_.data() + w_, 4 * shape_.hidden, shape_.input}; }
  ConstMatrix U() const { return {flat_.data() + u_, 4 * shape_.hidden, shape_.hidden}; }
  ConstVector b() const { return {flat_.data() + b_, 4 * shape_.hidden}; }
  ConstMatrix V() const { return {flat_.data() + v_, shape_.output, shape_.hidden}; }
  ConstVector d() const { return {flat_.data() + d_, shape_.output}; }

  // The same blocks inside any flat vector of this shape (e.g. a gradient).
  Matrix W(FlatVector& f) const { return {f.data() + w_, 4 * shape_.hidden, shape_.input}; }
  Matrix U(FlatVector& f) const { return {f.data() + u_, 4 * shape_.hidden, shape_.hidden}; }
  Vector b(FlatVector& f) const { return {f.data() + b_, 4 * shape_.hidden}; }
  Matrix V(FlatVector& f) const { return {f.data() + v_, shape_.output, shape_.hidden}; }
  Vector d(FlatVector& f) const { return {f.data() + d_, shape_.output}; }

 private:
  LstmShape shape_;
  FlatVector flat_;
  Eigen::Index w_ = 0, u_ = 0, b_ = 0, v_ = 0, d_ = 0;
};

using LstmWeights = BasicLstmWeights<double>;

struct LstmState {
  Eigen::VectorXd h;
  Eigen::VectorXd c;

  static LstmState Zero(int hidden) {
    return {Eigen::VectorXd::Zero(hidden), Eigen::VectorXd::Zero(hidden)};
  }
};

// Activations of a batch of B sequences over T steps. Column t*B + b of every
// matrix is sequence b at step t. Sized on first use, reused afterwards.
template <typename Scalar>
struct BasicLstmBatchWorkspace {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  int steps = 0;
  int batch = 0;
  Mat gates;      // 4H x TB, after the nonlinearities
  Mat cell;       // H x TB
  Mat tanh_cell;  // H x TB
  Mat hidden;     // H x TB
  Mat output;     // O x TB (y_t)
  // Backward caches.
  Mat d_hidden;      // H x TB
  Mat d_gates;       // 4H x TB, w.r.t. the pre-activations
  Mat d_h_next;      // H x B
  Mat d_c_next;      // H x B
  Mat d_c;           // H x B
  Mat d_h;           // H x B
  Mat v_transposed;  // V^T (H x O), for the kernel that computes V^T dY
  // In float, the products go through core/training_kernels.h where it runs (AVX-512: the
  // same sums in the same order, so the same bits); false keeps Eigen's (for the tests).
  bool order_kernels = true;
  // In float, the element-wise part of each step fused and through the vector tanh
  // (core/training_fast_math.h): faster, other bits than Eigen's activations, so opt-in
  // (Precision::kFloatFast).
  bool fast_math = false;

  void Resize(const LstmShape& shape, int steps, int batch);
};

using LstmBatchWorkspace = BasicLstmBatchWorkspace<double>;

// Forward over a batch: `inputs` is input x TB (column t*B + b), states start
// at zero. Results are left in `ws` (ws.output is the prediction).
template <typename Scalar>
void LstmForward(const BasicLstmWeights<Scalar>& weights,
                 const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs, int steps,
                 int batch, BasicLstmBatchWorkspace<Scalar>* ws);

// Backward of a loss whose gradient w.r.t. ws->output is `d_output` (O x TB),
// after LstmForward on the same inputs. Accumulates into *d_weights (flat, same
// shape as weights.flat(); zero it first) and, when non-null, writes the
// gradient w.r.t. the inputs into *d_inputs (input x TB).
template <typename Scalar>
void LstmBackward(
    const BasicLstmWeights<Scalar>& weights,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& d_output,
    BasicLstmBatchWorkspace<Scalar>* ws,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>* d_weights,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>* d_inputs);

// The two passes above cut at their time steps: LstmForward is Begin (the input products of
// every step), Step for t = 0 .. T-1, End (the head); LstmBackward is Begin (the head's
// gradients), Step for t = T-1 .. 0, End (the weight gradients). Each phase does exactly what
// the whole pass does at that point (the same bits), so independent models can be stepped in
// lockstep, time step by time step (BatchTrainer::StepLockstep, core/trainer.h).
template <typename Scalar>
void LstmForwardBegin(const BasicLstmWeights<Scalar>& weights,
                      const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs,
                      int steps, int batch, BasicLstmBatchWorkspace<Scalar>* ws);
template <typename Scalar>
void LstmForwardStep(const BasicLstmWeights<Scalar>& weights, int t,
                     BasicLstmBatchWorkspace<Scalar>* ws);
template <typename Scalar>
void LstmForwardEnd(const BasicLstmWeights<Scalar>& weights, BasicLstmBatchWorkspace<Scalar>* ws);
template <typename Scalar>
void LstmBackwardBegin(const BasicLstmWeights<Scalar>& weights,
                       const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& d_output,
                       BasicLstmBatchWorkspace<Scalar>* ws,
                       std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>* d_weights);
template <typename Scalar>
void LstmBackwardStep(const BasicLstmWeights<Scalar>& weights, int t,
                      BasicLstmBatchWorkspace<Scalar>* ws);
template <typename Scalar>
void LstmBackwardEnd(
    const BasicLstmWeights<Scalar>& weights,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& inputs,
    BasicLstmBatchWorkspace<Scalar>* ws,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>* d_weights,
    std::type_identity_t<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>* d_inputs);

// One step from a stored state: state_out = cell(state_in, x), y = head(h_out).
// Allocation-free when the outputs already have the right sizes.
void LstmStep(const LstmWeights& weights, const Eigen::VectorXd& x, const LstmState& state_in,
              LstmState* state_out, Eigen::VectorXd* y);

inline double Sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

// tanh(x) = 1 - 2 / (exp(2x) + 1), as an Eigen expression. Eigen 3.4 vectorises
// exp but not tanh for doubles; this form is 5x faster (measured: 0.41 vs 2.0 us
// for 156 values) and agrees with std::tanh to 4e-16.
template <typename Derived>
auto FastTanh(const Eigen::ArrayBase<Derived>& x) {
  using S = typename Derived::Scalar;
  return S(1) - S(2) / ((S(2) * x).exp() + S(1));
}

}  // namespace assistopt::core
