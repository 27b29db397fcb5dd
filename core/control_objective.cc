#include "core/control_objective.h"

#include <cmath>
#include <stdexcept>

#include "core/control_kernels.h"
#include "core/message.h"
#include "core/training_loss.h"

namespace assistopt::core {

ControlReferences ControlReferences::None(const Layout& layout) {
  ControlReferences r;
  r.s = Eigen::VectorXd::Zero(layout.s_dim());
  r.s_mask = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(layout.s_dim(), false);
  r.u = Eigen::VectorXd::Zero(layout.u_dim());
  r.u_mask = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(layout.u_dim(), false);
  r.p = 0.0;
  return r;
}

bool ControlReferences::IsValid(const Layout& layout, std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "control references: " + why;
    return false;
  };
  if (s.size() != layout.s_dim() || s_mask.size() != layout.s_dim()) {
    return fail("s_ref and s_mask need " + std::to_string(layout.s_dim()) + " entries, got " +
                std::to_string(s.size()) + " and " + std::to_string(s_mask.size()));
  }
  if (u.size() != layout.u_dim() || u_mask.size() != layout.u_dim()) {
    return fail("u_ref and u_mask need " + std::to_string(layout.u_dim()) + " entries, got " +
                std::to_string(u.size()) + " and " + std::to_string(u_mask.size()));
  }
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (s_mask[i] && !std::isfinite(s[i]))
      return fail("s_ref[" + std::to_string(i) + "] is not finite");
  }
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (u_mask[i] && !std::isfinite(u[i]))
      return fail("u_ref[" + std::to_string(i) + "] is not finite");
  }
  if (!(p >= 0.0 && p <= 1.0)) return fail("p_ref must be in [0, 1], got " + core::NumberText(p));
  return true;
}

bool ControlObjectiveOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "control objective options: " + why;
    return false;
  };
  // 1e6: far beyond any weighting used, below where the cost overflows (1e308 passed).
  for (double b : {beta_s, beta_u, beta_p}) {
    if (!(b >= 0.0 && b <= 1e6)) return fail("beta_s, beta_u, beta_p must lie in [0, 1e6]");
  }
  // A horizon allocates H controls and H model states per decision: 2^31 ended in bad_alloc.
  if (horizon < 1 || horizon > 1000)
    return fail("horizon must be in [1, 1000], got " + std::to_string(horizon));
  if (max_delta < 0 || max_delta > 1000000)
    return fail("max_delta must be in [0, 1e6], got " + std::to_string(max_delta));
  if (!(p_max > 0.0 && p_max < 1.0))
    return fail("p_max must be in (0, 1), got " + core::NumberText(p_max));
  if (float_pass && horizon != 1)
    return fail("float_pass needs horizon 1, got " + std::to_string(horizon));
  return true;
}

ControlObjective::ControlObjective(const AutoregressiveModel& model,
                                   ControlObjectiveOptions options)
    : model_(model), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  const Layout& layout = model.layout();
  h_ = model.hidden();
  u_dim_ = layout.u_dim();
  s_dim_ = layout.s_dim();
  p_index_ = layout.p_index();
  u_range_ = layout.u();
  const auto W = model.weights().W();
  w_s_ = W.leftCols(s_dim_);
  w_u_ = W.middleCols(u_range_.begin, u_dim_);
  w_p_ = W.col(p_index_);
  u_scale_ = model.normalizer().scale().segment(u_range_.begin, u_dim_);
  u_offset_ = model.normalizer().offset().segment(u_range_.begin, u_dim_);
  const int H = options_.horizon, dim = layout.dim();
  for (auto* v : {&gates_, &cell_, &tanh_cell_, &hidden_, &y_, &dy_}) v->resize(H);
  for (int k = 0; k < H; ++k) {
    gates_[k].setZero(4 * h_);
    cell_[k].setZero(h_);
    tanh_cell_[k].setZero(h_);
    hidden_[k].setZero(h_);
    y_[k].setZero(dim);
    dy_[k].setZero(dim);
  }
  da_.setZero(4 * h_);
  dh_.setZero(h_);
  dc_.setZero(h_);
  dh_next_.setZero(h_);
  dc_next_.setZero(h_);
  u_n_.setZero(u_dim_);
  forward_u_.setZero(options_.horizon * u_dim_);
  state_ = model.InitialState();
  a_fixed_.setZero(4 * h_);
  if (options_.float_pass)
    float_pass_ = std::make_unique<FloatControlPass>(model.weights(), layout);
}

