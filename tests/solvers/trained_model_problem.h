// The harness problem "objective of a small trained model": an
// AutoregressiveModel (LSTM, hidden 8) trained briefly on a synthetic system
// (position += 0.2 u, p = 1 past x = 1), and its ControlObjective at one time
// step. Its optimum is found by a dense grid over the 2-d control box, refined
// around the best cell: the reference every solver is checked against.
#pragma once

#include <cmath>
#include <memory>

#include "core/control_objective.h"
#include "core/model.h"
#include "core/trainer.h"
#include "solvers/testing/problems.h"
#include "tests/core/test_util.h"  // the synthetic system the core tests learn too

namespace assistopt::solvers::testing {

struct TrainedModelObjective {
  std::unique_ptr<core::AutoregressiveModel> model;
  std::shared_ptr<core::ControlObjective> objective;
};

// Trains once per process (about a second) and returns the objective at a
// state after a short history, with references s_ref = (1.4, 0.2), u_ref = 0.
inline TrainedModelObjective MakeTrainedModelObjective(bool p_constraint = false,
                                                       double p_max = 0.5) {
  static const core::AutoregressiveModel trained = [] {
    core::TrainerOptions options;
    options.hidden = 8;
    options.epochs = 40;
    options.adam.learning_rate = 1e-2;
    options.validation_fraction = 0.0;
    options.seed = 3;
    return core::Trainer(options).Train(core::testing::SyntheticDataset(24, 30, 5)).model;
  }();
  TrainedModelObjective out;
  out.model = std::make_unique<core::AutoregressiveModel>(trained);
  core::ControlObjectiveOptions options;
  options.beta_u = 0.1;
  options.delta_window = false;
  options.p_constraint = p_constraint;
  options.p_max = p_max;
  out.objective = std::make_shared<core::ControlObjective>(*out.model, options);
  const core::Layout& layout = out.model->layout();
  core::LstmState state = out.model->InitialState();
  Eigen::VectorXd x(layout.dim()), next;
  for (int t = 0; t < 3; ++t) {
    x << 0.2 * t, 0.1, 1.0, 0.0, 0.0;
    core::LstmState s;
    out.model->Step(state, x, &s, &next);
    state = s;
  }
  core::ControlReferences refs = core::ControlReferences::None(layout);
  refs.s << 1.4, 0.2;
  refs.s_mask.setConstant(true);
  refs.u.setZero();
  refs.u_mask.setConstant(true);
  Eigen::VectorXd s(2);
  s << 0.6, 0.1;
  out.objective->Reset(state, s, 0.0, refs);
  return out;
}

// min f over the box (and c(u) <= 0 where f has constraints) by a 201 x 201
// grid, then a 101 x 101 grid over the best cell's neighbours.
inline double GridMinimum(const core::DifferentiableFunction& f, const core::Box& box,
                          Eigen::VectorXd* argmin) {
  Eigen::VectorXd c(f.NumConstraints());
  double best = HUGE_VAL;
  Eigen::VectorXd u(2), lo = box.lower, hi = box.upper;
  for (int pass = 0; pass < 2; ++pass) {
    const int m = pass == 0 ? 201 : 101;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        u << lo[0] + (hi[0] - lo[0]) * i / (m - 1), lo[1] + (hi[1] - lo[1]) * j / (m - 1);
        double cost = 0.0;
        if (f.NumConstraints() > 0 &&
            (!f.EvaluateConstraints(u.data(), c.data(), nullptr) || c.maxCoeff() > 0.0)) {
          continue;
        }
        if (f.Evaluate(u.data(), &cost, nullptr) && cost < best) {
          best = cost;
          *argmin = u;
        }
      }
    }
    const Eigen::VectorXd cell = (hi - lo) / 200.0;
    lo = (*argmin - cell).cwiseMax(box.lower);
    hi = (*argmin + cell).cwiseMin(box.upper);
  }
  return best;
}

inline Problem TrainedModelProblem() {
  static const TrainedModelObjective model = MakeTrainedModelObjective();
  Problem p{"trained_model",  model.objective,   MakeBox(2, -1.0, 1.0),
            Constant(2, 0.0), Eigen::VectorXd(), 0.0};
  static Eigen::VectorXd argmin;
  static const double f_star = GridMinimum(*model.objective, p.box, &argmin);
  p.optimum = Eigen::VectorXd();  // compared by cost: the grid locates u* only to 1e-4
  p.optimal_cost = f_star;
  return p;
}

// The same objective with the assistance rate as a hard constraint,
// p_pred(u) <= p_max, p_max = 0.8 x the p at the unconstrained optimum: active.
inline Problem TrainedModelConstrainedProblem() {
  static const double p_max = [] {
    const Problem free = TrainedModelProblem();
    Eigen::VectorXd argmin;
    GridMinimum(*free.function, free.box, &argmin);
    const auto& objective = static_cast<const core::ControlObjective&>(*free.function);
    double cost = 0.0;
    objective.Evaluate(argmin.data(), &cost, nullptr);
    return 0.8 * objective.LastAssistance()[0];
  }();
  static const TrainedModelObjective model = MakeTrainedModelObjective(true, p_max);
  Problem p{"trained_model_p_max", model.objective,   MakeBox(2, -1.0, 1.0),
            Constant(2, 0.0),      Eigen::VectorXd(), 0.0};
  static Eigen::VectorXd argmin;
  static const double f_star = GridMinimum(*model.objective, p.box, &argmin);
  p.optimal_cost = f_star;
  return p;
}

}  // namespace assistopt::solvers::testing
