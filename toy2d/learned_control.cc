#include "toy2d/learned_control.h"

namespace assistopt::toy2d {
namespace {

core::ControlObjectiveOptions AssistanceOnly() {
  core::ControlObjectiveOptions o;
  o.beta_s = 0.0;
  o.beta_u = 0.0;
  o.beta_p = 1.0;
  o.delta_window = false;
  return o;
}

}  // namespace

LearnedControl::LearnedControl(const std::vector<const core::AutoregressiveModel*>& models,
                               const GameConfig& game, const core::ControllerOptions& options,
                               std::unique_ptr<core::Optimizer> optimizer)
    : game_(game),
      optimizer_(std::move(optimizer)),
      controller_(models, game.ControlBox(), options, optimizer_.get()),
      refs_(core::ControlReferences::None(models.front()->layout())),
      none_(core::ControlReferences::None(models.front()->layout())),
      assistance_(*models.front(), AssistanceOnly()),
      p_index_(models.front()->layout().p_index()) {
  refs_.u_mask.setConstant(true);  // u_ref: the goal direction; s_ref is not set (paper 3.2)
}

Eigen::VectorXd LearnedControl::Act(const Observation& s, int t, StepExtras* extras) {
  s_ = s.AsVector();
  // u_ref: the unit direction to the goal times the nominal speed (paper 3.2).
  Eigen::VectorXd direction = (game_.goal() - s.agent).eval();
  const double distance = direction.norm();
  direction = distance > 1e-9 ? (direction / distance).eval() : Eigen::VectorXd::Zero(2);
  if (t == 0) controller_.Reset(direction * game_.nominal_speed);  // Algorithm 1 line 1: u_0
  refs_.u = direction * game_.nominal_speed;
  if (t == 0) p_prev_ = 0.0;
  const core::ControlDecision d = controller_.Decide(s_, refs_);
  // The diagnostic: grad_u BCE(p_pred, 0) = p_pred * grad_u logit, a positive
  // multiple of grad_u p_pred, at the control that is executed (an ensemble's
  // first model: the landscape of one model, comparable across conditions).
  assistance_.Reset(controller_.state(), s_, p_prev_, none_);
  double bce = 0.0;
  Eigen::Vector2d grad = Eigen::Vector2d::Zero();
  const bool evaluated = d.u.size() == 2 && assistance_.Evaluate(d.u.data(), &bce, grad.data());
  if (evaluated && grad.allFinite()) {
    (*extras)["neg_grad_p_x"] = -grad.x();
    (*extras)["neg_grad_p_y"] = -grad.y();
  }
  // What Commit feeds the first model with x_{t+1} when the decision runs
  // unchanged: its own prediction of p (the ensemble's mean for one model).
  p_prev_ = controller_.ensemble_size() > 1 && evaluated ? assistance_.LastPrediction()[p_index_]
                                                         : d.p_pred;
  (*extras)["p_pred"] = d.p_pred;
  (*extras)["control_ms"] = 1e3 * d.seconds;
  (*extras)["abort"] = d.abort ? 1.0 : 0.0;
  return d.u;
}

void LearnedControl::OnExecuted(const Eigen::VectorXd& u, double /*p*/, int /*t*/) {
  // No person during evaluation: the buffer keeps the predicted p (Algorithm 1 line 7).
  controller_.Commit(s_, u);
}

}  // namespace assistopt::toy2d
