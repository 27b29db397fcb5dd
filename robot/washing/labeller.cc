#include "robot/washing/labeller.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "core/intervals.h"
#include "core/message.h"
#include "core/random.h"

namespace assistopt::robot::washing {
namespace {

using nlohmann::json;

void CheckMatrix(const Eigen::MatrixXd& m, const std::string& name, int rows) {
  if (m.rows() != rows)
    throw std::invalid_argument(name + " has " + std::to_string(m.rows()) + " rows, time has " +
                                std::to_string(rows));
  if (m.cols() != kNumArmJoints)
    throw std::invalid_argument(name + " has " + std::to_string(m.cols()) +
                                " columns, expected 14 joints");
  for (int t = 0; t < m.rows(); ++t)
    for (int j = 0; j < m.cols(); ++j)
      if (!std::isfinite(m(t, j)))
        throw std::invalid_argument(name + "(" + std::to_string(t) + ", " + std::to_string(j) +
                                    ") is not finite");
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + n, v.end());
  double m = v[n];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + n));
  return m;
}

// core::SampleQuantile, with the labeller's convention for no steps: 0.
double Quantile(std::vector<double> v, double q) {
  return v.empty() ? 0.0 : core::SampleQuantile(std::move(v), q);
}

// rad per step below which a joint counts as held (no Coulomb friction sign).
constexpr double kFrictionDeadband = 1e-3;

// Phi^-1(q) for q in (0.5, 1), by bisection on erf (called once per calibration).
double NormalQuantile(double q) {
  double lo = 0, hi = 10;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * (1 + std::erf(mid / std::sqrt(2.0))) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The robot-side signals every joint's features draw on, T x 14 each.
struct Signals {
  Eigen::MatrixXd gravity;  // G(q_t), bare arms
  Eigen::MatrixXd dc;       // c_t - c_{t-1}, row 0 = 0
  Eigen::MatrixXd error;    // c_t - q_t
  // Force channel (empty when off): y_t = F_R + F_L of the efforts, and each arm's tool
  // force of its bare-arm gravity torques, T x 3 each.
  Eigen::MatrixXd force_sum, gravity_force[2];
  std::vector<int> settling;  // T, the header's settling rule
};

// a - b, with the continuous joints' difference wrapped into (-pi, pi].
Eigen::RowVectorXd JointDifference(const Pr2Model& model, const Eigen::RowVectorXd& a,
                                   const Eigen::RowVectorXd& b) {
  Eigen::RowVectorXd d = a - b;
  for (int j = 0; j < kNumArmJoints; ++j)
    if (model.limits(static_cast<Arm>(j / 7)).continuous[j % 7])
      d[j] = std::remainder(d[j], 2 * M_PI);
  return d;
}

// The settling rule of the header on the tracking errors (T x 14).
std::vector<int> SettlingSteps(const Eigen::MatrixXd& error, double settle_error, int steps) {
  const int n = static_cast<int>(error.rows());
  std::vector<int> settling(n, 0);
  if (!(settle_error > 0)) return settling;
  for (int k = 0; k < n; ++k) {
    const double e =
        std::max(error.row(k).head<kArmDof>().norm(), error.row(k).tail<kArmDof>().norm());
    if (e <= settle_error) continue;
    for (int t = k; t <= std::min(n - 1, k + steps); ++t) settling[t] = 1;
  }
  return settling;
}

void AddForceSignals(const EffortTrace& trace, const Pr2Model& model, double damping, Signals* s) {
  const int n = trace.steps();
  s->force_sum = Eigen::MatrixXd::Zero(n, 3);
  for (auto& g : s->gravity_force) g = Eigen::MatrixXd::Zero(n, 3);
  for (int t = 0; t < n; ++t) {
    for (int a = 0; a < 2; ++a) {
      const Arm arm = static_cast<Arm>(a);
      const ArmVector q = trace.position.row(t).segment<kArmDof>(7 * a).transpose();
      const ArmJacobian j = model.Jacobian(arm, q);
      Eigen::Matrix<double, 6, 6> jjt = j * j.transpose();
      jjt.diagonal().array() += damping;
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solve(jjt);
      auto tool_force = [&](const ArmVector& tau) -> Eigen::RowVector3d {
        return -solve.solve(j * tau).head<3>().transpose();
      };
      s->force_sum.row(t) += tool_force(trace.effort.row(t).segment<kArmDof>(7 * a).transpose());
      s->gravity_force[a].row(t) =
          tool_force(s->gravity.row(t).segment<kArmDof>(7 * a).transpose());
    }
  }
}

Signals ComputeSignals(const EffortTrace& trace, const Pr2Model& model, bool gravity,
                       const ForceChannelOptions& force, double settle_error, int settle_steps) {
  const int n = trace.steps();
  Signals s;
  s.gravity = Eigen::MatrixXd::Zero(n, kNumArmJoints);
  s.dc = Eigen::MatrixXd::Zero(n, kNumArmJoints);
  s.error.resize(n, kNumArmJoints);
  for (int t = 0; t < n; ++t) {
    if (gravity) {
      for (int a = 0; a < 2; ++a) {
        const ArmVector q = trace.position.row(t).segment<kArmDof>(7 * a).transpose();
        s.gravity.row(t).segment<kArmDof>(7 * a) =
            model.GravityTorques(static_cast<Arm>(a), q).transpose();
      }
    }
    if (t > 0) {
      s.dc.row(t) = JointDifference(model, trace.command.row(t), trace.command.row(t - 1));
    } else if (trace.start_position.size() == kNumArmJoints) {
      s.dc.row(t) = JointDifference(model, trace.command.row(0), trace.start_position.transpose());
    }
    s.error.row(t) = JointDifference(model, trace.command.row(t), trace.position.row(t));
  }
  s.settling = SettlingSteps(s.error, settle_error, settle_steps);
  if (force.enabled) AddForceSignals(trace, model, force.damping, &s);
  return s;
}

// T x ForceFeatureCount rows of the force channel (the header's list, in its order).
Eigen::MatrixXd ForceFeatures(const EffortTrace& trace, const Signals& s,
                              const ResidualFeatureOptions& o, const ForceChannelOptions& f) {
  const int n = static_cast<int>(s.dc.rows());
  Eigen::MatrixXd x(n, ForceFeatureCount(o, f));
  for (int t = 0; t < n; ++t) {
    int k = 0;
    x(t, k++) = 1.0;
    if (o.gravity)
      for (int a = 0; a < 2; ++a)
        for (int c = 0; c < 3; ++c) x(t, k++) = s.gravity_force[a](t, c);
    for (int l = 0; l < o.command_lags; ++l)
      for (int i = 0; i < kNumArmJoints; ++i) x(t, k++) = t - l >= 0 ? s.dc(t - l, i) : 0.0;
    if (f.command_positions)
      for (int i = 0; i < kNumArmJoints; ++i) {
        x(t, k++) = std::sin(trace.command(t, i));
        x(t, k++) = std::cos(trace.command(t, i));
      }
  }
  return x;
}

// Rows of `m` whose settling flag is 0.
Eigen::MatrixXd Unsettled(const Eigen::MatrixXd& m, const std::vector<int>& settling) {
  int keep = 0;
  for (int v : settling) keep += v == 0;
  Eigen::MatrixXd out(keep, m.cols());
  for (int t = 0, r = 0; t < m.rows(); ++t)
    if (!settling[t]) out.row(r++) = m.row(t);
  return out;
}

// Subtracts each column's median over the unsettled rows.
void SubtractColumnMedians(const std::vector<int>& settling, Eigen::MatrixXd* r) {
  for (int c = 0; c < r->cols(); ++c) {
    std::vector<double> v;
    for (int t = 0; t < r->rows(); ++t)
      if (!settling[t]) v.push_back((*r)(t, c));
    r->col(c).array() -= Median(std::move(v));
  }
}

// T x FeatureCount rows for joint j (the header's f_t,j, in its order).
Eigen::MatrixXd JointFeatures(const Signals& s, const ResidualFeatureOptions& o, int j) {
  const int n = static_cast<int>(s.dc.rows());
  Eigen::MatrixXd f(n, FeatureCount(o));
  const int first = o.arm_coupling ? 7 * (j / 7) : j;
  const int count = o.arm_coupling ? kArmDof : 1;
  for (int t = 0; t < n; ++t) {
    int k = 0;
    f(t, k++) = 1.0;
    if (o.gravity) f(t, k++) = s.gravity(t, j);
    if (o.friction) {
      const double d = s.dc(t, j);
      f(t, k++) = d > kFrictionDeadband ? 1.0 : (d < -kFrictionDeadband ? -1.0 : 0.0);
    }
    for (int l = 0; l < o.command_lags; ++l)
      for (int i = first; i < first + count; ++i) f(t, k++) = t - l >= 0 ? s.dc(t - l, i) : 0.0;
    if (o.tracking_error)
      for (int i = first; i < first + count; ++i) f(t, k++) = s.error(t, i);
  }
  return f;
}

// r = tau - w f (- per-trace median over the unsettled steps), T x 14.
Eigen::MatrixXd Residuals(const EffortTrace& trace, const Signals& s,
                          const ResidualFeatureOptions& o, const Eigen::MatrixXd& weights,
                          bool subtract_median) {
  Eigen::MatrixXd r(trace.steps(), kNumArmJoints);
  for (int j = 0; j < kNumArmJoints; ++j)
    r.col(j) = trace.effort.col(j) - JointFeatures(s, o, j) * weights.row(j).transpose();
  if (subtract_median) SubtractColumnMedians(s.settling, &r);
  return r;
}

// r_f = y - W_f x (- per-trace median over the unsettled steps), T x 3.
Eigen::MatrixXd ForceResiduals(const EffortTrace& trace, const Signals& s,
                               const ResidualFeatureOptions& o, const ForceChannelOptions& f,
                               const Eigen::MatrixXd& weights, bool subtract_median) {
  Eigen::MatrixXd r = s.force_sum - ForceFeatures(trace, s, o, f) * weights.transpose();
  if (subtract_median) SubtractColumnMedians(s.settling, &r);
  return r;
}

// max_j |r_j| / sigma_j per row (0 for an empty residual).
Eigen::VectorXd Scores(const Eigen::MatrixXd& residual, const Eigen::VectorXd& sigma) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(residual.rows());
  if (residual.cols() == 0) return z;
  for (int t = 0; t < residual.rows(); ++t)
    z[t] = (residual.row(t).transpose().cwiseAbs().array() / sigma.array()).maxCoeff();
  return z;
}