void ControlObjective::Reset(const LstmState& state, const Eigen::VectorXd& s, double p_prev,
                             const ControlReferences& refs, const PredictionWindow& window) {
  const Layout& layout = model_.layout();
  std::string why;
  if (!refs.IsValid(layout, &why)) throw std::invalid_argument(why);
  if (s.size() != s_dim_) {
    throw std::invalid_argument("control objective: state has " + std::to_string(s.size()) +
                                " entries, layout needs " + std::to_string(s_dim_));
  }
  if (state.h.size() != h_ || state.c.size() != h_)
    throw std::invalid_argument("control objective: LSTM state size mismatch");
  state_ = state;
  const Eigen::VectorXd& off = model_.normalizer().offset();
  const Eigen::VectorXd& sc = model_.normalizer().scale();
  const Eigen::VectorXd s_n = ((s - off.head(s_dim_)).array() / sc.head(s_dim_).array()).matrix();
  if (float_pass_) {
    float_pass_->Reset(s_n, p_prev, state);
  } else {
    a_fixed_ = model_.weights().b();
    a_fixed_.noalias() += w_s_ * s_n;
    a_fixed_ += w_p_ * p_prev;
    a_fixed_.noalias() += model_.weights().U() * state.h;
  }

  s_ref_n_ = ((refs.s - off.head(s_dim_)).array() / sc.head(s_dim_).array()).matrix();
  u_ref_n_ = ((refs.u - u_offset_).array() / u_scale_.array()).matrix();
  s_idx_.clear();
  u_idx_.clear();
  for (int i = 0; i < s_dim_; ++i) {
    if (refs.s_mask[i]) s_idx_.push_back(i);
  }
  for (int i = 0; i < u_dim_; ++i) {
    if (refs.u_mask[i]) u_idx_.push_back(i);
  }
  p_ref_ = refs.p;
  forward_valid_ = false;

  past_s_ = past_u_ = past_p_ = 0.0;
  n_past_ = options_.delta_window
                ? std::min<int>(options_.max_delta, static_cast<int>(window.size()))
                : 0;
  for (int k = 0; k < n_past_; ++k) {
    const Eigen::VectorXd& w = window[window.size() - 1 - k];
    for (int i : s_idx_) past_s_ += (w[i] - s_ref_n_[i]) * (w[i] - s_ref_n_[i]);
    for (int i : u_idx_) {
      const double e = w[u_range_.begin + i] - u_ref_n_[i];
      past_u_ += e * e;
    }
    past_p_ += Softplus(w[p_index_]) - p_ref_ * w[p_index_];
  }
}

void ControlObjective::Forward(const double* u) const {
  const int H = options_.horizon;
  // Solvers often ask for the value and then the constraints at one point:
  // the rollout at the last point is kept.
  const Eigen::Map<const Eigen::VectorXd> u_map(u, NumParameters());
  if (forward_valid_ && forward_u_ == u_map) return;
  forward_u_ = u_map;
  forward_valid_ = true;
  if (float_pass_) {
    for (int i = 0; i < u_dim_; ++i) u_n_[i] = (u[i] - u_offset_[i]) / u_scale_[i];
    float_pass_->Forward(u_n_.data(), &y_[0]);
    return;
  }
  const auto U = model_.weights().U();
  const auto V = model_.weights().V();
  const auto d = model_.weights().d();
  for (int k = 0; k < H; ++k) {
    for (int i = 0; i < u_dim_; ++i) u_n_[i] = (u[k * u_dim_ + i] - u_offset_[i]) / u_scale_[i];
    Eigen::VectorXd& a = gates_[k];
    if (k == 0) {
      a = a_fixed_;
    } else {
      a = model_.weights().b();
      a.noalias() += w_s_ * y_[k - 1].head(s_dim_);
      a += w_p_ * Sigmoid(y_[k - 1][p_index_]);
      a.noalias() += U * hidden_[k - 1];
    }
    a.noalias() += w_u_ * u_n_;
    const Eigen::VectorXd& c_prev = k == 0 ? state_.c : cell_[k - 1];
    if (!(options_.exact_kernels &&
          control_kernels::CellStep(h_, a.data(), c_prev.data(), cell_[k].data(),
                                    tanh_cell_[k].data(), hidden_[k].data()))) {
      // Vectorised nonlinearities: the transcendental functions dominate a step.
      a.head(2 * h_).array() = (1.0 + (-a.head(2 * h_).array()).exp()).inverse();  // i, f
      a.segment(2 * h_, h_).array() = FastTanh(a.segment(2 * h_, h_).array());     // g
      a.tail(h_).array() = (1.0 + (-a.tail(h_).array()).exp()).inverse();          // o
      cell_[k].array() = a.segment(h_, h_).array() * c_prev.array() +
                         a.head(h_).array() * a.segment(2 * h_, h_).array();
      tanh_cell_[k].array() = FastTanh(cell_[k].array());
      hidden_[k].array() = a.tail(h_).array() * tanh_cell_[k].array();
    }
    y_[k] = d;
    y_[k].noalias() += V * hidden_[k];
  }
}

