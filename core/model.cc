#include "core/model.h"

#include <stdexcept>

#include "core/random.h"

namespace assistopt::core {

namespace {
LstmShape ShapeFor(const Layout& layout, int hidden) {
  return {layout.dim(), hidden, layout.dim()};
}
}  // namespace

AutoregressiveModel::AutoregressiveModel(Layout layout, Normalizer normalizer, int hidden,
                                         uint64_t seed)
    : layout_(std::move(layout)),
      normalizer_(std::move(normalizer)),
      weights_(ShapeFor(layout_, hidden)) {
  if (hidden <= 0)
    throw std::invalid_argument("model: hidden size must be positive, got " +
                                std::to_string(hidden));
  if (normalizer_.dim() != layout_.dim()) {
    throw std::invalid_argument("model: normalizer has " + std::to_string(normalizer_.dim()) +
                                " dimensions, layout has " + std::to_string(layout_.dim()));
  }
  Rng rng(seed);
  weights_.InitializeUniform(rng);
}

AutoregressiveModel::AutoregressiveModel(Layout layout, Normalizer normalizer, LstmWeights weights)
    : layout_(std::move(layout)), normalizer_(std::move(normalizer)), weights_(std::move(weights)) {
  const LstmShape& s = weights_.shape();
  if (s.input != layout_.dim() || s.output != layout_.dim() || normalizer_.dim() != layout_.dim()) {
    throw std::invalid_argument("model: weights are " + std::to_string(s.input) + "->" +
                                std::to_string(s.output) + ", layout has " +
                                std::to_string(layout_.dim()) + " dimensions");
  }
}

Eigen::VectorXd AutoregressiveModel::FromOutput(const Eigen::VectorXd& y) const {
  Eigen::VectorXd x = normalizer_.Denormalize(y);
  const int p = layout_.p_index();
  x[p] = Sigmoid(y[p]);
  return x;
}

void AutoregressiveModel::Step(const LstmState& in, const Eigen::VectorXd& x, LstmState* out,
                               Eigen::VectorXd* x_next) const {
  if (x.size() != dim() || in.h.size() != hidden() || in.c.size() != hidden()) {
    throw std::invalid_argument("model: Step got x of " + std::to_string(x.size()) +
                                " entries and a state of " + std::to_string(in.h.size()) +
                                ", expected " + std::to_string(dim()) + " and " +
                                std::to_string(hidden()));
  }
  Eigen::VectorXd y;
  LstmStep(weights_, ToInput(x), in, out, &y);
  if (x_next) *x_next = FromOutput(y);
}

StepMatrix AutoregressiveModel::PredictSequence(const StepMatrix& x) const {
  if (x.cols() != dim()) {
    throw std::invalid_argument("model: sequence has " + std::to_string(x.cols()) +
                                " columns, layout has " + std::to_string(dim()) + " (" +
                                layout_.Describe() + ")");
  }
  StepMatrix out(x.rows(), x.cols());
  LstmState state = InitialState(), next;
  Eigen::VectorXd pred;
  for (Eigen::Index t = 0; t < x.rows(); ++t) {
    Step(state, x.row(t).transpose(), &next, &pred);
    out.row(t) = pred.transpose();
    std::swap(state, next);
  }
  return out;
}

}  // namespace assistopt::core
