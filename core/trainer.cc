#include "core/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "core/message.h"
#include "core/random.h"
#include "core/training_fast_math.h"

namespace assistopt::core {

bool TrainerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "trainer options: " + why;
    return false;
  };
  // Upper bounds (issue 15 D6): far beyond any model of this framework, below what would
  // only exhaust memory or time.
  if (hidden <= 0 || hidden > 4096)
    return fail("hidden must lie in [1, 4096], got " + std::to_string(hidden));
  if (epochs < 0 || epochs > 1000000)
    return fail("epochs must lie in [0, 1e6], got " + std::to_string(epochs));
  if (batch_size <= 0 || batch_size > 100000) {
    return fail("batch_size must lie in [1, 1e5], got " + std::to_string(batch_size));
  }
  if (!(adam.learning_rate > 0.0 && adam.learning_rate <= 10.0))
    return fail("adam.learning_rate must lie in (0, 10]");
  if (!(adam.beta1 >= 0.0 && adam.beta1 < 1.0 && adam.beta2 >= 0.0 && adam.beta2 < 1.0)) {
    return fail("adam betas must be in [0, 1)");
  }
  // An infinite epsilon (or 1e308) divided every step to nothing: the untrained model was kept.
  if (!(adam.epsilon > 0.0 && adam.epsilon <= 1.0)) return fail("adam.epsilon must lie in (0, 1]");
  if (!(validation_fraction >= 0.0 && validation_fraction < 1.0)) {
    return fail("validation_fraction must be in [0, 1), got " +
                core::NumberText(validation_fraction));
  }
  if (patience < 0 || patience > 1000000) return fail("patience must lie in [0, 1e6]");
  if (!(u_noise_std >= 0.0 && u_noise_std <= 100.0))
    return fail("u_noise_std must lie in [0, 100]");
  if (!(gradient_clip_norm >= 0.0 && std::isfinite(gradient_clip_norm))) {
    return fail("gradient_clip_norm must be finite and >= 0");
  }
  if (checkpoint_every <= 0) return fail("checkpoint_every must be > 0");
  if (progress_every < 0) return fail("progress_every must be >= 0");
  if (score_every <= 0) return fail("score_every must be > 0");
  std::string why;
  if (!loss.IsValid(&why)) return fail(why);
  return true;
}

// The training passes in one precision S. The loss itself is computed in double
// on the (small) output matrix so that both precisions share TrainingLoss.
struct BatchTrainer::Engine {
  virtual ~Engine() = default;
  virtual LossTerms Step(const std::vector<const StepMatrix*>& batch, Rng* noise_rng) = 0;
  virtual LossTerms Evaluate(const std::vector<const StepMatrix*>& batch) = 0;
  virtual LossTerms Gradient(const std::vector<const StepMatrix*>& batch,
                             Eigen::VectorXd* gradient) = 0;
};

namespace {

template <typename S>
class TypedEngine final : public BatchTrainer::Engine {
 public:
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

  TypedEngine(AutoregressiveModel* model, const TrainerOptions& options)
      : model_(model), options_(options), weights_(model->weights().shape()) {
    LoadWeights();
    ws_.fast_math = options.precision == Precision::kFloatFast;
    const Eigen::Index n = weights_.flat().size();
    gradient_ = Vec::Zero(n);
    m_ = Vec::Zero(n);
    v_ = Vec::Zero(n);
  }

  LossTerms Step(const std::vector<const StepMatrix*>& batch, Rng* noise_rng) override {
    if (!Begin(batch, noise_rng)) return {};
    LstmForward(weights_, inputs_, steps_, batch_, &ws_);
    const LossTerms terms = Loss();
    LstmBackward(weights_, inputs_, d_outputs_s_, &ws_, &gradient_, nullptr);
    Update();
    return terms;
  }

