#include "core/trainer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <initializer_list>
#include <limits>
#include <memory>

#include "core/training_loss.h"
#include "tests/core/test_util.h"

namespace assistopt::core {
namespace {

using testing::RelativeError;

TEST(TrainingLoss, GradientMatchesFiniteDifferences) {
  const Layout layout = testing::MakeLayout(2, 1, 2);
  Rng rng(3);
  const int n = 9;
  Eigen::MatrixXd y(layout.dim(), n), target(layout.dim(), n);
  Eigen::VectorXd mask(n);
  for (int c = 0; c < n; ++c) {
    for (int k = 0; k < layout.dim(); ++k) {
      y(k, c) = rng.Normal();
      target(k, c) = rng.Normal();
    }
    target(layout.p_index(), c) = rng.Uniform() < 0.5 ? 0.0 : 1.0;
    mask[c] = c % 4 == 3 ? 0.0 : 1.0;
  }
  const LossWeights w{0.7, 1.3, 2.1};
  Eigen::MatrixXd dy;
  TrainingLoss(layout, w, y, target, mask, &dy);
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    Eigen::MatrixXd yp = y, ym = y;
    yp.data()[i] += 1e-6;
    ym.data()[i] -= 1e-6;
    const double fd = (TrainingLoss(layout, w, yp, target, mask, nullptr).total -
                       TrainingLoss(layout, w, ym, target, mask, nullptr).total) /
                      2e-6;
    EXPECT_LE(RelativeError(fd, dy.data()[i]), 1e-6) << "entry " << i;
  }
  // Padded columns contribute nothing.
  EXPECT_EQ(dy.col(3).cwiseAbs().sum(), 0.0);
}

TEST(TrainingLoss, FloatOutputsGiveTheBitsOfTheirDoubleCastAndTheRoundedDoubleGradient) {
  // What the float training pass relied on before it passed its outputs directly: cast the
  // outputs to double, take the double loss, cast its gradient to float. Same bits.
  const Layout layout = testing::MakeLayout(3, 2, 2);
  Rng rng(4);
  const int n = 23;
  Eigen::MatrixXf yf(layout.dim(), n);
  Eigen::MatrixXd target(layout.dim(), n);
  Eigen::VectorXd mask(n);
  for (int c = 0; c < n; ++c) {
    for (int k = 0; k < layout.dim(); ++k) {
      yf(k, c) = static_cast<float>(3 * rng.Normal());
      target(k, c) = rng.Normal();
    }
    target(layout.p_index(), c) = rng.Uniform() < 0.3 ? 1.0 : 0.0;
    mask[c] = c % 5 == 4 ? 0.0 : 1.0;
  }
  const LossWeights w{0.7, 1.3, 2.1};
  Eigen::MatrixXf dyf;
  Eigen::MatrixXd dyd;
  const LossTerms tf = TrainingLoss<float>(layout, w, yf, target, mask, &dyf);
  const LossTerms td = TrainingLoss<double>(layout, w, yf.cast<double>(), target, mask, &dyd);
  EXPECT_EQ(tf.s, td.s);
  EXPECT_EQ(tf.u, td.u);
  EXPECT_EQ(tf.p, td.p);
  EXPECT_EQ(tf.total, td.total);
  const Eigen::MatrixXf rounded = dyd.cast<float>();
  EXPECT_EQ(dyf, rounded);
}

TEST(TrainingLoss, TermsAreThePapersMseAndBce) {
  const Layout layout = testing::MakeLayout(1, 0, 1);
  Eigen::MatrixXd y(3, 2), t(3, 2);
  y << 1.0, 2.0,  // s
      0.0, 0.0,   // u
      0.0, 0.0;   // p logit 0 -> p = 0.5
  t << 0.0, 0.0, 1.0, 1.0, 1.0, 0.0;
  const LossTerms terms =
      TrainingLoss(layout, LossWeights{1, 2, 3}, y, t, Eigen::VectorXd::Ones(2), nullptr);
  EXPECT_DOUBLE_EQ(terms.s, (1.0 + 4.0) / 2.0);
  EXPECT_DOUBLE_EQ(terms.u, 1.0);
  EXPECT_NEAR(terms.p, std::log(2.0), 1e-15);
  EXPECT_NEAR(terms.total, 2.5 + 2.0 + 3.0 * std::log(2.0), 1e-14);
}

TEST(BatchTrainer, BatchGradientOverVariableLengthsMatchesFiniteDifferences) {
  const Layout layout = testing::MakeLayout(2, 1, 2);
  AutoregressiveModel model = testing::RandomModel(layout, 5, 11);
  Rng rng(12);
  std::vector<StepMatrix> episodes;
  for (int len : {6, 3, 8}) {
    StepMatrix x(len, layout.dim());
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.Normal();
    for (int t = 0; t < len; ++t) x(t, layout.p_index()) = rng.Uniform() < 0.3 ? 1.0 : 0.0;
    episodes.push_back(x);
  }
  std::vector<const StepMatrix*> batch = {&episodes[0], &episodes[1], &episodes[2]};
  TrainerOptions options;
  options.loss = {1.0, 0.5, 2.0};
  options.precision = Precision::kDouble;  // the check needs double arithmetic
  BatchTrainer trainer(&model, options);
  Eigen::VectorXd grad;
  trainer.Gradient(batch, &grad);
  Eigen::VectorXd& w = model.mutable_weights().flat();
  double worst = 0.0;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double w0 = w[i];
    w[i] = w0 + 1e-6;
    const double fp = trainer.Evaluate(batch).total;
    w[i] = w0 - 1e-6;
    const double fm = trainer.Evaluate(batch).total;
    w[i] = w0;
    worst = std::max(worst, RelativeError((fp - fm) / 2e-6, grad[i]));
  }
  EXPECT_LE(worst, 1e-6);
}

