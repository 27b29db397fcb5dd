// The learned controller on the game (paper section 3, Algorithm 1) behind the
// ControlSource seam: each step, u_ref = the goal direction times the nominal speed
// (s_ref is not set in the toy, paper 3.2), core::Controller decides u (one model or an
// ensemble acting as one controller), and the executed u is committed with the
// model's own prediction of p (no person during evaluation).
//
// Per step it reports the extras p_pred, control_ms, abort, and -grad_u p_pred at the
// executed u (neg_grad_p_x/y, the first model's assistance landscape: the toy2d.md
// diagnostic, see evaluate.h). The optimiser comes from the caller (core::Optimizer),
// so toy2d sees solvers only through core's interface.
#pragma once

#include <memory>
#include <vector>

#include "core/control_objective.h"
#include "core/controller.h"
#include "core/model.h"
#include "toy2d/control.h"
#include "toy2d/game.h"

namespace assistopt::toy2d {

class LearnedControl final : public ControlSource {
 public:
  // `optimizer` must not be null (No BP: core::NoOptimizer).
  LearnedControl(const std::vector<const core::AutoregressiveModel*>& models,
                 const GameConfig& game, const core::ControllerOptions& options,
                 std::unique_ptr<core::Optimizer> optimizer);

  Eigen::VectorXd Act(const Observation& s, int t, StepExtras* extras) override;
  void OnExecuted(const Eigen::VectorXd& u, double p, int t) override;

 private:
  GameConfig game_;
  std::unique_ptr<core::Optimizer> optimizer_;
  core::Controller controller_;
  core::ControlReferences refs_, none_;
  core::ControlObjective assistance_;  // L_p alone, for the landscape diagnostic
  int p_index_;
  Eigen::VectorXd s_;
  double p_prev_ = 0.0;
};

}  // namespace assistopt::toy2d
