// Action execution (paper Algorithms 1 and 2).
//
// Each step t: the model has consumed the buffer x_1..x_{t-1} (its LSTM state is
// kept). Given the observed s_t, the control u_t is optimised from a start point
// (the model's own prediction of u_t, or the previous executed u) by an
// Optimizer on the ControlObjective, always inside the box u_min <= u <= u_max.
// The predicted assistance p_{t+1} is returned with an abort flag when it
// reaches the threshold (paper: 0.8). Committing (s_t, u_t, p_t) advances the
// LSTM state by one step, so the cost of a step does not grow with t.
//
// Choices the paper leaves open (documented in docs/method.md): the p fed with
// x_t is the model's prediction of p_t from the previous step (p_1 = 0); the
// No-BP condition executes the start point without optimising.
//
// An ensemble (not in the paper): several models trained on the same data with
// different seeds, each keeping its own LSTM state, buffer and predictions. The
// control is optimised on the mean of their objectives (so a direction only one
// model believes in counts a 1/N share), starts from the mean of their predicted
// controls, and p_pred / x_pred are the members' means. One model is the
// paper's controller exactly.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/control_objective.h"
#include "core/model.h"
#include "core/optimizer.h"

namespace assistopt::core {

enum class StartPoint {
  kPredicted,  // the model's prediction of u_t (paper Algorithm 2 input u_{t-1})
  kPrevious,   // the previously executed control
};

struct ControllerOptions {
  ControlObjectiveOptions objective;
  Budget budget;                 // paper C_iter^test = 5 iterations
  double abort_threshold = 0.8;  // paper: abort when p_pred >= 0.8
  StartPoint start = StartPoint::kPredicted;

  bool IsValid(std::string* error) const;
};

struct ControlDecision {
  Eigen::VectorXd u;       // the control to execute, inside the box
  double p_pred = 0.0;     // predicted assistance rate p_{t+1} at u
  Eigen::VectorXd x_pred;  // predicted x_{t+1}, physical units
  bool abort = false;      // p_pred >= abort_threshold
  Summary summary;         // the solver's report ("none" for No BP)
  double seconds = 0.0;    // wall time of Decide
};

class Controller {
 public:
  // `optimizer` must not be null; "No BP" (execute the start point) is core::NoOptimizer,
  // the registry's `none`. The model and optimizer must outlive the controller. Throws on
  // invalid options, a null optimizer or a bad box.
  Controller(const AutoregressiveModel& model, Box box, ControllerOptions options,
             Optimizer* optimizer);
  // The ensemble of `models` (at least one, all with the same layout; each must
  // outlive the controller).
  Controller(const std::vector<const AutoregressiveModel*>& models, Box box,
             ControllerOptions options, Optimizer* optimizer);

  // Algorithm 1 lines 1-2: the initial control u_0 (projected into the box),
  // p_0 = 0, an empty buffer.
  void Reset(const Eigen::VectorXd& u0);

  // Algorithm 2 for the current state s_t. Does not change the buffer.
  ControlDecision Decide(const Eigen::VectorXd& s, const ControlReferences& refs);

  // Algorithm 1 line 7: store x_t = (s_t, u_executed, p_t) and advance the model.
  // `u_executed` is what really ran (a human may have overridden the decision);
  // `p_observed`, when given, replaces the predicted p_t (a person's label).
  void Commit(const Eigen::VectorXd& s, const Eigen::VectorXd& u_executed,
              std::optional<double> p_observed = std::nullopt);

  // Decide, then Commit the decision.
  ControlDecision Step(const Eigen::VectorXd& s, const ControlReferences& refs);

  int steps() const { return steps_; }
  const Box& box() const { return box_; }
  const ControllerOptions& options() const { return options_; }
  // The first member's state (the only one without an ensemble).
  const LstmState& state() const { return members_.front().state; }
  int ensemble_size() const { return static_cast<int>(members_.size()); }

 private:
  // One model of the ensemble with everything it has seen and predicted.
  struct Member {
    Member(const AutoregressiveModel& m, const ControlObjectiveOptions& options);
    const AutoregressiveModel* model;
    ControlObjective objective;
    ControlObjective prediction;  // horizon-1 twin used to predict at the chosen u
    LstmState state, next_state;
    Eigen::VectorXd u_predicted;  // its prediction of the next control
    double p_input = 0.0;         // p fed with the next x_t (its own prediction)
    PredictionWindow window;
  };
  // The mean of the members' objectives (and constraints).
  class MeanObjective final : public DifferentiableFunction {
   public:
    explicit MeanObjective(const std::vector<Member>& members) : members_(members) {}
    int NumParameters() const override { return members_.front().objective.NumParameters(); }
    bool Evaluate(const double* u, double* cost, double* gradient) const override;
    int NumConstraints() const override { return members_.front().objective.NumConstraints(); }
    bool EvaluateConstraints(const double* u, double* values, double* jacobian) const override;

   private:
    const std::vector<Member>& members_;
    mutable Eigen::VectorXd scratch_, scratch_jacobian_;
  };

  const Layout& layout() const { return members_.front().model->layout(); }

  std::vector<Member> members_;
  Box box_;
  Box plan_box_;          // box_ for every horizon step (the solver's box)
  Eigen::VectorXd plan_;  // the solver's point, reused between decisions
  ControllerOptions options_;
  Optimizer* optimizer_;
  Eigen::VectorXd u_prev_;  // last executed control
  int steps_ = 0;
};

}  // namespace assistopt::core