  // Step cut into its phases, for StepLockstep: Begin (the batch assembled, the gradient
  // zeroed; false for a batch without a transition), the passes' phases on ws_, Loss (after
  // the forward: the loss and its gradient w.r.t. the outputs), Update (clipping and Adam).
  bool Begin(const std::vector<const StepMatrix*>& batch, Rng* noise_rng) {
    steps_ = Assemble(batch, noise_rng);
    batch_ = static_cast<int>(batch.size());
    if (steps_ == 0) return false;
    gradient_.setZero();
    return true;
  }
  LossTerms Loss() {
    return TrainingLoss<S>(model_->layout(), options_.loss, ws_.output, targets_, mask_,
                           &d_outputs_s_);
  }
  void Update() {
    if (options_.gradient_clip_norm > 0.0) {
      const double norm = static_cast<double>(gradient_.norm());
      if (norm > options_.gradient_clip_norm)
        gradient_ *= static_cast<S>(options_.gradient_clip_norm / norm);
    }
    // Adam with bias correction.
    const AdamOptions& a = options_.adam;
    ++adam_steps_;
    const S b1 = static_cast<S>(a.beta1), b2 = static_cast<S>(a.beta2);
    const S c1 = static_cast<S>(1.0 - std::pow(a.beta1, static_cast<double>(adam_steps_)));
    const S c2 = static_cast<S>(1.0 - std::pow(a.beta2, static_cast<double>(adam_steps_)));
    bool fused = false;
    if constexpr (std::is_same_v<S, float>) {
      if (ws_.fast_math) {
        training_fast_math::AdamUpdate(static_cast<int>(gradient_.size()),
                                       static_cast<S>(a.learning_rate), b1, b2, c1, c2,
                                       static_cast<S>(a.epsilon), gradient_.data(), m_.data(),
                                       v_.data(), weights_.flat().data());
        fused = true;
      }
    }
    if (!fused) {
      m_ = b1 * m_ + (S(1) - b1) * gradient_;
      v_ = b2 * v_ + (S(1) - b2) * gradient_.cwiseAbs2();
      weights_.flat().array() -= static_cast<S>(a.learning_rate) * (m_.array() / c1) /
                                 ((v_.array() / c2).sqrt() + static_cast<S>(a.epsilon));
    }
    model_->mutable_weights().flat() = weights_.flat().template cast<double>();
  }

  // The engines' steps in lockstep: each phase of every engine before the next phase, and
  // the recurrent phases time step by time step across the engines.
  static std::vector<LossTerms> StepLockstep(
      const std::vector<TypedEngine*>& engines,
      const std::vector<std::vector<const StepMatrix*>>& batches, const std::vector<Rng*>& rngs) {
    const size_t n = engines.size();
    std::vector<LossTerms> terms(n);
    std::vector<size_t> live;  // the engines whose batch has a transition
    int steps = 0;
    for (size_t k = 0; k < n; ++k) {
      if (!engines[k]->Begin(batches[k], rngs[k])) continue;
      live.push_back(k);
      steps = std::max(steps, engines[k]->steps_);
    }
    for (size_t k : live) {
      TypedEngine* e = engines[k];
      LstmForwardBegin(e->weights_, e->inputs_, e->steps_, e->batch_, &e->ws_);
    }
    for (int t = 0; t < steps; ++t)
      for (size_t k : live)
        if (t < engines[k]->steps_) LstmForwardStep(engines[k]->weights_, t, &engines[k]->ws_);
    for (size_t k : live) {
      TypedEngine* e = engines[k];
      LstmForwardEnd(e->weights_, &e->ws_);
      terms[k] = e->Loss();
      LstmBackwardBegin(e->weights_, e->d_outputs_s_, &e->ws_, &e->gradient_);
    }
    for (int t = steps - 1; t >= 0; --t)
      for (size_t k : live)
        if (t < engines[k]->steps_) LstmBackwardStep(engines[k]->weights_, t, &engines[k]->ws_);
    for (size_t k : live) {
      TypedEngine* e = engines[k];
      LstmBackwardEnd(e->weights_, e->inputs_, &e->ws_, &e->gradient_, nullptr);
      e->Update();
    }
    return terms;
  }

  LossTerms Evaluate(const std::vector<const StepMatrix*>& batch) override {
    LoadWeights();
    const int steps = Assemble(batch, nullptr);
    if (steps == 0) return {};
    LstmForward(weights_, inputs_, steps, static_cast<int>(batch.size()), &ws_);
    return TrainingLoss<S>(model_->layout(), options_.loss, ws_.output, targets_, mask_, nullptr);
  }

  LossTerms Gradient(const std::vector<const StepMatrix*>& batch,
                     Eigen::VectorXd* gradient) override {
    LoadWeights();
    const int steps = Assemble(batch, nullptr);
    gradient->setZero(weights_.flat().size());
    if (steps == 0) return {};
    gradient_.setZero();
    const LossTerms terms = ForwardBackward(steps, static_cast<int>(batch.size()), &gradient_);
    *gradient = gradient_.template cast<double>();
    return terms;
  }

 private:
  void LoadWeights() { weights_.flat() = model_->weights().flat().template cast<S>(); }

