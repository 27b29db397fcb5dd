#include "core/controller.h"

#include <chrono>
#include <stdexcept>

namespace assistopt::core {

bool ControllerOptions::IsValid(std::string* error) const {
  if (!objective.IsValid(error)) return false;
  if (optimize && !budget.IsValid(error)) return false;
  if (!(abort_threshold > 0.0 && abort_threshold <= 1.0)) {
    if (error) *error = "controller options: abort_threshold must be in (0, 1], got " + std::to_string(abort_threshold);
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
}  // namespace

Controller::Controller(const AutoregressiveModel& model, Box box, ControllerOptions options, Optimizer* optimizer)
    : model_(model),
      box_(std::move(box)),
      options_(options),
      optimizer_(optimizer),
      objective_(model, options.objective),
      prediction_(model, SingleStep(options.objective)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  if (!box_.IsValid(model.layout().u_dim(), &why)) throw std::invalid_argument("controller: " + why);
  if (options_.optimize && optimizer_ == nullptr) {
    throw std::invalid_argument("controller: an optimizer is required when optimize is true");
  }
  Reset(0.5 * (box_.lower + box_.upper));
}

void Controller::Reset(const Eigen::VectorXd& u0) {
  if (u0.size() != model_.layout().u_dim()) {
    throw std::invalid_argument("controller: u0 has " + std::to_string(u0.size()) + " entries, expected " +
                                std::to_string(model_.layout().u_dim()));
  }
  state_ = model_.InitialState();
  u_prev_ = u0;
  box_.Project(u_prev_);
  u_predicted_ = u_prev_;
  p_input_ = 0.0;
  window_.clear();
  steps_ = 0;
}

ControlDecision Controller::Decide(const Eigen::VectorXd& s, const ControlReferences& refs) {
  const auto start = std::chrono::steady_clock::now();
  ControlDecision d;
  const int u_dim = model_.layout().u_dim();
  const int H = options_.objective.horizon;
  d.u = options_.start == StartPoint::kPredicted ? u_predicted_ : u_prev_;
  box_.Project(d.u);
  if (options_.optimize) {
    objective_.Reset(state_, s, p_input_, refs, window_);
    // Horizon > 1: every future control starts from the same point.
    Eigen::VectorXd plan = d.u.replicate(H, 1);
    Box plan_box{box_.lower.replicate(H, 1), box_.upper.replicate(H, 1)};
    d.summary = optimizer_->Minimize(objective_, plan_box, options_.budget, &plan);
    // The solver contract says the plan is inside the box; enforce it anyway,
    // since what is commanded must respect the bounds whatever a solver does.
    plan_box.Project(plan);
    d.u = plan.head(u_dim);
  }
  // The prediction at the chosen control (the horizon-1 objective is already
  // set up for this state when it was optimised).
  ControlObjective& at_u = options_.optimize && H == 1 ? objective_ : prediction_;
  if (&at_u == &prediction_) prediction_.Reset(state_, s, p_input_, refs, window_);
  double cost = 0.0;
  at_u.Evaluate(d.u.data(), &cost, nullptr);
  d.x_pred = at_u.LastPrediction();
  d.p_pred = d.x_pred[model_.layout().p_index()];
  d.abort = d.p_pred >= options_.abort_threshold;
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

void Controller::Commit(const Eigen::VectorXd& s, const Eigen::VectorXd& u_executed, std::optional<double> p_observed) {
  const Layout& layout = model_.layout();
  if (s.size() != layout.s_dim() || u_executed.size() != layout.u_dim()) {
    throw std::invalid_argument("controller: Commit got a state of " + std::to_string(s.size()) +
                                " and a control of " + std::to_string(u_executed.size()) + " entries, expected " +
                                std::to_string(layout.s_dim()) + " and " + std::to_string(layout.u_dim()));
  }
  if (!s.allFinite() || !u_executed.allFinite()) {
    throw std::invalid_argument("controller: Commit got a non-finite state or control");
  }
  if (p_observed && !(*p_observed >= 0.0 && *p_observed <= 1.0)) {
    throw std::invalid_argument("controller: observed p must be in [0, 1], got " + std::to_string(*p_observed));
  }
  Eigen::VectorXd x(layout.dim());
  x.head(layout.s_dim()) = s;
  x.segment(layout.u().begin, layout.u_dim()) = u_executed;
  x[layout.p_index()] = p_observed.value_or(p_input_);
  Eigen::VectorXd y;
  LstmStep(model_.weights(), model_.ToInput(x), state_, &next_state_, &y);
  std::swap(state_, next_state_);
  // The prediction made from what really ran feeds the next step.
  const Eigen::VectorXd x_next = model_.FromOutput(y);
  window_.push_back(y);
  while (static_cast<int>(window_.size()) > std::max(1, options_.objective.max_delta)) window_.pop_front();
  u_prev_ = u_executed;
  u_predicted_ = x_next.segment(layout.u().begin, layout.u_dim());
  p_input_ = x_next[layout.p_index()];
  ++steps_;
}

ControlDecision Controller::Step(const Eigen::VectorXd& s, const ControlReferences& refs) {
  ControlDecision d = Decide(s, refs);
  Commit(s, d.u);
  return d;
}

}  // namespace assistopt::core
