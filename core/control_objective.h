// The control objective (paper eq. 8-12) as a function of the control input.
//
// At time t the model has consumed x_1..x_{t-1} (its LSTM state is kept, so an
// evaluation never re-runs the history). The decision variable is the control
// u_t that enters the model with the current state s_t and the previous
// assistance rate p_{t-1}; the model predicts x_{t+1} = (s, u, p)_pred and
//
//   L_s = MSE(s_pred[mask], s_ref)        L_u = MSE(u_pred[mask], u_ref)
//   L_p = BCE(p_pred, p_ref)  (p_ref = 0: "need no help")
//   L   = beta_s L_s + beta_u L_u + beta_p L_p                       (eq. 12)
//
// in normalised units. The delta window (eq. 9-11) averages each term over the
// current prediction and the delta previous ones, delta = min(3, tau - 1); the
// previous predictions are constants here (they do not depend on u_t), so the
// window shifts the value and scales the gradient of every term by the same
// 1 / (delta + 1).
//
// Horizon H >= 1 (not in the paper): the decision variable is u_t..u_{t+H-1};
// the model's own predictions of s and p are fed back as the next inputs and
// the per-step terms are summed into each MSE/BCE mean. H = 1 is the paper.
//
// Optionally the assistance rate becomes a hard constraint p_pred,k - p_max <= 0
// (one per horizon step) for solvers that take constraints.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <string>

#include "core/float_control_pass.h"
#include "core/lstm.h"
#include "core/model.h"
#include "core/optimizer.h"

namespace assistopt::core {

struct ControlReferences {
  Eigen::VectorXd s;  // s_const^ref, physical units (s_dim); used where s_mask is true
  Eigen::Matrix<bool, Eigen::Dynamic, 1> s_mask;  // s_robot^ref is "not set" in the paper
  Eigen::VectorXd u;                              // u_const^ref, physical units (u_dim)
  Eigen::Matrix<bool, Eigen::Dynamic, 1> u_mask;
  double p = 0.0;  // p_const^ref (paper: 0)

  // References with nothing set (all masks false), p_ref = 0.
  static ControlReferences None(const Layout& layout);
  bool IsValid(const Layout& layout, std::string* error) const;
};

struct ControlObjectiveOptions {
  double beta_s = 1.0;        // paper beta_s (value not given)
  double beta_u = 1.0;        // paper beta_u
  double beta_p = 1.0;        // paper beta_p
  int horizon = 1;            // H: controls optimised through the model's rollout (paper: 1)
  bool delta_window = true;   // average with the previous predictions (eq. 9-11)
  int max_delta = 3;          // paper: delta = 3 once tau >= 4
  bool p_constraint = false;  // expose p_pred - p_max <= 0 as constraints
  double p_max = 0.5;         // bound of the hard assistance constraint
  // Arithmetic of the per-evaluation forward and backward pass (issue 13's control step).
  // true (horizon 1 only): the pass runs in float through the float kernels
  // (core/float_control_pass.h); the loss and the gradient are returned in double. It agrees
  // with the double pass to ~1e-6 relative (tested against finite differences and the double
  // path) but not bit for bit, so the toy tables use the double pass (the default).
  bool float_pass = false;
  // The double pass's cell step through core/control_kernels.h where the CPU has AVX-512: the
  // same bits as Eigen's code (tested), faster. Off only to compare the two.
  bool exact_kernels = true;

  bool IsValid(std::string* error) const;
};

// The previous predictions (normalised outputs, p as logit) that the delta
// window averages with; kept by the Controller.
using PredictionWindow = std::deque<Eigen::VectorXd>;

class ControlObjective final : public DifferentiableFunction {
 public:
  // The model must outlive the objective. Throws on invalid options.
  ControlObjective(const AutoregressiveModel& model, ControlObjectiveOptions options);

  // Prepares the evaluation at time t: `state` after x_1..x_{t-1}, the current
  // state `s` (physical), the previous assistance rate `p_prev`, the references
  // and the window of previous predictions (at most max_delta are used).
  void Reset(const LstmState& state, const Eigen::VectorXd& s, double p_prev,
             const ControlReferences& refs, const PredictionWindow& window = {});

  int NumParameters() const override { return options_.horizon * u_dim_; }
  bool Evaluate(const double* u, double* cost, double* gradient) const override;
  int NumConstraints() const override { return options_.p_constraint ? options_.horizon : 0; }
  bool EvaluateConstraints(const double* u, double* values, double* jacobian) const override;

  // The first prediction x_{t+1} at the last evaluated u: physical units, p in (0, 1).
  Eigen::VectorXd LastPrediction() const { return model_.FromOutput(y_[0]); }
  // The same, normalised (what goes into the PredictionWindow).
  const Eigen::VectorXd& LastOutput() const { return y_[0]; }
  // Predicted p at each horizon step at the last evaluated u.
  Eigen::VectorXd LastAssistance() const;

  const ControlObjectiveOptions& options() const { return options_; }

 private:
  // Forward through the horizon from the physical controls `u`; fills the caches.
  void Forward(const double* u) const;
  // Backward of the loss whose gradient w.r.t. the outputs y_k is given by
  // dy_ (set by the caller); writes d/du (physical) into `gradient`.
  void Backward(double* gradient) const;

  const AutoregressiveModel& model_;
  ControlObjectiveOptions options_;
  int h_ = 0, u_dim_ = 0, s_dim_ = 0, p_index_ = 0;
  Range u_range_;

  // Input weights split by what they multiply: W_s (state), W_u (control), w_p.
  Eigen::MatrixXd w_s_, w_u_;
  Eigen::VectorXd w_p_;
  Eigen::VectorXd u_scale_, u_offset_;

  // Set by Reset.
  Eigen::VectorXd a_fixed_;  // W_s s_t + w_p p_prev + U h_{t-1} + b
  LstmState state_;
  Eigen::VectorXd s_ref_n_, u_ref_n_;
  std::vector<int> s_idx_, u_idx_;
  double p_ref_ = 0.0;
  double past_s_ = 0.0, past_u_ = 0.0, past_p_ = 0.0;  // window sums of the previous predictions
  int n_past_ = 0;

  // The float pass (options_.float_pass, horizon 1), null otherwise; its caches change in
  // the const Evaluate, as the double pass's mutable ones below.
  std::unique_ptr<FloatControlPass> float_pass_;

  // Per horizon step caches.
  mutable std::vector<Eigen::VectorXd> gates_, cell_, tanh_cell_, hidden_, y_, dy_;
  mutable Eigen::VectorXd da_, dh_, dc_, dh_next_, dc_next_, u_n_;
  mutable Eigen::VectorXd forward_u_;  // the point the caches above belong to
  mutable bool forward_valid_ = false;
};

}  // namespace assistopt::core