  LossTerms ForwardBackward(int steps, int batch, Vec* gradient) {
    LstmForward(weights_, inputs_, steps, batch, &ws_);
    const LossTerms terms = TrainingLoss<S>(model_->layout(), options_.loss, ws_.output, targets_,
                                            mask_, &d_outputs_s_);
    LstmBackward(weights_, inputs_, d_outputs_s_, &ws_, gradient, nullptr);
    return terms;
  }

  // Inputs x_1..x_{T-1} and targets x_2..x_T of every episode, column t*B + b.
  int Assemble(const std::vector<const StepMatrix*>& batch, Rng* noise_rng) {
    const int b = static_cast<int>(batch.size());
    const int dim = model_->dim();
    int steps = 0;
    for (const StepMatrix* e : batch) steps = std::max<int>(steps, static_cast<int>(e->rows()) - 1);
    const Eigen::Index tb = static_cast<Eigen::Index>(steps) * b;
    inputs_.setZero(dim, tb);
    targets_.setZero(dim, tb);
    mask_.setZero(tb);
    const Range u = model_->layout().u();
    for (int k = 0; k < b; ++k) {
      const StepMatrix& x = *batch[k];
      for (Eigen::Index t = 0; t + 1 < x.rows(); ++t) {
        const Eigen::Index col = t * b + k;
        inputs_.col(col) = x.row(t).transpose().template cast<S>();
        targets_.col(col) = x.row(t + 1).transpose();
        mask_[col] = 1.0;
        if (noise_rng && options_.u_noise_std > 0.0) {
          for (int j = u.begin; j < u.end(); ++j) {
            inputs_(j, col) += static_cast<S>(options_.u_noise_std * noise_rng->Normal());
          }
        }
      }
    }
    return steps;
  }

  AutoregressiveModel* model_;
  TrainerOptions options_;
  BasicLstmWeights<S> weights_;
  BasicLstmBatchWorkspace<S> ws_;
  Mat inputs_, d_outputs_s_;
  Eigen::MatrixXd targets_;
  Eigen::VectorXd mask_;
  Vec gradient_, m_, v_;
  long long adam_steps_ = 0;
  int steps_ = 0, batch_ = 0;  // of the batch Begin assembled
};

}  // namespace

BatchTrainer::BatchTrainer(AutoregressiveModel* model, const TrainerOptions& options) {
  if (options.precision == Precision::kFloat || options.precision == Precision::kFloatFast) {
    engine_ = std::make_unique<TypedEngine<float>>(model, options);
  } else {
    engine_ = std::make_unique<TypedEngine<double>>(model, options);
  }
}

BatchTrainer::~BatchTrainer() = default;

namespace {

// The engines of precision S among `engines`, stepped in lockstep; their losses go to the same
// places of *terms.
template <typename S>
void StepLockstepAs(const std::vector<BatchTrainer::Engine*>& engines,
                    const std::vector<std::vector<const StepMatrix*>>& batches,
                    const std::vector<Rng*>& noise_rngs, std::vector<LossTerms>* terms) {
  std::vector<TypedEngine<S>*> typed;
  std::vector<std::vector<const StepMatrix*>> typed_batches;
  std::vector<Rng*> typed_rngs;
  std::vector<size_t> where;
  for (size_t k = 0; k < engines.size(); ++k) {
    auto* t = dynamic_cast<TypedEngine<S>*>(engines[k]);
    if (!t) continue;
    typed.push_back(t);
    typed_batches.push_back(batches[k]);
    typed_rngs.push_back(noise_rngs[k]);
    where.push_back(k);
  }
  if (typed.empty()) return;
  const std::vector<LossTerms> got = TypedEngine<S>::StepLockstep(typed, typed_batches, typed_rngs);
  for (size_t i = 0; i < where.size(); ++i) (*terms)[where[i]] = got[i];
}

}  // namespace

std::vector<LossTerms> BatchTrainer::StepLockstep(
    const std::vector<BatchTrainer*>& trainers,
    const std::vector<std::vector<const StepMatrix*>>& batches,
    const std::vector<Rng*>& noise_rngs) {
  if (batches.size() != trainers.size() || noise_rngs.size() != trainers.size()) {
    throw std::invalid_argument("StepLockstep: " + std::to_string(trainers.size()) + " trainers, " +
                                std::to_string(batches.size()) + " batches and " +
                                std::to_string(noise_rngs.size()) + " noise streams");
  }
  std::vector<Engine*> engines;
  for (BatchTrainer* t : trainers) engines.push_back(t->engine_.get());
  // Each precision's trainers in their own lockstep (their passes are different code).
  std::vector<LossTerms> terms(trainers.size());
  StepLockstepAs<float>(engines, batches, noise_rngs, &terms);
  StepLockstepAs<double>(engines, batches, noise_rngs, &terms);
  return terms;
}