// The combined score of the header: the enabled channels' maximum, 0 on settling steps.
Eigen::VectorXd CombinedScores(const Eigen::MatrixXd& joint_residual, const Eigen::VectorXd& sigma,
                               const Eigen::MatrixXd& force_residual,
                               const Eigen::VectorXd& force_sigma, bool joint_channel,
                               const std::vector<int>& settling) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(settling.size()));
  if (joint_channel) z = Scores(joint_residual, sigma);
  if (force_residual.cols() > 0) z = z.cwiseMax(Scores(force_residual, force_sigma));
  for (size_t t = 0; t < settling.size(); ++t)
    if (settling[t]) z[static_cast<Eigen::Index>(t)] = 0;
  return z;
}

// sigma_c = max(min_sigma, Q_q(|r_c - median r_c|) / Phi^-1((1 + q) / 2)) per column of
// the pooled residual rows.
Eigen::VectorXd NoiseScale(const std::vector<Eigen::MatrixXd>& residuals,
                           const std::vector<std::vector<int>>& settling, double quantile,
                           double min_sigma) {
  const int cols = static_cast<int>(residuals.front().cols());
  std::vector<std::vector<double>> per(cols);
  for (size_t i = 0; i < residuals.size(); ++i)
    for (int t = 0; t < residuals[i].rows(); ++t)
      if (!settling[i][t])
        for (int c = 0; c < cols; ++c) per[c].push_back(residuals[i](t, c));
  Eigen::VectorXd sigma(cols);
  const double gauss = NormalQuantile(0.5 + 0.5 * quantile);
  for (int c = 0; c < cols; ++c) {
    const double med = Median(per[c]);
    for (double& v : per[c]) v = std::abs(v - med);
    sigma[c] = std::max(min_sigma, Quantile(per[c], quantile) / gauss);
  }
  return sigma;
}

// Ridge least squares on unit-RMS columns; the bias (column 0) is not penalised.
Eigen::VectorXd RidgeFit(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, double ridge) {
  Eigen::VectorXd scale(a.cols());
  for (int c = 0; c < a.cols(); ++c) {
    const double rms = std::sqrt(a.col(c).squaredNorm() / a.rows());
    scale[c] = rms > 1e-12 ? rms : 1.0;
  }
  const Eigen::MatrixXd as = a * scale.cwiseInverse().asDiagonal();
  Eigen::MatrixXd normal = as.transpose() * as;
  for (int c = 1; c < a.cols(); ++c) normal(c, c) += ridge * a.rows();
  normal(0, 0) += 1e-12 * a.rows();
  const Eigen::VectorXd ws = normal.ldlt().solve(as.transpose() * y);
  return ws.cwiseQuotient(scale);
}

}  // namespace

int EffortTrace::samples() const {
  return sampled_effort.size() == 0 ? 1 : static_cast<int>(sampled_effort.cols() / kNumArmJoints);
}

Eigen::MatrixXd EffortTrace::EffortAt(int i) const {
  if (i < 1 || i > samples())
    throw std::invalid_argument("EffortTrace::EffortAt(" + std::to_string(i) + "): the trace has " +
                                std::to_string(samples()) + " samples per step");
  if (i == samples()) return effort;
  return sampled_effort.middleCols((i - 1) * kNumArmJoints, kNumArmJoints);
}