TEST(Trainer, ATrainingThatNeverGaveAFiniteLossIsAnErrorNotANanModel) {  // issue 15 D2
  const Dataset data = testing::SyntheticDataset(8, 10, 1);
  TrainerOptions options;
  options.hidden = 4;
  options.epochs = 3;
  options.validation_fraction = 0.0;
  // Finite weights whose loss overflowed in the first epoch reached the "no model to keep"
  // error (issue 15 D2); since the weights are bounded (1e6, hostile input 2026-12-24) they
  // are refused before any work, and that error stays as the last line of defence.
  options.loss.alpha_s = 1e308;
  try {
    Trainer(options).Train(data);
    FAIL() << "a diverging loss weight was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("alpha"), std::string::npos) << e.what();
  }
  options.loss.alpha_s = 1.0;
  options.adam.learning_rate = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Trainer(options).Train(data), std::invalid_argument);  // refused up front
  options.adam.learning_rate = 1e300;  // issue 15 D6: an upper bound, before any work
  EXPECT_THROW(Trainer(options).Train(data), std::invalid_argument);
}

TEST(Trainer, RefusesEpisodesWithoutATransition) {  // issue 15 D9
  Dataset data = testing::SyntheticDataset(4, 10, 1);
  data.episodes[2].x.conservativeResize(1, Eigen::NoChange);
  TrainerOptions options;
  options.hidden = 4;
  options.epochs = 1;
  try {
    Trainer(options).Train(data);
    FAIL() << "trained on a one-row episode";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("episode 2 has 1 rows"), std::string::npos) << e.what();
  }
}

TEST(Trainer, LearnsASyntheticSystemWithAKnownAssistanceRule) {
  const Dataset data = testing::SyntheticDataset(80, 25, 1);
  TrainerOptions options;
  options.hidden = 16;
  options.epochs = 120;
  options.adam.learning_rate = 5e-3;
  options.validation_fraction = 0.2;
  options.seed = 4;
  const TrainingResult result = Trainer(options).Train(data);
  ASSERT_FALSE(result.history.empty());
  const EpochRecord& first = result.history.front();
  const EpochRecord& best = result.history[result.best_epoch - 1];
  std::printf("best epoch %d: validation s %.9f u %.9f p %.9f total %.9f (first %.5f)\n",
              result.best_epoch, best.validation.s, best.validation.u, best.validation.p,
              best.validation.total, first.validation.total);
  // Measured (seed 4): s 0.0026, u 0.0023, p 0.015; the bounds leave a margin of about 3x.
  EXPECT_LT(best.validation.s, 0.01);
  EXPECT_LT(best.validation.u, 0.01);
  EXPECT_LT(best.validation.p, 0.05);
  EXPECT_LT(best.validation.total, 0.2 * first.validation.total);
  EXPECT_EQ(result.validation_episodes, 16);

  // The assistance rule is learned: p is predicted high where x > 1.
  const Dataset test = testing::SyntheticDataset(30, 25, 99);
  int correct = 0, total = 0;
  for (const Episode& e : test.episodes) {
    const StepMatrix pred = result.model.PredictSequence(e.x);
    for (int t = 0; t + 1 < e.length(); ++t) {
      const bool label = e.x(t + 1, 4) > 0.5;
      correct += (pred(t, 4) > 0.5) == label;
      ++total;
    }
  }
  EXPECT_GT(static_cast<double>(correct) / total, 0.95);
}