LossTerms BatchTrainer::Step(const std::vector<const StepMatrix*>& batch, Rng* noise_rng) {
  return engine_->Step(batch, noise_rng);
}
LossTerms BatchTrainer::Evaluate(const std::vector<const StepMatrix*>& batch) {
  return engine_->Evaluate(batch);
}
LossTerms BatchTrainer::Gradient(const std::vector<const StepMatrix*>& batch,
                                 Eigen::VectorXd* gradient) {
  return engine_->Gradient(batch, gradient);
}

Trainer::Trainer(TrainerOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
}

namespace {

// The untrained model Train(data) starts from: the normaliser fitted on the data (which must
// be valid for that), the weights drawn from the options' seed.
AutoregressiveModel InitialModel(const Dataset& data, const TrainerOptions& options) {
  if (data.episodes.empty()) throw std::invalid_argument("trainer: the dataset has no episodes");
  data.Validate();
  return AutoregressiveModel(data.layout, Normalizer::Fit(data), options.hidden, options.seed);
}

}  // namespace

TrainingResult Trainer::Train(const Dataset& data) const {
  return Train(InitialModel(data, options_), data);
}

namespace {

LossTerms Accumulate(const LossTerms& a, const LossTerms& b, double wb) {
  return {a.s + wb * b.s, a.u + wb * b.u, a.p + wb * b.p, a.total + wb * b.total};
}

}  // namespace

// One model's training, a batch at a time: what Trainer::Train runs in a loop, and what
// TrainInLockstep runs for several models side by side (their steps in lockstep).
class TrainingRun {
 public:
  TrainingRun(const TrainerOptions& options, AutoregressiveModel model, const Dataset& data)
      : options_(options), model_(std::move(model)), result_{model_, {},    0, 0.0, 0.0,
                                                             {},     false, 0, 0} {
    if (data.episodes.empty()) throw std::invalid_argument("trainer: the dataset has no episodes");
    // A model learns transitions: an empty or one-row episode has none, and trained on
    // silently it gave a "validation loss 0.00000" (issue 15 D9).
    for (size_t i = 0; i < data.episodes.size(); ++i)
      if (data.episodes[i].x.rows() < 2)
        throw std::invalid_argument("trainer: episode " + std::to_string(i) + " has " +
                                    std::to_string(data.episodes[i].x.rows()) +
                                    " rows; at least 2 (one transition) are needed");
    if (data.layout != model_.layout()) {
      throw std::invalid_argument("trainer: dataset layout " + data.layout.Describe() +
                                  " differs from the model's " + model_.layout().Describe());
    }
    data.Validate();
    start_ = std::chrono::steady_clock::now();
    // Normalise once; split by episode.
    normalized_.reserve(data.episodes.size());
    for (const auto& e : data.episodes) normalized_.push_back(model_.normalizer().Normalize(e.x));
    std::vector<int> order(normalized_.size());
    std::iota(order.begin(), order.end(), 0);
    Shuffle(order, rng_);
    int n_val = 0;
    if (options_.validation_fraction > 0.0 && order.size() >= 2) {
      n_val = std::max(1, static_cast<int>(std::lround(options_.validation_fraction *
                                                       static_cast<double>(order.size()))));
      n_val = std::min<int>(n_val, static_cast<int>(order.size()) - 1);
    }
    val_idx_.assign(order.end() - n_val, order.end());
    train_idx_.assign(order.begin(), order.end() - n_val);
    result_.train_episodes = static_cast<int>(train_idx_.size());
    result_.validation_episodes = n_val;
    step_ = std::make_unique<BatchTrainer>(&model_, options_);
    done_ = options_.epochs < 1;
  }
  TrainingRun(const TrainingRun&) = delete;
  TrainingRun& operator=(const TrainingRun&) = delete;

  bool Done() const { return done_; }
  BatchTrainer* trainer() { return step_.get(); }
  Rng* noise() { return &rng_; }