void ValidateTrace(const EffortTrace& trace, const std::string& what) {
  const int n = static_cast<int>(trace.time.size());
  CheckMatrix(trace.effort, what + ".effort", n);
  if (trace.sampled_effort.size() != 0) {
    const Eigen::Index cols = trace.sampled_effort.cols();
    if (trace.sampled_effort.rows() != n || cols % kNumArmJoints != 0 || cols / kNumArmJoints < 2 ||
        cols / kNumArmJoints > kMaxEffortSamples)
      throw std::invalid_argument(
          what + ".sampled_effort is " + std::to_string(trace.sampled_effort.rows()) + " x " +
          std::to_string(cols) + ", expected " + std::to_string(n) + " x 14 K with K in [2, " +
          std::to_string(kMaxEffortSamples) + "]");
    if (!trace.sampled_effort.allFinite())
      throw std::invalid_argument(what + ".sampled_effort has a non-finite value");
  }
  CheckMatrix(trace.position, what + ".position", n);
  CheckMatrix(trace.command, what + ".command", n);
  if (trace.start_position.size() != 0 && trace.start_position.size() != kNumArmJoints)
    throw std::invalid_argument(what + ".start_position has " +
                                std::to_string(trace.start_position.size()) +
                                " entries, expected 0 or 14");
  if (!trace.start_position.allFinite())
    throw std::invalid_argument(what + ".start_position is not finite");
  for (int t = 0; t < n; ++t) {
    if (!std::isfinite(trace.time[t]))
      throw std::invalid_argument(what + ".time[" + std::to_string(t) + "] is not finite");
    if (t > 0 && !(trace.time[t] > trace.time[t - 1]))
      throw std::invalid_argument(what + ".time[" + std::to_string(t) +
                                  "] = " + core::NumberText(trace.time[t]) + " does not increase");
  }
}

EffortTrace TraceFromEpisode(const core::Episode& episode, const core::Layout& layout,
                             const Eigen::MatrixXd& command, const std::vector<double>& time,
                             const Eigen::VectorXd& start_position) {
  if (layout.s_robot().size != kNumArmJoints || layout.u_dim() != kNumArmJoints)
    throw std::invalid_argument("TraceFromEpisode: layout " + layout.Describe() +
                                " has not 14 torques and 14 angles");
  if (episode.x.cols() != layout.dim())
    throw std::invalid_argument("TraceFromEpisode: episode has " +
                                std::to_string(episode.x.cols()) + " columns, layout " +
                                std::to_string(layout.dim()));
  EffortTrace trace;
  trace.time = time;
  trace.effort = episode.x.middleCols(layout.s_robot().begin, kNumArmJoints);
  trace.position = episode.x.middleCols(layout.u().begin, kNumArmJoints);
  trace.command = command;
  trace.start_position = start_position;
  ValidateTrace(trace, "TraceFromEpisode");
  return trace;
}

std::vector<int> LabelsFromEpisode(const core::Episode& episode, const core::Layout& layout) {
  std::vector<int> p(episode.length());
  for (int t = 0; t < episode.length(); ++t) p[t] = episode.x(t, layout.p_index()) >= 0.5;
  return p;
}

bool LiteralLabellerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(threshold > 0 && threshold <= 1e6))  // N m; 1e308 labelled nothing (hostile input)
    return fail("threshold = " + core::NumberText(threshold) + " must lie in (0, 1e6]");
  if (scale.size() != 0 && scale.size() != kNumArmJoints)
    return fail("scale has " + std::to_string(scale.size()) + " entries, expected 0 or 14");
  for (int j = 0; j < scale.size(); ++j)
    if (!(scale[j] > 0) || !std::isfinite(scale[j]))
      return fail("scale[" + std::to_string(j) + "] = " + core::NumberText(scale[j]) +
                  " must be > 0");
  return true;
}

Eigen::VectorXd TorqueChangeScore(const EffortTrace& trace, const LiteralLabellerOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("LiteralLabellerOptions: " + error);
  ValidateTrace(trace);
  const int n = trace.steps();
  const Eigen::VectorXd scale =
      o.scale.size() ? o.scale : Eigen::VectorXd::Ones(kNumArmJoints).eval();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (int t = 1; t < n; ++t) {
    const Eigen::VectorXd change = (trace.effort.row(t) - trace.effort.row(t - 1)).transpose();
    d[t] = o.norm == ChangeNorm::kL2 ? change.norm()
                                     : (change.cwiseAbs().array() / scale.array()).maxCoeff();
  }
  return d;
}

std::vector<int> LabelLiteral(const EffortTrace& trace, const LiteralLabellerOptions& o) {
  const Eigen::VectorXd d = TorqueChangeScore(trace, o);
  std::vector<int> p(d.size());
  for (int t = 0; t < d.size(); ++t) p[t] = d[t] > o.threshold;
  return p;
}

bool ResidualFeatureOptions::IsValid(std::string* error) const {
  if (command_lags < 0 || command_lags > 4) {
    if (error) *error = "command_lags = " + std::to_string(command_lags) + " is outside [0, 4]";
    return false;
  }
  return true;
}

int FeatureCount(const ResidualFeatureOptions& o) {
  const int per = o.arm_coupling ? kArmDof : 1;
  return 1 + (o.gravity ? 1 : 0) + (o.friction ? 1 : 0) + o.command_lags * per +
         (o.tracking_error ? per : 0);
}

bool ForceChannelOptions::IsValid(std::string* error) const {
  if (!(damping > 0) || !std::isfinite(damping)) {
    if (error) *error = "damping = " + core::NumberText(damping) + " must be > 0";
    return false;
  }
  return true;
}

int ForceFeatureCount(const ResidualFeatureOptions& o, const ForceChannelOptions& f) {
  return 1 + (o.gravity ? 6 : 0) + o.command_lags * kNumArmJoints +
         (f.command_positions ? 2 * kNumArmJoints : 0);
}

namespace {
// The settling and channel fields shared by the options and the model.
bool ChannelsValid(bool joint_channel, const ForceChannelOptions& force, double settle_error,
                   int settle_steps, std::string* error) {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  std::string sub;
  if (!force.IsValid(&sub)) return fail("force." + sub);
  if (!joint_channel && !force.enabled)
    return fail("joint_channel and force.enabled are both off: nothing to score");
  if (!(settle_error >= 0) || !std::isfinite(settle_error))
    return fail("settle_error = " + core::NumberText(settle_error) + " must be >= 0 (0: off)");
  if (settle_steps < 0 || settle_steps > 10)
    return fail("settle_steps = " + std::to_string(settle_steps) + " is outside [0, 10]");
  return true;
}
}  // namespace

bool SampleRule::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (samples < 1 || samples > kMaxEffortSamples)
    return fail("sample_rule.samples = " + std::to_string(samples) + " is outside [1, " +
                std::to_string(kMaxEffortSamples) + "]");
  const std::pair<const char*, int> counts[] = {{"min_run", min_run},
                                                {"max_gap", max_gap},
                                                {"pad_before", pad_before},
                                                {"pad_after", pad_after},
                                                {"trim_after", trim_after}};
  for (const auto& [name, v] : counts)
    if (v < 0 || v > 1000)
      return fail("sample_rule." + std::string(name) + " = " + std::to_string(v) +
                  " is outside [0, 1000]");
  if (min_run < 1) return fail("sample_rule.min_run must be >= 1");
  return true;
}