void ControlObjective::Backward(double* gradient) const {
  if (float_pass_) {
    float_pass_->Backward(dy_[0], gradient);
    for (int i = 0; i < u_dim_; ++i) gradient[i] /= u_scale_[i];
    return;
  }
  const int H = options_.horizon;
  const auto U = model_.weights().U();
  const auto V = model_.weights().V();
  dh_next_.setZero();
  dc_next_.setZero();
  for (int k = H - 1; k >= 0; --k) {
    const Eigen::VectorXd& a = gates_[k];
    const Eigen::VectorXd& c_prev = k == 0 ? state_.c : cell_[k - 1];
    dh_.noalias() = V.transpose() * dy_[k];
    dh_ += dh_next_;
    for (int j = 0; j < h_; ++j) {
      const double ig = a[j], fg = a[h_ + j], gg = a[2 * h_ + j], og = a[3 * h_ + j];
      const double tc = tanh_cell_[k][j];
      const double dc = dh_[j] * og * (1.0 - tc * tc) + dc_next_[j];
      da_[j] = dc * gg * ig * (1.0 - ig);
      da_[h_ + j] = dc * c_prev[j] * fg * (1.0 - fg);
      da_[2 * h_ + j] = dc * ig * (1.0 - gg * gg);
      da_[3 * h_ + j] = dh_[j] * tc * og * (1.0 - og);
      dc_next_[j] = dc * fg;
    }
    Eigen::Map<Eigen::VectorXd> g(gradient + k * u_dim_, u_dim_);
    g.noalias() = w_u_.transpose() * da_;
    g.array() /= u_scale_.array();
    if (k > 0) {
      // The previous step's predictions of s and p are this step's inputs.
      dy_[k - 1].head(s_dim_).noalias() += w_s_.transpose() * da_;
      const double p = Sigmoid(y_[k - 1][p_index_]);
      dy_[k - 1][p_index_] += w_p_.dot(da_) * p * (1.0 - p);
      dh_next_.noalias() = U.transpose() * da_;
    }
  }
}

bool ControlObjective::Evaluate(const double* u, double* cost, double* gradient) const {
  const int H = options_.horizon;
  Forward(u);
  const double n_items = n_past_ + H;
  const double ns = n_items * static_cast<double>(s_idx_.size());
  const double nu = n_items * static_cast<double>(u_idx_.size());
  double sum_s = past_s_, sum_u = past_u_, sum_p = past_p_;
  for (int k = 0; k < H; ++k) {
    const Eigen::VectorXd& y = y_[k];
    Eigen::VectorXd& dy = dy_[k];
    if (gradient) dy.setZero();
    for (int i : s_idx_) {
      const double e = y[i] - s_ref_n_[i];
      sum_s += e * e;
      if (gradient) dy[i] = options_.beta_s * 2.0 * e / ns;
    }
    for (int i : u_idx_) {
      const double e = y[u_range_.begin + i] - u_ref_n_[i];
      sum_u += e * e;
      if (gradient) dy[u_range_.begin + i] = options_.beta_u * 2.0 * e / nu;
    }
    const double z = y[p_index_];
    sum_p += Softplus(z) - p_ref_ * z;
    if (gradient) dy[p_index_] = options_.beta_p * (Sigmoid(z) - p_ref_) / n_items;
  }
  double value = options_.beta_p * sum_p / n_items;
  if (ns > 0) value += options_.beta_s * sum_s / ns;
  if (nu > 0) value += options_.beta_u * sum_u / nu;
  *cost = value;
  if (!std::isfinite(value)) return false;
  if (gradient) {
    Backward(gradient);
    for (int i = 0; i < NumParameters(); ++i) {
      if (!std::isfinite(gradient[i])) return false;
    }
  }
  return true;
}

bool ControlObjective::EvaluateConstraints(const double* u, double* values,
                                           double* jacobian) const {
  if (!options_.p_constraint) return true;
  const int H = options_.horizon, n = NumParameters();
  Forward(u);
  for (int k = 0; k < H; ++k) {
    values[k] = Sigmoid(y_[k][p_index_]) - options_.p_max;
    if (!std::isfinite(values[k])) return false;
  }
  if (jacobian) {
    for (int k = 0; k < H; ++k) {
      for (int j = 0; j < H; ++j) dy_[j].setZero();
      const double p = Sigmoid(y_[k][p_index_]);
      dy_[k][p_index_] = p * (1.0 - p);
      Backward(jacobian + static_cast<size_t>(k) * n);
    }
  }
  return true;
}

Eigen::VectorXd ControlObjective::LastAssistance() const {
  Eigen::VectorXd p(options_.horizon);
  for (int k = 0; k < options_.horizon; ++k) p[k] = Sigmoid(y_[k][p_index_]);
  return p;
}

}  // namespace assistopt::core