  // The next batch of the current epoch; the first of an epoch shuffles the episodes first.
  const std::vector<const StepMatrix*>& NextBatch() {
    if (next_ == 0) Shuffle(train_idx_, rng_);
    batch_.clear();
    for (size_t k = next_; k < std::min(train_idx_.size(), next_ + options_.batch_size); ++k)
      batch_.push_back(&normalized_[train_idx_[k]]);
    next_ += options_.batch_size;
    return batch_;
  }

  // The loss of the batch NextBatch gave, once it was stepped; after an epoch's last batch,
  // the epoch's end (validation, the best weights, patience, snapshots, checkpoints).
  void Stepped(const LossTerms& terms) {
    train_sum_ = Accumulate(train_sum_, terms, 1.0);
    ++batches_;
    if (next_ < train_idx_.size()) return;
    EndEpoch();
    next_ = 0;
    train_sum_ = {};
    batches_ = 0;
    if (++epoch_ > options_.epochs) done_ = true;
  }

  TrainingResult Finish() {
    // No snapshot scored (the loss went non-finite first): the lowest-loss weights.
    if (by_score_ && result_.best_epoch == 0 && loss_best_epoch_ > 0) {
      result_.best_epoch = loss_best_epoch_;
      result_.model.mutable_weights().flat() = loss_best_weights_;
    }
    if (result_.best_epoch == 0) result_.model.mutable_weights().flat() = model_.weights().flat();
    result_.best_validation_loss = best_;
    result_.best_score = by_score_ ? best_score_ : 0.0;
    if (!options_.checkpoint_path.empty()) SaveModel(result_.model, options_.checkpoint_path);
    return std::move(result_);
  }

 private:
  LossTerms Evaluate(const std::vector<int>& idx) {
    LossTerms sum;
    double total_steps = 0;
    std::vector<const StepMatrix*> batch;
    for (size_t i = 0; i < idx.size(); i += options_.batch_size) {
      batch.clear();
      double steps = 0;
      for (size_t k = i; k < std::min(idx.size(), i + options_.batch_size); ++k) {
        batch.push_back(&normalized_[idx[k]]);
        steps += static_cast<double>(std::max<Eigen::Index>(0, normalized_[idx[k]].rows() - 1));
      }
      sum = Accumulate(sum, step_->Evaluate(batch), steps);
      total_steps += steps;
    }
    return total_steps > 0 ? Accumulate(LossTerms{}, sum, 1.0 / total_steps) : sum;
  }

  // Scores the current weights; keeps them when they beat every earlier snapshot.
  void ScoreSnapshot(int epoch) {
    if (!by_score_) return;
    const double v = options_.snapshot_score(model_);
    result_.scores.emplace_back(epoch, v);
    if (std::isfinite(v) && v > best_score_) {
      best_score_ = v;
      result_.best_epoch = epoch;
      result_.model.mutable_weights().flat() = model_.weights().flat();
    }
  }

  void EndEpoch() {
    const int epoch = epoch_;
    EpochRecord record;
    record.epoch = epoch;
    record.train = Accumulate(LossTerms{}, train_sum_, batches_ ? 1.0 / batches_ : 0.0);
    record.validation = val_idx_.empty() ? LossTerms{} : Evaluate(val_idx_);
    record.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    result_.history.push_back(record);
    const double score = val_idx_.empty() ? record.train.total : record.validation.total;
    if (!std::isfinite(score)) {
      // Nothing finite to keep is an error, not an all-NaN model that loads and runs
      // (issue 15 D2: learning_rate .inf "kept the best weights" that never existed).
      if (result_.best_epoch == 0) {
        throw std::runtime_error(
            "trainer: the loss is " + core::NumberText(score) + " at epoch " +
            std::to_string(epoch) +
            " and no epoch gave a finite one: no model to keep (learning_rate " +
            core::NumberText(options_.adam.learning_rate) + " too large?)");
      }
      std::fprintf(stderr, "trainer: loss became %f at epoch %d; keeping the weights of epoch %d\n",
                   score, epoch, result_.best_epoch);
      done_ = true;
      return;
    }
    if (score < best_) {
      best_ = score;
      since_best_ = 0;
      if (by_score_) {
        loss_best_epoch_ = epoch;
        loss_best_weights_ = model_.weights().flat();
      } else {
        result_.best_epoch = epoch;
        result_.model.mutable_weights().flat() = model_.weights().flat();
      }
    } else {
      ++since_best_;
    }
    const bool stopping = options_.patience > 0 && since_best_ >= options_.patience;
    if (epoch % options_.score_every == 0 || epoch == options_.epochs || stopping)
      ScoreSnapshot(epoch);
    if (!options_.checkpoint_path.empty() && epoch % options_.checkpoint_every == 0) {
      SaveModel(result_.model, options_.checkpoint_path);
    }
    if (options_.progress_every > 0 &&
        (epoch % options_.progress_every == 0 || epoch == options_.epochs)) {
      // Without validation episodes (one episode) there is no validation loss to print, not 0.
      char val[32] = "none";
      if (!val_idx_.empty()) std::snprintf(val, sizeof(val), "%.5f", record.validation.total);
      std::fprintf(
          stderr,
          "\rtrain: epoch %d/%d  loss %.5f (s %.4f u %.4f p %.4f)  val %s  best@%d  %.1fs   ",
          epoch, options_.epochs, record.train.total, record.train.s, record.train.u,
          record.train.p, val, result_.best_epoch, record.seconds);
      if (epoch == options_.epochs) std::fprintf(stderr, "\n");
    }
    if (stopping) {
      result_.stopped_early = true;
      if (options_.progress_every > 0)
        std::fprintf(stderr, "\ntrain: early stop at epoch %d\n", epoch);
      done_ = true;
    }
  }