bool RobustLabellerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  std::string sub;
  if (!features.IsValid(&sub)) return fail("features." + sub);
  if (!ChannelsValid(joint_channel, force, settle_error, settle_steps, &sub)) return fail(sub);
  const std::pair<const char*, double> positive[] = {
      {"min_sigma", min_sigma}, {"margin", margin}, {"min_on_threshold", min_on_threshold}};
  for (const auto& [name, v] : positive)
    if (!(v > 0) || !std::isfinite(v))
      return fail(std::string(name) + " = " + core::NumberText(v) + " must be > 0");
  if (!(ridge >= 0) || !std::isfinite(ridge))
    return fail("ridge = " + core::NumberText(ridge) + " must be >= 0");
  if (!(sigma_quantile > 0 && sigma_quantile < 1))
    return fail("sigma_quantile = " + core::NumberText(sigma_quantile) + " is outside (0, 1)");
  if (!(target_false_positive_rate >= 0 && target_false_positive_rate < 1))
    return fail("target_false_positive_rate = " + core::NumberText(target_false_positive_rate) +
                " is outside [0, 1)");
  if (!(quantile > 0 && quantile <= 1))
    return fail("quantile = " + core::NumberText(quantile) + " is outside (0, 1]");
  if (!(off_quantile > 0 && off_quantile <= 1))
    return fail("off_quantile = " + core::NumberText(off_quantile) + " is outside (0, 1]");
  if (!(off_ratio > 0 && off_ratio <= 1))
    return fail("off_ratio = " + core::NumberText(off_ratio) + " is outside (0, 1]");
  if (min_steps < 1) return fail("min_steps = " + std::to_string(min_steps) + " must be >= 1");
  if (max_gap < 0 || max_gap > 1000)  // steps; 2^31 - 1 joined every run of a trace
    return fail("max_gap = " + std::to_string(max_gap) + " must lie in [0, 1000]");
  if (release_steps < 0)
    return fail("release_steps = " + std::to_string(release_steps) + " must be >= 0");
  return sample_rule.IsValid(error);
}

bool RobustLabellerModel::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  std::string sub;
  if (!features.IsValid(&sub)) return fail("features." + sub);
  if (weights.rows() != kNumArmJoints || weights.cols() != FeatureCount(features))
    return fail("weights is " + std::to_string(weights.rows()) + " x " +
                std::to_string(weights.cols()) + ", expected 14 x " +
                std::to_string(FeatureCount(features)));
  if (!weights.allFinite()) return fail("weights has a non-finite entry");
  if (sigma.size() != kNumArmJoints)
    return fail("sigma has " + std::to_string(sigma.size()) + " entries, expected 14");
  for (int j = 0; j < sigma.size(); ++j)
    if (!(sigma[j] > 0) || !std::isfinite(sigma[j]))
      return fail("sigma[" + std::to_string(j) + "] = " + core::NumberText(sigma[j]) +
                  " must be > 0");
  if (!ChannelsValid(joint_channel, force, settle_error, settle_steps, &sub)) return fail(sub);
  if (force.enabled) {
    const int nff = ForceFeatureCount(features, force);
    if (force_weights.rows() != 3 || force_weights.cols() != nff)
      return fail("force_weights is " + std::to_string(force_weights.rows()) + " x " +
                  std::to_string(force_weights.cols()) + ", expected 3 x " + std::to_string(nff));
    if (!force_weights.allFinite()) return fail("force_weights has a non-finite entry");
    if (force_sigma.size() != 3)
      return fail("force_sigma has " + std::to_string(force_sigma.size()) + " entries, expected 3");
    for (int c = 0; c < 3; ++c)
      if (!(force_sigma[c] > 0) || !std::isfinite(force_sigma[c]))
        return fail("force_sigma[" + std::to_string(c) + "] = " + core::NumberText(force_sigma[c]) +
                    " must be > 0");
  } else if (force_weights.size() != 0 || force_sigma.size() != 0) {
    return fail("force_weights / force_sigma are set but the force channel is off");
  }
  if (!(on_threshold > 0) || !std::isfinite(on_threshold))
    return fail("on_threshold = " + core::NumberText(on_threshold) + " must be > 0");
  if (!(off_threshold > 0 && off_threshold <= on_threshold))
    return fail("off_threshold = " + core::NumberText(off_threshold) +
                " must be in (0, on_threshold]");
  if (min_steps < 1 || max_gap < 0 || release_steps < 0)
    return fail("min_steps >= 1, max_gap >= 0 and release_steps >= 0 required");
  if (!std::isfinite(torso_lift)) return fail("torso_lift is not finite");
  if (!sample_rule.IsValid(&sub)) return fail(sub);
  const size_t extra = static_cast<size_t>(sample_rule.samples - 1);
  if (sample_weights.size() != extra || sample_sigma.size() != extra ||
      sample_force_weights.size() != (force.enabled ? extra : 0) ||
      sample_force_sigma.size() != (force.enabled ? extra : 0))
    return fail("the per-sample weights and sigmas are not one per sample 1.." +
                std::to_string(sample_rule.samples - 1));
  for (size_t i = 0; i < extra; ++i) {
    const std::string at = "sample " + std::to_string(i + 1) + ": ";
    if (sample_weights[i].rows() != weights.rows() || sample_weights[i].cols() != weights.cols() ||
        !sample_weights[i].allFinite())
      return fail(at + "weights are not 14 x " + std::to_string(weights.cols()) + " finite");
    if (sample_sigma[i].size() != kNumArmJoints || !(sample_sigma[i].array() > 0).all() ||
        !sample_sigma[i].allFinite())
      return fail(at + "sigma is not 14 finite values > 0");
    if (force.enabled &&
        (sample_force_weights[i].rows() != force_weights.rows() ||
         sample_force_weights[i].cols() != force_weights.cols() ||
         !sample_force_weights[i].allFinite() || sample_force_sigma[i].size() != 3 ||
         !(sample_force_sigma[i].array() > 0).all() || !sample_force_sigma[i].allFinite()))
      return fail(at + "the force weights or sigma are malformed");
  }
  return true;
}