// Episodes of the given lengths with normal entries and p = 1 where t % p_period ==
// p_phase, drawn from `rng` in that order.
std::vector<StepMatrix> RandomEpisodes(const Layout& layout, std::initializer_list<int> lengths,
                                       int p_period, int p_phase, Rng& rng) {
  std::vector<StepMatrix> episodes;
  for (int len : lengths) {
    StepMatrix x(len, layout.dim());
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.Normal();
    for (int t = 0; t < len; ++t) x(t, layout.p_index()) = t % p_period == p_phase;
    episodes.push_back(x);
  }
  return episodes;
}

// The fused, vector-tanh float pass (kFloatFast) against double on the washing model's own
// shape (39 inputs, hidden 39: every AVX-512 tail of the gate and cell blocks), a batch of
// sequences of different lengths (the padded steps of the shorter ones included), t = 0 too.
TEST(BatchTrainer, FastFloatGradientAgreesWithDouble) {
  const Layout layout = Layout::Washing();
  AutoregressiveModel model = testing::RandomModel(layout, 39, 21);
  Rng rng(22);
  const std::vector<StepMatrix> episodes = RandomEpisodes(layout, {30, 17, 24, 1}, 4, 1, rng);
  const std::vector<const StepMatrix*> batch = {&episodes[0], &episodes[1], &episodes[2],
                                                &episodes[3]};
  TrainerOptions d_options, f_options, fast_options;
  d_options.precision = Precision::kDouble;
  f_options.precision = Precision::kFloat;
  fast_options.precision = Precision::kFloatFast;
  Eigen::VectorXd gd, gf, gfast;
  const LossTerms ld = BatchTrainer(&model, d_options).Gradient(batch, &gd);
  const LossTerms lf = BatchTrainer(&model, f_options).Gradient(batch, &gf);
  const LossTerms lfast = BatchTrainer(&model, fast_options).Gradient(batch, &gfast);
  EXPECT_NEAR(ld.total, lfast.total, 1e-5 * std::abs(ld.total));
  // As close to double as the default float pass is, within a factor of 3.
  EXPECT_LE((gd - gfast).norm(), 1e-5 * gd.norm());
  EXPECT_LE((gd - gfast).norm(), 3 * (gd - gf).norm() + 1e-7 * gd.norm());
  // Other arithmetic than the default float pass (else this test exercised nothing new).
  EXPECT_NE(gf, gfast);
  EXPECT_NE(lf.total, lfast.total);
}

TEST(BatchTrainer, FastFloatTrainsLikeFloat) {
  // The same training run in both float passes: the losses fall alike and end close.
  const Dataset data = testing::SyntheticDataset(12, 10, 2);
  TrainerOptions options;
  options.hidden = 8;
  options.epochs = 40;
  options.seed = 5;
  const TrainingResult plain = Trainer(options).Train(data);
  options.precision = Precision::kFloatFast;
  const TrainingResult fast = Trainer(options).Train(data);
  ASSERT_EQ(plain.history.size(), fast.history.size());
  const double first = plain.history.front().train.total, last = plain.history.back().train.total;
  EXPECT_LT(last, 0.8 * first);
  EXPECT_NEAR(fast.history.back().train.total, last, 1e-3 * last);
}