  const TrainerOptions options_;  // a copy: the run may outlive the options it was given
  AutoregressiveModel model_;     // the weights being trained (step_ points at them)
  Rng rng_{options_.seed ^ 0x9e3779b97f4a7c15ULL};  // split, shuffles and input noise
  std::chrono::steady_clock::time_point start_;
  std::vector<StepMatrix> normalized_;
  std::vector<int> val_idx_, train_idx_;
  TrainingResult result_;
  std::unique_ptr<BatchTrainer> step_;
  std::vector<const StepMatrix*> batch_;
  const bool by_score_ = static_cast<bool>(options_.snapshot_score);
  // With a score: the lowest-loss weights, kept aside as the fallback when no snapshot gets
  // scored.
  int loss_best_epoch_ = 0;
  Eigen::VectorXd loss_best_weights_;
  double best_score_ = -std::numeric_limits<double>::infinity();
  double best_ = std::numeric_limits<double>::infinity();
  int since_best_ = 0;
  int epoch_ = 1;    // the epoch being run
  size_t next_ = 0;  // the next batch's first index into train_idx_
  LossTerms train_sum_;
  int batches_ = 0;
  bool done_ = false;
};

TrainingResult Trainer::Train(AutoregressiveModel model, const Dataset& data) const {
  TrainingRun run(options_, std::move(model), data);
  while (!run.Done()) {
    const std::vector<const StepMatrix*>& batch = run.NextBatch();
    run.Stepped(run.trainer()->Step(batch, run.noise()));
  }
  return run.Finish();
}

std::vector<TrainingResult> TrainInLockstep(const std::vector<TrainerOptions>& options,
                                            const std::vector<const Dataset*>& data) {
  if (options.size() != data.size()) {
    throw std::invalid_argument("TrainInLockstep: " + std::to_string(options.size()) +
                                " option sets and " + std::to_string(data.size()) + " datasets");
  }
  std::vector<Trainer> trainers;  // validates every option set first
  for (const TrainerOptions& o : options) trainers.emplace_back(o);
  std::vector<std::unique_ptr<TrainingRun>> runs;
  for (size_t k = 0; k < data.size(); ++k) {
    if (!data[k])
      throw std::invalid_argument("TrainInLockstep: dataset " + std::to_string(k) + " is null");
    runs.push_back(std::make_unique<TrainingRun>(
        trainers[k].options(), InitialModel(*data[k], trainers[k].options()), *data[k]));
  }
  std::vector<BatchTrainer*> stepping;
  std::vector<std::vector<const StepMatrix*>> batches;
  std::vector<Rng*> noise;
  std::vector<TrainingRun*> live;
  while (true) {
    stepping.clear();
    batches.clear();
    noise.clear();
    live.clear();
    for (auto& r : runs) {
      if (r->Done()) continue;
      live.push_back(r.get());
      batches.push_back(r->NextBatch());
      stepping.push_back(r->trainer());
      noise.push_back(r->noise());
    }
    if (live.empty()) break;
    const std::vector<LossTerms> terms = BatchTrainer::StepLockstep(stepping, batches, noise);
    for (size_t k = 0; k < live.size(); ++k) live[k]->Stepped(terms[k]);
  }
  std::vector<TrainingResult> results;
  for (auto& r : runs) results.push_back(r->Finish());
  return results;
}

}  // namespace assistopt::core