namespace {

// One sample's fit: the per-joint and force-channel weights and sigmas, and the score of
// every calibration step.
struct SampleFit {
  Eigen::MatrixXd weights, force_weights;
  Eigen::VectorXd sigma, force_sigma;
  std::vector<Eigen::VectorXd> scores;  // one per trace, 0 on settling steps
};

// The header's model fitted on `traces` (their `effort` is the sample being fitted), with
// their settling flags and the number of unsettled rows.
SampleFit FitSample(const std::vector<EffortTrace>& traces, const Pr2Model& model,
                    const RobustLabellerOptions& o, const std::vector<std::vector<int>>& settling,
                    long long fit_rows) {
  std::vector<Signals> signals;
  for (const EffortTrace& t : traces)
    signals.push_back(
        ComputeSignals(t, model, o.features.gravity, o.force, o.settle_error, o.settle_steps));
  const int nf = FeatureCount(o.features);
  SampleFit fit;
  fit.weights.resize(kNumArmJoints, nf);
  for (int j = 0; j < kNumArmJoints; ++j) {
    Eigen::MatrixXd a(fit_rows, nf);
    Eigen::VectorXd y(fit_rows);
    long long r = 0;
    for (size_t i = 0; i < traces.size(); ++i) {
      const Eigen::MatrixXd f = Unsettled(JointFeatures(signals[i], o.features, j), settling[i]);
      a.middleRows(r, f.rows()) = f;
      y.segment(r, f.rows()) = Unsettled(traces[i].effort.col(j), settling[i]);
      r += f.rows();
    }
    fit.weights.row(j) = RidgeFit(a, y, o.ridge).transpose();
  }
  if (o.force.enabled) {
    const int nff = ForceFeatureCount(o.features, o.force);
    Eigen::MatrixXd a(fit_rows, nff), y(fit_rows, 3);
    long long r = 0;
    for (size_t i = 0; i < traces.size(); ++i) {
      const Eigen::MatrixXd f =
          Unsettled(ForceFeatures(traces[i], signals[i], o.features, o.force), settling[i]);
      a.middleRows(r, f.rows()) = f;
      y.middleRows(r, f.rows()) = Unsettled(signals[i].force_sum, settling[i]);
      r += f.rows();
    }
    fit.force_weights.resize(3, nff);
    for (int c = 0; c < 3; ++c)
      fit.force_weights.row(c) = RidgeFit(a, y.col(c), o.ridge).transpose();
  }
  // Noise per joint (and force axis) from the pooled residuals, then the scores.
  std::vector<Eigen::MatrixXd> residuals, force_residuals;
  for (size_t i = 0; i < traces.size(); ++i) {
    residuals.push_back(
        Residuals(traces[i], signals[i], o.features, fit.weights, o.subtract_trace_median));
    if (o.force.enabled)
      force_residuals.push_back(ForceResiduals(traces[i], signals[i], o.features, o.force,
                                               fit.force_weights, o.subtract_trace_median));
  }
  fit.sigma = NoiseScale(residuals, settling, o.sigma_quantile, o.min_sigma);
  if (o.force.enabled)
    fit.force_sigma = NoiseScale(force_residuals, settling, o.sigma_quantile, o.min_sigma);
  for (size_t i = 0; i < traces.size(); ++i)
    fit.scores.push_back(CombinedScores(residuals[i], fit.sigma,
                                        o.force.enabled ? force_residuals[i] : Eigen::MatrixXd(),
                                        fit.force_sigma, o.joint_channel, settling[i]));
  return fit;
}

// The trace with sample i of a `samples`-sample rule as its `effort`: the trace itself for
// the 2 Hz rule (whatever samples the trace carries) and for its last sample.
EffortTrace AtSample(const EffortTrace& trace, int i, int samples) {
  if (samples == 1 || i == trace.samples()) return trace;
  EffortTrace at = trace;
  at.effort = trace.EffortAt(i);
  return at;
}

// The label rule the model's sample_rule selects, on T x K scores.
std::vector<int> ApplyLabelRule(const Eigen::MatrixXd& score, double on, double off, int min_steps,
                                int max_gap, int release_steps, const SampleRule& rule) {
  if (rule.samples == 1)
    return HysteresisLabels(score.col(0), on, off, min_steps, max_gap, release_steps);
  return SampledLabels(score, on, off, rule);
}

}  // namespace

// The calibration is one sequence: per sample, fit the joints and the force channel and
// their noise scales (FitSample); then the thresholds on the scores of every sample.
RobustLabellerModel CalibrateRobustLabeller(const std::vector<EffortTrace>& person_off,
                                            const Pr2Model& model, const RobustLabellerOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("RobustLabellerOptions: " + error);
  if (person_off.empty())
    throw std::invalid_argument("CalibrateRobustLabeller: no person-off traces");
  const int samples = o.sample_rule.samples;
  std::vector<std::vector<int>> settling;
  long long rows = 0, fit_rows = 0;
  for (size_t i = 0; i < person_off.size(); ++i) {
    const std::string what = "person_off[" + std::to_string(i) + "]";
    ValidateTrace(person_off[i], what);
    if (samples > 1 && person_off[i].samples() != samples)
      throw std::invalid_argument("CalibrateRobustLabeller: " + what + " carries " +
                                  std::to_string(person_off[i].samples()) +
                                  " effort samples per step, sample_rule.samples is " +
                                  std::to_string(samples));
    settling.push_back(ComputeSignals(person_off[i], model, false, ForceChannelOptions{},
                                      o.settle_error, o.settle_steps)
                           .settling);
    rows += person_off[i].steps();
    for (int v : settling.back()) fit_rows += v == 0;
  }
  const int nf = FeatureCount(o.features);
  const int nff = o.force.enabled ? ForceFeatureCount(o.features, o.force) : 0;
  if (fit_rows < 2 * std::max(nf, nff))
    throw std::invalid_argument(
        "CalibrateRobustLabeller: " + std::to_string(fit_rows) +
        " person-off steps (not settling) for " + std::to_string(std::max(nf, nff)) +
        " features per model; need >= " + std::to_string(2 * std::max(nf, nff)));
  RobustLabellerModel m;
  m.features = o.features;
  m.torso_lift = model.options().torso_lift;
  m.subtract_trace_median = o.subtract_trace_median;
  m.joint_channel = o.joint_channel;
  m.force = o.force;
  m.settle_error = o.settle_error;
  m.settle_steps = o.settle_steps;
  m.sample_rule = o.sample_rule;
  std::vector<Eigen::MatrixXd> scores(person_off.size());
  for (size_t n = 0; n < person_off.size(); ++n) scores[n].resize(person_off[n].steps(), samples);
  for (int i = 1; i <= samples; ++i) {
    std::vector<EffortTrace> at;
    for (const EffortTrace& t : person_off) at.push_back(AtSample(t, i, samples));
    SampleFit fit = FitSample(at, model, o, settling, fit_rows);
    if (i == samples) {
      m.weights = std::move(fit.weights);
      m.sigma = std::move(fit.sigma);
      m.force_weights = std::move(fit.force_weights);
      m.force_sigma = std::move(fit.force_sigma);
    } else {
      m.sample_weights.push_back(std::move(fit.weights));
      m.sample_sigma.push_back(std::move(fit.sigma));
      if (o.force.enabled) {
        m.sample_force_weights.push_back(std::move(fit.force_weights));
        m.sample_force_sigma.push_back(std::move(fit.force_sigma));
      }
    }
    for (size_t n = 0; n < person_off.size(); ++n) scores[n].col(i - 1) = fit.scores[n];
  }
  std::vector<double> z;
  for (size_t n = 0; n < person_off.size(); ++n)
    for (int t = 0; t < scores[n].rows(); ++t)
      if (!settling[n][t])
        for (int i = 0; i < samples; ++i) z.push_back(scores[n](t, i));
  m.calibration_traces = static_cast<int>(person_off.size());
  m.calibration_steps = rows;
  m.calibration_quantile = o.quantile;
  m.calibration_score_quantile = Quantile(z, o.quantile);
  // Off never inside the band person-off steps reach, so a run ends with the push.
  const double off_floor = Quantile(z, o.off_quantile);
  auto set_thresholds = [&](double on) {
    m.on_threshold = on;
    m.off_threshold = std::min(on, std::max(o.off_ratio * on, off_floor));
  };
  double base = m.calibration_score_quantile;
  if (o.target_false_positive_rate > 0) {
    // The smallest on threshold whose full label rule keeps the calibration traces' labelled
    // share at or below the target (bisection; the share falls as the threshold rises).
    auto rate = [&](double on) {
      set_thresholds(on);
      long long fp = 0;
      for (const auto& score : scores)
        for (int v : ApplyLabelRule(score, m.on_threshold, m.off_threshold, o.min_steps, o.max_gap,
                                    o.release_steps, o.sample_rule))
          fp += v;
      return static_cast<double>(fp) / rows;
    };
    double lo = 1e-3, hi = *std::max_element(z.begin(), z.end()) + 1e-9;
    for (int i = 0; i < 60; ++i) {
      const double mid = std::sqrt(lo * hi);
      (rate(mid) <= o.target_false_positive_rate ? hi : lo) = mid;
    }
    base = hi;
  }
  set_thresholds(std::max(o.min_on_threshold, o.margin * base));
  m.min_steps = o.min_steps;
  m.max_gap = o.max_gap;
  m.release_steps = o.release_steps;
  return m;
}