// The batched trainer (issue 13): models stepped in lockstep end bit for bit as each model's
// own steps leave it, in every precision, over batches of different lengths (one without a
// transition, which leaves its model untouched) and with input noise drawn from each model's
// own stream.
TEST(BatchTrainer, StepsInLockstepGiveEachModelItsOwnStepsBits) {
  const Layout layout = Layout::Washing();
  Rng rng(31);
  const std::vector<StepMatrix> episodes = RandomEpisodes(layout, {30, 17, 24, 9, 1}, 4, 1, rng);
  const std::vector<std::vector<const StepMatrix*>> batches = {
      {&episodes[0], &episodes[1]}, {&episodes[2], &episodes[3], &episodes[0]}, {&episodes[4]}};
  for (Precision precision : {Precision::kFloat, Precision::kDouble, Precision::kFloatFast}) {
    TrainerOptions options;
    options.precision = precision;
    options.u_noise_std = 0.1;
    std::vector<AutoregressiveModel> alone, together;
    for (int k = 0; k < 3; ++k) alone.push_back(testing::RandomModel(layout, 39, 40 + k));
    together = alone;
    std::vector<std::unique_ptr<BatchTrainer>> alone_t, together_t;
    std::vector<BatchTrainer*> together_ptrs;
    for (int k = 0; k < 3; ++k) {
      alone_t.push_back(std::make_unique<BatchTrainer>(&alone[k], options));
      together_t.push_back(std::make_unique<BatchTrainer>(&together[k], options));
      together_ptrs.push_back(together_t.back().get());
    }
    std::vector<Rng> alone_rng = {Rng(1), Rng(2), Rng(3)}, together_rng = alone_rng;
    const std::vector<Rng*> rngs = {&together_rng[0], &together_rng[1], &together_rng[2]};
    for (int step = 0; step < 3; ++step) {
      std::vector<LossTerms> expected;
      for (int k = 0; k < 3; ++k) expected.push_back(alone_t[k]->Step(batches[k], &alone_rng[k]));
      const std::vector<LossTerms> got = BatchTrainer::StepLockstep(together_ptrs, batches, rngs);
      ASSERT_EQ(got.size(), 3u);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(got[k].total, expected[k].total) << "model " << k << " step " << step;
        EXPECT_EQ(together[k].weights().flat(), alone[k].weights().flat())
            << "model " << k << " step " << step;
      }
    }
    EXPECT_EQ(together[2].weights().flat(), testing::RandomModel(layout, 39, 42).weights().flat());
    EXPECT_NE(together[0].weights().flat(), testing::RandomModel(layout, 39, 40).weights().flat());
  }
}

// The lockstep training loop: each model as its own Train gives it, bit for bit, with models
// that stop at different epochs (patience), one kept by a snapshot score, one with input noise.
TEST(TrainInLockstep, GivesEachModelItsOwnTrainingsBits) {
  const Dataset a = testing::SyntheticDataset(12, 10, 2), b = testing::SyntheticDataset(9, 14, 5);
  std::vector<TrainerOptions> options(3);
  for (TrainerOptions& o : options) {
    o.hidden = 6;
    o.epochs = 30;
  }
  options[0].seed = 3;
  options[0].patience = 4;
  options[1].seed = 4;
  options[1].u_noise_std = 0.2;
  options[1].snapshot_score = [](const AutoregressiveModel& m) {
    return -m.weights().flat().squaredNorm();
  };
  options[1].score_every = 3;
  options[2].seed = 5;
  options[2].precision = Precision::kDouble;
  const std::vector<const Dataset*> data = {&a, &b, &a};
  const std::vector<TrainingResult> together = TrainInLockstep(options, data);
  ASSERT_EQ(together.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    const TrainingResult alone = Trainer(options[k]).Train(*data[k]);
    EXPECT_EQ(together[k].model.weights().flat(), alone.model.weights().flat()) << k;
    ASSERT_EQ(together[k].history.size(), alone.history.size()) << k;
    for (size_t e = 0; e < alone.history.size(); ++e) {
      EXPECT_EQ(together[k].history[e].train.total, alone.history[e].train.total) << k << " " << e;
      EXPECT_EQ(together[k].history[e].validation.total, alone.history[e].validation.total)
          << k << " " << e;
    }
    EXPECT_EQ(together[k].best_epoch, alone.best_epoch) << k;
    EXPECT_EQ(together[k].best_validation_loss, alone.best_validation_loss) << k;
    EXPECT_EQ(together[k].scores, alone.scores) << k;
    EXPECT_EQ(together[k].stopped_early, alone.stopped_early) << k;
  }
  EXPECT_FALSE(together[1].scores.empty());
}

