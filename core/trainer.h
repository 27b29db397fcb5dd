// Trains the autoregressive model on recorded episodes (paper section 2.2):
// predictions x_2..x_T from x_1..x_{T-1}, loss eq. 7, Adam (Kingma & Ba 2015),
// mini-batches of whole episodes of varying length (padded and masked).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/lstm.h"
#include "core/model.h"
#include "core/training_loss.h"

namespace assistopt::core {

struct AdamOptions {
  double learning_rate = 1e-3;  // PyTorch's default (the paper does not give one)
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

// Arithmetic of the training passes. Float halves the cost of the large
// products (PyTorch trains in float too); double is for derivative checks.
// kFloatFast is float with the element-wise part of each step fused and through the
// inference path's vector tanh (core/training_fast_math.h): faster, but other bits than
// kFloat, whose bits the committed models were trained with, so it is opt-in.
enum class Precision { kFloat, kDouble, kFloatFast };

struct TrainerOptions {
  int hidden = 39;     // LSTM hidden size (paper: 39)
  int epochs = 200;    // paper C_epoch^train = 100000; see experiments for the value used
  int batch_size = 4;  // paper C_batch^train = 4
  AdamOptions adam;
  LossWeights loss;                  // alpha_s, alpha_u, alpha_p
  double validation_fraction = 0.1;  // share of episodes held out (at least one when > 0)
  int patience = 0;  // stop after this many epochs without a better validation loss; 0 = never
  double u_noise_std =
      0.0;  // Gaussian noise on the input u, normalised units (paper 4.2 augmentation)
  double gradient_clip_norm = 0.0;  // clip the global gradient norm; 0 = off
  uint64_t seed = 1;                // weights, shuffling, split and noise
  std::string checkpoint_path;      // when set, the best model so far is saved here (atomically)
  int checkpoint_every = 10;        // epochs between checkpoint writes
  int progress_every = 0;           // print a progress line to stderr every N epochs; 0 = quiet
  Precision precision = Precision::kFloat;  // of forward, backward and Adam; the model stays double
  // Selection on what the model is for instead of the loss (issue 14: "early stopping on a
  // control-relevant metric"): when set, the snapshot of every `score_every`-th epoch (and
  // the last) is scored, larger is better, and the best-scoring one is kept (ties: the
  // earlier). The loss still decides when training stops (patience). The score must be
  // deterministic for the result to be (e.g. a fixed set of validation games).
  std::function<double(const AutoregressiveModel&)> snapshot_score;
  int score_every = 10;

  bool IsValid(std::string* error) const;
};

struct EpochRecord {
  int epoch = 0;
  LossTerms train;
  LossTerms validation;  // zero when there is no validation set
  double seconds = 0.0;  // wall time since training started
};

struct TrainingResult {
  AutoregressiveModel model;  // the weights with the best validation loss (or the last ones)
  std::vector<EpochRecord> history;
  int best_epoch = 0;
  double best_validation_loss = 0.0;  // with snapshot_score: the lowest seen (not the kept epoch's)
  double best_score = 0.0;            // with snapshot_score: the kept snapshot's score
  std::vector<std::pair<int, double>>
      scores;  // with snapshot_score: (epoch, score) of every snapshot
  bool stopped_early = false;
  int train_episodes = 0;
  int validation_episodes = 0;
};

// One optimisation step on a batch, reusable across batches (the benchmark and
// the Trainer both use it). Episodes passed in are already normalised. Step
// keeps the master weights (and Adam's moments) in the chosen precision and
// writes them back into the model after every step; Evaluate and Gradient read
// the model's current weights.
class BatchTrainer {
 public:
  BatchTrainer(AutoregressiveModel* model, const TrainerOptions& options);
  ~BatchTrainer();
  BatchTrainer(const BatchTrainer&) = delete;
  BatchTrainer& operator=(const BatchTrainer&) = delete;

  // Forward, loss, backward, Adam. Returns the batch loss before the update.
  LossTerms Step(const std::vector<const StepMatrix*>& batch, Rng* noise_rng);
  // Loss without updating (validation).
  LossTerms Evaluate(const std::vector<const StepMatrix*>& batch);
  // Gradient of the loss w.r.t. the flat weights (for tests).
  LossTerms Gradient(const std::vector<const StepMatrix*>& batch, Eigen::VectorXd* gradient);

  // One Step of each trainer (trainer k on batches[k], noise from noise_rngs[k], which may be
  // null), run in lockstep: each phase of every trainer before the next phase, the recurrent
  // passes one time step of every trainer at a time. Each trainer ends exactly as its own Step
  // would leave it (the same bits). This is the batched trainer of issue 13: independent models
  // share no operand, so the lockstep can only overlap one model's work with another's.
  // Trainers of different precisions are stepped in one lockstep per precision.
  static std::vector<LossTerms> StepLockstep(
      const std::vector<BatchTrainer*>& trainers,
      const std::vector<std::vector<const StepMatrix*>>& batches,
      const std::vector<Rng*>& noise_rngs);

  struct Engine;  // the passes in one precision (trainer.cc)

 private:
  std::unique_ptr<Engine> engine_;
};

class Trainer {
 public:
  // Throws std::invalid_argument when the options are invalid.
  explicit Trainer(TrainerOptions options);

  // Fits the normaliser on the training episodes, initialises a model from the
  // seed and trains it. Throws std::invalid_argument on an empty or invalid dataset.
  TrainingResult Train(const Dataset& data) const;

  // Continues training from an existing model (its normaliser is kept).
  TrainingResult Train(AutoregressiveModel model, const Dataset& data) const;

  const TrainerOptions& options() const { return options_; }

 private:
  TrainerOptions options_;
};

// Trains model k as Trainer(options[k]).Train(*data[k]) does, bit for bit, all on this thread
// with the models' steps in lockstep (BatchTrainer::StepLockstep): the batched trainer of
// issue 13, measured against one model per core in experiments/bench (BM_TrainToyModels). Each
// model stops at its own epoch. Throws std::invalid_argument as Train does, naming the list
// sizes when they differ.
std::vector<TrainingResult> TrainInLockstep(const std::vector<TrainerOptions>& options,
                                            const std::vector<const Dataset*>& data);

}  // namespace assistopt::core