std::vector<int> HysteresisLabels(const Eigen::VectorXd& score, double on, double off,
                                  int min_steps, int max_gap, int release_steps) {
  const int n = static_cast<int>(score.size());
  std::vector<int> p(n, 0);
  bool state = false;
  for (int t = 0; t < n; ++t) {
    state = state ? score[t] >= off : score[t] >= on;
    p[t] = state;
  }
  // Runs as [begin, end) pairs.
  auto runs = [&]() {
    std::vector<std::pair<int, int>> r;
    for (int t = 0; t < n; ++t) {
      if (!p[t]) continue;
      int e = t;
      while (e < n && p[e]) ++e;
      r.push_back({t, e});
      t = e;
    }
    return r;
  };
  std::vector<std::pair<int, int>> r = runs();
  for (size_t k = 1; k < r.size(); ++k)
    if (r[k].first - r[k - 1].second <= max_gap)
      std::fill(p.begin() + r[k - 1].second, p.begin() + r[k].first, 1);
  r = runs();
  for (const auto& [b, e] : r)
    if (e - b < min_steps) std::fill(p.begin() + b, p.begin() + e, 0);
  r = runs();
  for (const auto& [b, e] : r)
    std::fill(p.begin() + e, p.begin() + std::min(n, e + release_steps), 1);
  return p;
}

std::vector<int> SampledLabels(const Eigen::MatrixXd& sample_score, double on, double off,
                               const SampleRule& rule) {
  const int n = static_cast<int>(sample_score.rows()), k = static_cast<int>(sample_score.cols());
  // Row-major: sample i of step t is entry t K + i, in time order.
  Eigen::VectorXd flat(static_cast<Eigen::Index>(n) * k);
  for (int t = 0; t < n; ++t)
    for (int i = 0; i < k; ++i) flat[t * k + i] = sample_score(t, i);
  // Runs of the hysteresis (gaps closed, short ones dropped), each trimmed, then padded.
  const std::vector<int> runs = HysteresisLabels(flat, on, off, rule.min_run, rule.max_gap, 0);
  const int total = static_cast<int>(runs.size());
  std::vector<int> on_samples(total, 0);
  for (int s = 0; s < total; ++s) {
    if (!runs[s]) continue;
    int e = s;
    while (e < total && runs[e]) ++e;
    const int end = std::max(s + 1, e - rule.trim_after);  // [s, end) is kept
    std::fill(on_samples.begin() + std::max(0, s - rule.pad_before),
              on_samples.begin() + std::min(total, end + rule.pad_after), 1);
    s = e;
  }
  std::vector<int> p(n, 0);
  for (int t = 0; t < n; ++t)
    for (int i = 0; i < k; ++i) p[t] = p[t] || on_samples[t * k + i];
  return p;
}

RobustLabels LabelRobust(const EffortTrace& trace, const RobustLabellerModel& labeller,
                         const Pr2Model& model) {
  std::string error;
  if (!labeller.IsValid(&error)) throw std::invalid_argument("RobustLabellerModel: " + error);
  ValidateTrace(trace);
  const int samples = labeller.sample_rule.samples;
  if (samples > 1 && trace.samples() != samples)
    throw std::invalid_argument(
        "LabelRobust: the trace carries " + std::to_string(trace.samples()) +
        " effort samples per step, the labeller was calibrated on " + std::to_string(samples));
  if (labeller.features.gravity &&
      std::abs(model.options().torso_lift - labeller.torso_lift) > 1e-9)
    throw std::invalid_argument("LabelRobust: the labeller was calibrated at torso_lift = " +
                                core::NumberText(labeller.torso_lift) + " m, the model has " +
                                core::NumberText(model.options().torso_lift) + " m");
  RobustLabels out;
  out.sample_score.resize(trace.steps(), samples);
  for (int i = 1; i <= samples; ++i) {
    const bool own = i == samples;  // the step's own sample: the model's main weights
    const EffortTrace at = AtSample(trace, i, samples);
    const Signals s = ComputeSignals(at, model, labeller.features.gravity, labeller.force,
                                     labeller.settle_error, labeller.settle_steps);
    const Eigen::MatrixXd& weights = own ? labeller.weights : labeller.sample_weights[i - 1];
    const Eigen::VectorXd& sigma = own ? labeller.sigma : labeller.sample_sigma[i - 1];
    Eigen::MatrixXd residual =
        Residuals(at, s, labeller.features, weights, labeller.subtract_trace_median);
    Eigen::MatrixXd force_residual;
    Eigen::VectorXd force_sigma;
    if (labeller.force.enabled) {
      force_residual =
          ForceResiduals(at, s, labeller.features, labeller.force,
                         own ? labeller.force_weights : labeller.sample_force_weights[i - 1],
                         labeller.subtract_trace_median);
      force_sigma = own ? labeller.force_sigma : labeller.sample_force_sigma[i - 1];
    }
    out.sample_score.col(i - 1) = CombinedScores(residual, sigma, force_residual, force_sigma,
                                                 labeller.joint_channel, s.settling);
    if (own) {
      out.residual = std::move(residual);
      out.force_residual = std::move(force_residual);
      out.settling = s.settling;
    }
  }
  out.score = out.sample_score.rowwise().maxCoeff();
  out.p = ApplyLabelRule(out.sample_score, labeller.on_threshold, labeller.off_threshold,
                         labeller.min_steps, labeller.max_gap, labeller.release_steps,
                         labeller.sample_rule);
  return out;
}

