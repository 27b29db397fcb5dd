// The learned autoregressive model x_{t+1} = f(x_{1:t} | W_f) (paper eq. 1):
// a Normalizer, an LSTM with a linear head, and the Layout that says which
// outputs are s, u and p. Inputs and outputs of the LSTM are normalised; the
// p output is a logit (p = sigmoid(logit)). The public functions speak physical
// units; the *Normalized ones are for the trainer and the control objective.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>

#include "core/episode.h"
#include "core/layout.h"
#include "core/lstm.h"
#include "core/normalizer.h"

namespace assistopt::core {

class AutoregressiveModel {
 public:
  // A freshly initialised model (PyTorch-style uniform weights from `seed`).
  AutoregressiveModel(Layout layout, Normalizer normalizer, int hidden, uint64_t seed);
  // A model with given weights; throws std::invalid_argument on a size mismatch.
  AutoregressiveModel(Layout layout, Normalizer normalizer, LstmWeights weights);

  const Layout& layout() const { return layout_; }
  const Normalizer& normalizer() const { return normalizer_; }
  const LstmWeights& weights() const { return weights_; }
  LstmWeights& mutable_weights() { return weights_; }
  int hidden() const { return weights_.shape().hidden; }
  int dim() const { return layout_.dim(); }

  // Free-form facts saved with the model (training options, seed, data, ...).
  std::map<std::string, std::string>& metadata() { return metadata_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

  // Physical x -> LSTM input (p is passed through unchanged).
  Eigen::VectorXd ToInput(const Eigen::VectorXd& x) const { return normalizer_.Normalize(x); }
  // LSTM output (normalised s, u and the p logit) -> physical prediction with p in (0, 1).
  Eigen::VectorXd FromOutput(const Eigen::VectorXd& y) const;

  // One step: feeds x_t (physical) to the LSTM from `in`, leaves the new state in
  // `out` and the prediction of x_{t+1} (physical) in `x_next`.
  void Step(const LstmState& in, const Eigen::VectorXd& x, LstmState* out,
            Eigen::VectorXd* x_next) const;

  // Row t of the result is the prediction of x_{t+1} from x_1..x_t.
  StepMatrix PredictSequence(const StepMatrix& x) const;

  LstmState InitialState() const { return LstmState::Zero(hidden()); }

 private:
  Layout layout_;
  Normalizer normalizer_;
  LstmWeights weights_;
  std::map<std::string, std::string> metadata_;
};

// Model files: versioned, with layout, normaliser, hyper-parameters, weights and
// a checksum; written atomically. Loading throws std::runtime_error naming the
// file and what is wrong (magic, version, header field, truncation, checksum).
void SaveModel(const AutoregressiveModel& model, const std::string& path);
AutoregressiveModel LoadModel(const std::string& path);
// Also rejects a model whose layout differs from `expected` (names compared).
AutoregressiveModel LoadModel(const std::string& path, const Layout& expected);

inline constexpr int kModelFileVersion = 1;

}  // namespace assistopt::core
