#include "core/controller.h"

#include <chrono>
#include <stdexcept>

#include "core/message.h"

namespace assistopt::core {

bool ControllerOptions::IsValid(std::string* error) const {
  if (!objective.IsValid(error)) return false;
  if (!budget.IsValid(error)) return false;
  if (!(abort_threshold > 0.0 && abort_threshold <= 1.0)) {
    if (error)
      *error = "controller options: abort_threshold must be in (0, 1], got " +
               core::NumberText(abort_threshold);
    return false;
  }
  return true;
}

namespace {
ControlObjectiveOptions SingleStep(ControlObjectiveOptions o) {
  o.horizon = 1;
  o.p_constraint = false;
  return o;
}

std::vector<const AutoregressiveModel*> Checked(
    const std::vector<const AutoregressiveModel*>& models) {
  if (models.empty())
    throw std::invalid_argument("controller: the ensemble needs at least one model");
  for (const AutoregressiveModel* m : models) {
    if (m == nullptr) throw std::invalid_argument("controller: a null model in the ensemble");
    if (m->layout().dim() != models.front()->layout().dim() ||
        m->layout().u_dim() != models.front()->layout().u_dim()) {
      throw std::invalid_argument("controller: the ensemble's models have different layouts");
    }
  }
  return models;
}
}  // namespace

Controller::Member::Member(const AutoregressiveModel& m, const ControlObjectiveOptions& options)
    : model(&m), objective(m, options), prediction(m, SingleStep(options)) {}

bool Controller::MeanObjective::Evaluate(const double* u, double* cost, double* gradient) const {
  const int n = NumParameters();
  const double w = 1.0 / static_cast<double>(members_.size());
  if (members_.size() == 1) return members_.front().objective.Evaluate(u, cost, gradient);
  *cost = 0.0;
  Eigen::Map<Eigen::VectorXd> g(gradient, gradient ? n : 0);
  if (gradient) g.setZero();
  scratch_.resize(n);
  for (const Member& m : members_) {
    double c = 0.0;
    if (!m.objective.Evaluate(u, &c, gradient ? scratch_.data() : nullptr)) return false;
    *cost += w * c;
    if (gradient) g += w * scratch_;
  }
  return true;
}

bool Controller::MeanObjective::EvaluateConstraints(const double* u, double* values,
                                                    double* jacobian) const {
  if (members_.size() == 1)
    return members_.front().objective.EvaluateConstraints(u, values, jacobian);
  const int m_count = NumConstraints(), n = NumParameters();
  if (m_count == 0) return true;
  const double w = 1.0 / static_cast<double>(members_.size());
  Eigen::Map<Eigen::VectorXd> v(values, m_count);
  Eigen::Map<Eigen::VectorXd> jac(jacobian, jacobian ? m_count * n : 0);
  v.setZero();
  if (jacobian) jac.setZero();
  scratch_.resize(m_count);
  scratch_jacobian_.resize(static_cast<Eigen::Index>(m_count) * n);
  for (const Member& m : members_) {
    if (!m.objective.EvaluateConstraints(u, scratch_.data(),
                                         jacobian ? scratch_jacobian_.data() : nullptr)) {
      return false;
    }
    v += w * scratch_;
    if (jacobian) jac += w * scratch_jacobian_;
  }
  return true;
}

Controller::Controller(const AutoregressiveModel& model, Box box, ControllerOptions options,
                       Optimizer* optimizer)
    : Controller(std::vector<const AutoregressiveModel*>{&model}, std::move(box), options,
                 optimizer) {}

Controller::Controller(const std::vector<const AutoregressiveModel*>& models, Box box,
                       ControllerOptions options, Optimizer* optimizer)
    : box_(std::move(box)), options_(options), optimizer_(optimizer) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  for (const AutoregressiveModel* m : Checked(models))
    members_.emplace_back(*m, options_.objective);
  if (!box_.IsValid(layout().u_dim(), &why)) throw std::invalid_argument("controller: " + why);
  const int H = options_.objective.horizon;
  plan_box_ = Box{box_.lower.replicate(H, 1), box_.upper.replicate(H, 1)};
  if (optimizer_ == nullptr) {
    throw std::invalid_argument(
        "controller: an optimizer is required (No BP is core::NoOptimizer, solver 'none')");
  }
  Reset(0.5 * (box_.lower + box_.upper));
}