// ---------------------------------------------------------------- JSON
namespace {

[[noreturn]] void JsonFail(const std::string& field, const std::string& what) {
  throw std::runtime_error("robust labeller JSON: field '" + field + "': " + what);
}

void CheckKeys(const json& j, const std::string& where, const std::set<std::string>& allowed) {
  if (!j.is_object()) JsonFail(where.empty() ? "(top)" : where, "must be an object");
  for (const auto& [k, v] : j.items())
    if (!allowed.count(k)) JsonFail(where.empty() ? k : where + "." + k, "unknown key");
  for (const auto& k : allowed)
    if (!j.contains(k)) JsonFail(where.empty() ? k : where + "." + k, "missing");
}

double GetNumber(const json& j, const std::string& key, const std::string& where) {
  const json& v = j.at(key);
  if (!v.is_number()) JsonFail(where + key, "must be a number");
  return v.get<double>();
}
long long GetInt(const json& j, const std::string& key, const std::string& where) {
  const json& v = j.at(key);
  if (!v.is_number_integer()) JsonFail(where + key, "must be an integer");
  return v.get<long long>();
}
bool GetBool(const json& j, const std::string& key, const std::string& where) {
  const json& v = j.at(key);
  if (!v.is_boolean()) JsonFail(where + key, "must be true or false");
  return v.get<bool>();
}
Eigen::VectorXd GetVector(const json& v, const std::string& field, int size) {
  if (!v.is_array() || static_cast<int>(v.size()) != size)
    JsonFail(field, "must be an array of " + std::to_string(size) + " numbers");
  Eigen::VectorXd out(size);
  for (int i = 0; i < size; ++i) {
    if (!v[i].is_number()) JsonFail(field + "[" + std::to_string(i) + "]", "must be a number");
    out[i] = v[i].get<double>();
  }
  return out;
}

json MatrixJson(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}
json VectorJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}
Eigen::MatrixXd GetMatrix(const json& v, const std::string& field, int rows, int cols) {
  if (!v.is_array() || static_cast<int>(v.size()) != rows)
    JsonFail(field, "must be an array of " + std::to_string(rows) + " rows");
  Eigen::MatrixXd out(rows, cols);
  for (int r = 0; r < rows; ++r)
    out.row(r) = GetVector(v[r], field + "[" + std::to_string(r) + "]", cols).transpose();
  return out;
}

// The optional "samples" object of a labeller with samples inside the step (absent: K = 1).
void ReadSamples(const json& j, RobustLabellerModel* m) {
  CheckKeys(j, "samples",
            {"samples", "min_run", "max_gap", "pad_before", "pad_after", "trim_after", "weights",
             "sigma", "force_weights", "force_sigma"});
  SampleRule& rule = m->sample_rule;
  rule.samples = static_cast<int>(GetInt(j, "samples", "samples."));
  rule.min_run = static_cast<int>(GetInt(j, "min_run", "samples."));
  rule.max_gap = static_cast<int>(GetInt(j, "max_gap", "samples."));
  rule.pad_before = static_cast<int>(GetInt(j, "pad_before", "samples."));
  rule.pad_after = static_cast<int>(GetInt(j, "pad_after", "samples."));
  rule.trim_after = static_cast<int>(GetInt(j, "trim_after", "samples."));
  std::string error;
  if (!rule.IsValid(&error)) JsonFail("samples", error);
  if (rule.samples < 2) JsonFail("samples.samples", "must be >= 2 (1 is written without it)");
  const int extra = rule.samples - 1, fextra = m->force.enabled ? extra : 0;
  for (const auto& [key, count] :
       {std::pair{"weights", extra}, std::pair{"sigma", extra}, std::pair{"force_weights", fextra},
        std::pair{"force_sigma", fextra}})
    if (!j[key].is_array() || static_cast<int>(j[key].size()) != count)
      JsonFail(std::string("samples.") + key,
               "must be an array of " + std::to_string(count) + " entries");
  for (int i = 0; i < extra; ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    m->sample_weights.push_back(GetMatrix(j["weights"][i], "samples.weights" + at, kNumArmJoints,
                                          static_cast<int>(m->weights.cols())));
    m->sample_sigma.push_back(GetVector(j["sigma"][i], "samples.sigma" + at, kNumArmJoints));
    if (m->force.enabled) {
      m->sample_force_weights.push_back(GetMatrix(j["force_weights"][i],
                                                  "samples.force_weights" + at, 3,
                                                  static_cast<int>(m->force_weights.cols())));
      m->sample_force_sigma.push_back(
          GetVector(j["force_sigma"][i], "samples.force_sigma" + at, 3));
    }
  }
}

constexpr const char* kFormat = "assistopt.washing.robust_labeller";
// 2: the force channel and the settling rule (a version-1 file predates them: re-calibrate).
constexpr int kVersion = 2;

}  // namespace

std::string RobustLabellerToJson(const RobustLabellerModel& m) {
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["features"] = {{"gravity", m.features.gravity},
                   {"friction", m.features.friction},
                   {"command_lags", m.features.command_lags},
                   {"arm_coupling", m.features.arm_coupling},
                   {"tracking_error", m.features.tracking_error}};
  j["torso_lift"] = m.torso_lift;
  j["subtract_trace_median"] = m.subtract_trace_median;
  j["weights"] = MatrixJson(m.weights);
  j["sigma"] = VectorJson(m.sigma);
  j["joint_channel"] = m.joint_channel;
  j["force"] = {{"enabled", m.force.enabled},
                {"command_positions", m.force.command_positions},
                {"damping", m.force.damping},
                {"weights", MatrixJson(m.force_weights)},
                {"sigma", VectorJson(m.force_sigma)}};
  j["settle_error"] = m.settle_error;
  j["settle_steps"] = m.settle_steps;
  j["on_threshold"] = m.on_threshold;
  j["off_threshold"] = m.off_threshold;
  j["min_steps"] = m.min_steps;
  j["max_gap"] = m.max_gap;
  j["release_steps"] = m.release_steps;
  if (m.sample_rule.samples > 1) {
    json weights = json::array(), sigma = json::array(), fweights = json::array(),
         fsigma = json::array();
    for (size_t i = 0; i < m.sample_weights.size(); ++i) {
      weights.push_back(MatrixJson(m.sample_weights[i]));
      sigma.push_back(VectorJson(m.sample_sigma[i]));
      if (m.force.enabled) {
        fweights.push_back(MatrixJson(m.sample_force_weights[i]));
        fsigma.push_back(VectorJson(m.sample_force_sigma[i]));
      }
    }
    j["samples"] = {{"samples", m.sample_rule.samples},
                    {"min_run", m.sample_rule.min_run},
                    {"max_gap", m.sample_rule.max_gap},
                    {"pad_before", m.sample_rule.pad_before},
                    {"pad_after", m.sample_rule.pad_after},
                    {"trim_after", m.sample_rule.trim_after},
                    {"weights", weights},
                    {"sigma", sigma},
                    {"force_weights", fweights},
                    {"force_sigma", fsigma}};
  }
  j["calibration"] = {{"traces", m.calibration_traces},
                      {"steps", m.calibration_steps},
                      {"quantile", m.calibration_quantile},
                      {"score_quantile", m.calibration_score_quantile}};
  return j.dump(2);
}