TEST(TrainInLockstep, RefusesMismatchedListsAndBadOptionsNamingThem) {
  const Dataset a = testing::SyntheticDataset(4, 6, 1);
  std::vector<TrainerOptions> options(2);
  try {
    TrainInLockstep(options, {&a});
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 option sets and 1 datasets"), std::string::npos)
        << e.what();
  }
  options[1].batch_size = 0;
  EXPECT_THROW(TrainInLockstep(options, {&a, &a}), std::invalid_argument);
  options[1].batch_size = 4;
  EXPECT_THROW(TrainInLockstep(options, {&a, nullptr}), std::invalid_argument);
  EXPECT_TRUE(TrainInLockstep({}, {}).empty());
}

TEST(BatchTrainer, StepsInLockstepMixPrecisionsAndRefuseMismatchedLists) {
  const Layout layout = testing::MakeLayout(2, 1, 2);
  AutoregressiveModel a = testing::RandomModel(layout, 5, 1),
                      b = testing::RandomModel(layout, 5, 2);
  AutoregressiveModel a_alone = a, b_alone = b;
  TrainerOptions f_options, d_options;
  d_options.precision = Precision::kDouble;
  BatchTrainer ta(&a, f_options), tb(&b, d_options);
  Rng rng(3);
  const std::vector<StepMatrix> episodes = RandomEpisodes(layout, {7, 5}, 3, 1, rng);
  const std::vector<const StepMatrix*> batch = {&episodes[0], &episodes[1]};
  const std::vector<LossTerms> got =
      BatchTrainer::StepLockstep({&ta, &tb}, {batch, batch}, {nullptr, nullptr});
  EXPECT_EQ(got[0].total, BatchTrainer(&a_alone, f_options).Step(batch, nullptr).total);
  EXPECT_EQ(got[1].total, BatchTrainer(&b_alone, d_options).Step(batch, nullptr).total);
  EXPECT_EQ(a.weights().flat(), a_alone.weights().flat());
  EXPECT_EQ(b.weights().flat(), b_alone.weights().flat());
  const std::vector<std::vector<const StepMatrix*>> two(2);
  try {
    BatchTrainer::StepLockstep({&ta, &ta}, two, {nullptr});
    FAIL() << "a missing noise stream was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1 noise streams"), std::string::npos) << e.what();
  }
}

TEST(BatchTrainer, FloatGradientAgreesWithDoubleToFloatPrecision) {
  const Layout layout = testing::MakeLayout(2, 1, 2);
  AutoregressiveModel model = testing::RandomModel(layout, 6, 13);
  const Dataset data = testing::SyntheticDataset(3, 9, 4);
  Dataset shaped{layout, {}};
  Rng rng(14);
  const std::vector<StepMatrix> episodes = RandomEpisodes(layout, {9, 5, 7}, 3, 0, rng);
  std::vector<const StepMatrix*> batch = {&episodes[0], &episodes[1], &episodes[2]};
  TrainerOptions d_options, f_options;
  d_options.precision = Precision::kDouble;
  f_options.precision = Precision::kFloat;
  Eigen::VectorXd gd, gf;
  const LossTerms ld = BatchTrainer(&model, d_options).Gradient(batch, &gd);
  const LossTerms lf = BatchTrainer(&model, f_options).Gradient(batch, &gf);
  EXPECT_NEAR(ld.total, lf.total, 1e-5 * std::abs(ld.total));
  EXPECT_LE((gd - gf).norm(), 1e-5 * gd.norm());
}

TEST(Trainer, SameSeedGivesIdenticalWeights) {
  const Dataset data = testing::SyntheticDataset(12, 10, 2);
  TrainerOptions options;
  options.hidden = 6;
  options.epochs = 5;
  options.u_noise_std = 0.1;
  options.seed = 9;
  const TrainingResult a = Trainer(options).Train(data);
  const TrainingResult b = Trainer(options).Train(data);
  EXPECT_EQ(a.model.weights().flat(), b.model.weights().flat());
  options.seed = 10;
  const TrainingResult c = Trainer(options).Train(data);
  EXPECT_NE(a.model.weights().flat(), c.model.weights().flat());
}