void Controller::Reset(const Eigen::VectorXd& u0) {
  if (u0.size() != layout().u_dim()) {
    throw std::invalid_argument("controller: u0 has " + std::to_string(u0.size()) +
                                " entries, expected " + std::to_string(layout().u_dim()));
  }
  u_prev_ = u0;
  box_.Project(u_prev_);
  for (Member& m : members_) {
    m.state = m.model->InitialState();
    m.u_predicted = u_prev_;
    m.p_input = 0.0;
    m.window.clear();
  }
  steps_ = 0;
}

ControlDecision Controller::Decide(const Eigen::VectorXd& s, const ControlReferences& refs) {
  const auto start = std::chrono::steady_clock::now();
  ControlDecision d;
  const int u_dim = layout().u_dim();
  const int H = options_.objective.horizon;
  if (options_.start == StartPoint::kPredicted) {
    d.u = members_.front().u_predicted;
    for (size_t i = 1; i < members_.size(); ++i) d.u += members_[i].u_predicted;
    d.u /= static_cast<double>(members_.size());
  } else {
    d.u = u_prev_;
  }
  box_.Project(d.u);
  for (Member& m : members_) m.objective.Reset(m.state, s, m.p_input, refs, m.window);
  // Horizon > 1: every future control starts from the same point.
  plan_ = d.u.replicate(H, 1);
  const MeanObjective mean(members_);
  d.summary = optimizer_->Minimize(mean, plan_box_, options_.budget, &plan_);
  // The solver contract says the plan is inside the box; enforce it anyway,
  // since what is commanded must respect the bounds whatever a solver does.
  plan_box_.Project(plan_);
  d.u = plan_.head(u_dim);
  // The prediction at the chosen control (the horizon-1 objective is already
  // set up for this state), averaged over the members.
  const bool reuse = H == 1;
  for (Member& m : members_) {
    ControlObjective& at_u = reuse ? m.objective : m.prediction;
    if (!reuse) at_u.Reset(m.state, s, m.p_input, refs, m.window);
    double cost = 0.0;
    at_u.Evaluate(d.u.data(), &cost, nullptr);
    if (d.x_pred.size() == 0) {
      d.x_pred = at_u.LastPrediction();
    } else {
      d.x_pred += at_u.LastPrediction();
    }
  }
  if (members_.size() > 1) d.x_pred /= static_cast<double>(members_.size());
  d.p_pred = d.x_pred[layout().p_index()];
  d.abort = d.p_pred >= options_.abort_threshold;
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

void Controller::Commit(const Eigen::VectorXd& s, const Eigen::VectorXd& u_executed,
                        std::optional<double> p_observed) {
  const Layout& lay = layout();
  if (s.size() != lay.s_dim() || u_executed.size() != lay.u_dim()) {
    throw std::invalid_argument("controller: Commit got a state of " + std::to_string(s.size()) +
                                " and a control of " + std::to_string(u_executed.size()) +
                                " entries, expected " + std::to_string(lay.s_dim()) + " and " +
                                std::to_string(lay.u_dim()));
  }
  if (!s.allFinite() || !u_executed.allFinite()) {
    throw std::invalid_argument("controller: Commit got a non-finite state or control");
  }
  if (p_observed && !(*p_observed >= 0.0 && *p_observed <= 1.0)) {
    throw std::invalid_argument("controller: observed p must be in [0, 1], got " +
                                core::NumberText(*p_observed));
  }
  Eigen::VectorXd x(lay.dim());
  x.head(lay.s_dim()) = s;
  x.segment(lay.u().begin, lay.u_dim()) = u_executed;
  for (Member& m : members_) {
    x[lay.p_index()] = p_observed.value_or(m.p_input);
    Eigen::VectorXd y;
    LstmStep(m.model->weights(), m.model->ToInput(x), m.state, &m.next_state, &y);
    std::swap(m.state, m.next_state);
    // The prediction made from what really ran feeds the next step.
    const Eigen::VectorXd x_next = m.model->FromOutput(y);
    m.window.push_back(y);
    while (static_cast<int>(m.window.size()) > std::max(1, options_.objective.max_delta))
      m.window.pop_front();
    m.u_predicted = x_next.segment(lay.u().begin, lay.u_dim());
    m.p_input = x_next[lay.p_index()];
  }
  u_prev_ = u_executed;
  ++steps_;
}

ControlDecision Controller::Step(const Eigen::VectorXd& s, const ControlReferences& refs) {
  ControlDecision d = Decide(s, refs);
  Commit(s, d.u);
  return d;
}

}  // namespace assistopt::core