RobustLabellerModel RobustLabellerFromJson(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("robust labeller JSON: parse error: ") + e.what());
  }
  json samples;  // optional: only a labeller with samples inside the step has it
  if (j.is_object() && j.contains("samples")) {
    samples = j["samples"];
    j.erase("samples");
  }
  CheckKeys(j, "",
            {"format", "version", "features", "torso_lift", "subtract_trace_median", "weights",
             "sigma", "joint_channel", "force", "settle_error", "settle_steps", "on_threshold",
             "off_threshold", "min_steps", "max_gap", "release_steps", "calibration"});
  if (!j["format"].is_string() || j["format"] != kFormat)
    JsonFail("format", std::string("must be \"") + kFormat + "\"");
  if (GetInt(j, "version", "") != kVersion)
    JsonFail("version", "must be " + std::to_string(kVersion) +
                            " (an older file predates the force channel: re-run the calibration)");
  RobustLabellerModel m;
  const json& f = j["features"];
  CheckKeys(f, "features",
            {"gravity", "friction", "command_lags", "arm_coupling", "tracking_error"});
  m.features.gravity = GetBool(f, "gravity", "features.");
  m.features.friction = GetBool(f, "friction", "features.");
  m.features.command_lags = static_cast<int>(GetInt(f, "command_lags", "features."));
  m.features.arm_coupling = GetBool(f, "arm_coupling", "features.");
  m.features.tracking_error = GetBool(f, "tracking_error", "features.");
  std::string error;
  if (!m.features.IsValid(&error)) JsonFail("features", error);
  m.torso_lift = GetNumber(j, "torso_lift", "");
  m.subtract_trace_median = GetBool(j, "subtract_trace_median", "");
  m.weights = GetMatrix(j["weights"], "weights", kNumArmJoints, FeatureCount(m.features));
  m.sigma = GetVector(j["sigma"], "sigma", kNumArmJoints);
  m.joint_channel = GetBool(j, "joint_channel", "");
  const json& fc = j["force"];
  CheckKeys(fc, "force", {"enabled", "command_positions", "damping", "weights", "sigma"});
  m.force.enabled = GetBool(fc, "enabled", "force.");
  m.force.command_positions = GetBool(fc, "command_positions", "force.");
  m.force.damping = GetNumber(fc, "damping", "force.");
  if (!m.force.IsValid(&error)) JsonFail("force", error);
  const int frows = m.force.enabled ? 3 : 0;
  m.force_weights = GetMatrix(fc["weights"], "force.weights", frows,
                              frows ? ForceFeatureCount(m.features, m.force) : 0);
  m.force_sigma = GetVector(fc["sigma"], "force.sigma", frows);
  m.settle_error = GetNumber(j, "settle_error", "");
  m.settle_steps = static_cast<int>(GetInt(j, "settle_steps", ""));
  m.on_threshold = GetNumber(j, "on_threshold", "");
  m.off_threshold = GetNumber(j, "off_threshold", "");
  m.min_steps = static_cast<int>(GetInt(j, "min_steps", ""));
  m.max_gap = static_cast<int>(GetInt(j, "max_gap", ""));
  m.release_steps = static_cast<int>(GetInt(j, "release_steps", ""));
  const json& c = j["calibration"];
  CheckKeys(c, "calibration", {"traces", "steps", "quantile", "score_quantile"});
  m.calibration_traces = static_cast<int>(GetInt(c, "traces", "calibration."));
  m.calibration_steps = GetInt(c, "steps", "calibration.");
  m.calibration_quantile = GetNumber(c, "quantile", "calibration.");
  m.calibration_score_quantile = GetNumber(c, "score_quantile", "calibration.");
  if (!samples.is_null()) ReadSamples(samples, &m);
  if (!m.IsValid(&error)) throw std::runtime_error("robust labeller JSON: " + error);
  return m;
}

// ---------------------------------------------------------------- grading
LabelScores GradeLabels(const std::vector<std::vector<int>>& predicted,
                        const std::vector<std::vector<int>>& truth) {
  if (predicted.size() != truth.size())
    throw std::invalid_argument("GradeLabels: " + std::to_string(predicted.size()) +
                                " predicted episodes, " + std::to_string(truth.size()) + " truth");
  LabelScores s;
  std::vector<std::array<long long, 3>> per_episode;  // tp, fp, fn of each episode
  for (size_t e = 0; e < truth.size(); ++e) {
    const std::vector<int>& p = predicted[e];
    const std::vector<int>& y = truth[e];
    const long long tp_before = s.tp, fp_before = s.fp, fn_before = s.fn;
    const std::string where = "GradeLabels: episode " + std::to_string(e);
    if (p.size() != y.size())
      throw std::invalid_argument(where + ": " + std::to_string(p.size()) + " predicted steps, " +
                                  std::to_string(y.size()) + " truth");
    const int n = static_cast<int>(y.size());
    for (int t = 0; t < n; ++t) {
      if ((p[t] != 0 && p[t] != 1) || (y[t] != 0 && y[t] != 1))
        throw std::invalid_argument(where + ", step " + std::to_string(t) +
                                    ": labels must be 0 or 1");
      s.tp += p[t] && y[t];
      s.fp += p[t] && !y[t];
      s.fn += !p[t] && y[t];
      s.tn += !p[t] && !y[t];
    }
    for (int t = 0; t < n; ++t) {
      const bool before = t > 0 && y[t - 1], after = t + 1 < n && y[t + 1];
      if (p[t] && !y[t]) {
        (before ? s.fp_after : after ? s.fp_before : s.fp_apart) += 1;
      } else if (!p[t] && y[t]) {
        (!before && !after ? s.fn_single
         : !before         ? s.fn_first
         : !after          ? s.fn_last
                           : s.fn_inner) += 1;
      }
    }
    s.steps += n;
    // Runs of `a`; counts those overlapping a 1 of `b`.
    auto runs = [n](const std::vector<int>& a, const std::vector<int>& b, int* total, int* hit) {
      for (int t = 0; t < n; ++t) {
        if (!a[t]) continue;
        bool overlap = false;
        int end = t;
        for (; end < n && a[end]; ++end) overlap = overlap || b[end];
        ++*total;
        *hit += overlap;
        t = end;
      }
    };
    int runs_before = s.predicted_runs, predicted_hits = 0;
    runs(y, p, &s.pushes, &s.pushes_detected);
    runs(p, y, &s.predicted_runs, &predicted_hits);
    s.false_alarm_runs += (s.predicted_runs - runs_before) - predicted_hits;
    per_episode.push_back({s.tp - tp_before, s.fp - fp_before, s.fn - fn_before});
  }
  const auto ratio = [](long long num, long long den) {
    return den == 0 ? 1.0 : static_cast<double>(num) / den;
  };
  s.precision = ratio(s.tp, s.tp + s.fp);
  s.recall = ratio(s.tp, s.tp + s.fn);
  const auto f1_of = [&ratio](long long tp, long long fp, long long fn) {
    const double precision = ratio(tp, tp + fp), recall = ratio(tp, tp + fn);
    return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
  };
  s.f1 = f1_of(s.tp, s.fp, s.fn);
  s.push_detection_rate = ratio(s.pushes_detected, s.pushes);
  s.f1_lower = s.f1_upper = s.f1;
  if (per_episode.size() > 1) {
    core::Rng rng(20261224);
    std::vector<double> draws(1000);
    for (double& d : draws) {
      long long tp = 0, fp = 0, fn = 0;
      for (size_t k = 0; k < per_episode.size(); ++k) {
        const auto& c = per_episode[rng.Below(per_episode.size())];
        tp += c[0];
        fp += c[1];
        fn += c[2];
      }
      d = f1_of(tp, fp, fn);
    }
    s.f1_lower = core::SampleQuantile(draws, 0.025);
    s.f1_upper = core::SampleQuantile(std::move(draws), 0.975);
  }
  return s;
}

LabelScores GradeLabels(const std::vector<int>& predicted, const std::vector<int>& truth) {
  return GradeLabels(std::vector<std::vector<int>>{predicted},
                     std::vector<std::vector<int>>{truth});
}

}  // namespace assistopt::robot::washing