TEST(Trainer, EarlyStoppingStopsAndKeepsTheBestWeights) {
  const Dataset data = testing::SyntheticDataset(10, 10, 3);
  TrainerOptions options;
  options.hidden = 4;
  options.epochs = 400;
  options.adam.learning_rate = 0.05;  // large: validation loss soon stops improving
  options.patience = 5;
  options.validation_fraction = 0.3;
  const TrainingResult r = Trainer(options).Train(data);
  EXPECT_TRUE(r.stopped_early);
  EXPECT_LT(static_cast<int>(r.history.size()), 400);
  EXPECT_EQ(static_cast<int>(r.history.size()), r.best_epoch + 5);
  double best = 1e300;
  for (const auto& h : r.history) best = std::min(best, h.validation.total);
  EXPECT_DOUBLE_EQ(best, r.best_validation_loss);
}

TEST(Trainer, ASnapshotScoreKeepsTheBestScoringEpochNotTheLowestLoss) {
  const Dataset data = testing::SyntheticDataset(12, 10, 2);
  TrainerOptions options;
  options.hidden = 5;
  options.epochs = 30;
  options.seed = 4;
  options.score_every = 5;
  // Scores handed out in call order: epochs 5, 10, ..., 30; the best (3) first at epoch 10.
  const std::vector<double> table = {1.0, 3.0, 2.0, 3.0, 0.0, std::nan("")};
  size_t calls = 0;
  options.snapshot_score = [&](const AutoregressiveModel&) { return table.at(calls++); };
  const TrainingResult r = Trainer(options).Train(data);
  ASSERT_EQ(r.scores.size(), 6u);
  EXPECT_EQ(r.scores[1], (std::pair<int, double>{10, 3.0}));
  EXPECT_EQ(r.best_epoch, 10);
  EXPECT_EQ(r.best_score, 3.0);
  // The loss is still reported as the lowest seen.
  double lowest = 1e300;
  for (const auto& h : r.history) lowest = std::min(lowest, h.validation.total);
  EXPECT_DOUBLE_EQ(r.best_validation_loss, lowest);
  // The kept weights are epoch 10's: the same run stopped after 10 epochs, scored once there.
  TrainerOptions rising = options;
  rising.epochs = 10;
  rising.score_every = 10;
  rising.snapshot_score = [](const AutoregressiveModel&) { return 1.0; };
  EXPECT_EQ(Trainer(rising).Train(data).model.weights().flat(), r.model.weights().flat());
}

TEST(Trainer, RejectsInvalidOptionsAndEmptyData) {
  TrainerOptions options;
  options.batch_size = 0;
  EXPECT_THROW(Trainer{options}, std::invalid_argument);
  // Hostile input: an infinite epsilon froze the weights; alpha 1e308 failed blaming the rate.
  options = TrainerOptions{};
  options.adam.epsilon = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Trainer{options}, std::invalid_argument);
  options = TrainerOptions{};
  options.loss.alpha_p = 1e308;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("alpha"), std::string::npos) << why;
  EXPECT_THROW(Trainer(TrainerOptions{}).Train(Dataset{testing::MakeLayout(1, 0, 1), {}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::core

namespace assistopt::core {
namespace {

TEST(Trainer, WritesALoadableCheckpointOfTheBestWeights) {
  const std::string path = ::testing::TempDir() + "/assistopt_trainer_checkpoint.model";
  std::remove(path.c_str());
  const Dataset data = testing::SyntheticDataset(10, 10, 5);
  TrainerOptions options;
  options.hidden = 5;
  options.epochs = 12;
  options.checkpoint_path = path;
  options.checkpoint_every = 4;
  const TrainingResult r = Trainer(options).Train(data);
  const AutoregressiveModel loaded = LoadModel(path, data.layout);
  EXPECT_EQ(loaded.weights().flat(), r.model.weights().flat());
}

}  // namespace
}  // namespace assistopt::core
