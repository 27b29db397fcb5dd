// Tests of robot/washing/preprocess: each step on known input, augmentation, live == batch,
// strict JSON and the model file's record.
#include "robot/washing/preprocess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "tests/robot/mutation_util.h"

namespace assistopt::robot::washing {
namespace {

const core::Layout& L() {
  static const core::Layout layout = core::Layout::Washing();
  return layout;
}

// s_robot,j = 10 t + j, s_obj = 100 + i, u_j = 0.1 t + 0.01 j, p = (0, 0, 1, 1, 0.25).
core::Episode Known() {
  core::Episode e;
  e.task = "rinse";
  e.x.resize(5, L().dim());
  const double p[] = {0, 0, 1, 1, 0.25};
  for (int t = 0; t < 5; ++t) {
    for (int j = 0; j < 14; ++j) e.x(t, L().s_robot().begin + j) = 10 * t + j;
    for (int i = 0; i < 10; ++i) e.x(t, L().s_obj().begin + i) = 100 + i;
    for (int j = 0; j < 14; ++j) e.x(t, L().u().begin + j) = 0.1 * t + 0.01 * j;
    e.x(t, L().p_index()) = p[t];
  }
  return e;
}

// A longer episode with varied torques and p in {0, 0.3, 1}.
core::Episode Wavy(int steps, uint64_t seed) {
  core::Rng rng(seed);
  core::Episode e;
  e.x.resize(steps, L().dim());
  for (int t = 0; t < steps; ++t) {
    for (int c = 0; c < L().dim(); ++c) e.x(t, c) = std::sin(0.3 * t + c) * (c + 1) + rng.Normal();
    e.x(t, L().p_index()) = (t / 4) % 3 == 1 ? 1.0 : ((t / 4) % 3 == 2 ? 0.3 : 0.0);
  }
  return e;
}

template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PreprocessTest, TrailingMovingAverageOfRobotStateOnly) {
  const core::Episode e = Known();
  const core::StepMatrix y = SmoothRobotState(e.x, L(), 3);
  for (int j = 0; j < 14; ++j) {
    const int c = L().s_robot().begin + j;
    EXPECT_DOUBLE_EQ(y(0, c), j);       // only s_0 exists
    EXPECT_DOUBLE_EQ(y(1, c), 5 + j);   // (s_0 + s_1) / 2
    EXPECT_DOUBLE_EQ(y(2, c), 10 + j);  // (s_0 + s_1 + s_2) / 3
    EXPECT_DOUBLE_EQ(y(4, c), 30 + j);  // (s_2 + s_3 + s_4) / 3
  }
  // s_obj, u and p untouched.
  EXPECT_EQ(y.rightCols(L().dim() - 14), e.x.rightCols(L().dim() - 14));
  EXPECT_EQ(SmoothRobotState(e.x, L(), 1), e.x);
}

TEST(PreprocessTest, FilterScalesRobotStateByOneMinusP) {
  const core::Episode e = Known();
  const core::StepMatrix y = FilterRobotStateByP(e.x, L());
  for (int j = 0; j < 14; ++j) {
    const int c = L().s_robot().begin + j;
    EXPECT_DOUBLE_EQ(y(1, c), 10 + j);
    EXPECT_DOUBLE_EQ(y(2, c), 0.0);
    EXPECT_DOUBLE_EQ(y(3, c), 0.0);
    EXPECT_DOUBLE_EQ(y(4, c), 0.75 * (40 + j));
  }
  EXPECT_EQ(y.rightCols(L().dim() - 14), e.x.rightCols(L().dim() - 14));
}

TEST(PreprocessTest, EpisodeSmoothsRawTorquesThenFilters) {
  const core::Episode out = PreprocessEpisode(Known(), L(), {});
  for (int j = 0; j < 14; ++j) {
    const int c = L().s_robot().begin + j;
    EXPECT_DOUBLE_EQ(out.x(1, c), 5 + j);
    EXPECT_DOUBLE_EQ(out.x(2, c), 0.0);
    // The average of the raw s_2..s_4 (not of the zeroed ones), times 1 - 0.25.
    EXPECT_DOUBLE_EQ(out.x(4, c), 0.75 * (30 + j));
  }
  EXPECT_EQ(out.task, "rinse");
  EXPECT_EQ(PreprocessConfigFromJson(out.extra.at("preprocessing")).smoothing_window, 3);
}

TEST(PreprocessTest, AugmentationCopiesNoiseStdAndSeed) {
  std::vector<core::Episode> eps = {Wavy(200, 1), Wavy(200, 2), Wavy(200, 3)};
  PreprocessConfig c;
  c.augment_copies = 4;
  c.augment_u_std = 0.02;
  c.augment_seed = 9;
  const std::vector<core::Episode> out = AugmentEpisodes(eps, L(), c);
  ASSERT_EQ(out.size(), 3u + 12u);
  double sum = 0, sq = 0;
  long long n = 0;
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(out[e].x, eps[e].x);
    for (int k = 0; k < 4; ++k) {
      const core::Episode& copy = out[3 + 4 * e + k];
      EXPECT_EQ(copy.extra.at("augment_copy"), std::to_string(k + 1));
      const core::StepMatrix d = copy.x - eps[e].x;
      // Only u moves.
      EXPECT_EQ(d.leftCols(L().u().begin).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(d.col(L().p_index()).cwiseAbs().maxCoeff(), 0.0);
      const auto u = d.middleCols(L().u().begin, 14);
      sum += u.sum();
      sq += u.squaredNorm();
      n += u.size();
    }
  }
  const double mean = sum / n, std = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(std, 0.02, 0.02 * 0.02);  // 33600 draws: the estimate's std is 0.4 %
  EXPECT_NEAR(mean, 0.0, 0.001);
  // One seed, one data set; another seed, another.
  EXPECT_EQ(AugmentEpisodes(eps, L(), c)[7].x, out[7].x);
  c.augment_seed = 10;
  EXPECT_NE(AugmentEpisodes(eps, L(), c)[7].x, out[7].x);
  c.keep_original = false;
  EXPECT_EQ(AugmentEpisodes(eps, L(), c).size(), 12u);
}

TEST(PreprocessTest, DatasetAugmentsThenPreprocesses) {
  core::Dataset d;
  d.layout = L();
  d.episodes = {Known()};
  PreprocessConfig c;
  c.augment_copies = 2;
  const core::Dataset out = PreprocessDataset(d, c);
  ASSERT_EQ(out.episodes.size(), 3u);
  for (const core::Episode& e : out.episodes) EXPECT_DOUBLE_EQ(e.x(4, 3), 0.75 * 33);
  EXPECT_NE(out.episodes[1].x(0, L().u().begin), d.episodes[0].x(0, L().u().begin));
}

TEST(PreprocessTest, LiveEqualsBatchOnTheSameTrajectory) {
  const core::Episode e = Wavy(40, 5);
  for (int window : {1, 3, 5}) {
    PreprocessConfig c;
    c.smoothing_window = window;
    const core::Episode batch = PreprocessEpisode(e, L(), c);
    LivePreprocessor live(c, L());
    for (int t = 0; t < e.length(); ++t) {
      const Eigen::VectorXd y = live.Step(e.x.row(t).transpose());
      EXPECT_LT((y - batch.x.row(t).transpose()).cwiseAbs().maxCoeff(), 1e-12)
          << "window " << window << " step " << t;
    }
  }
  // live_p = zero: the run-time rows are smoothed, never filtered.
  PreprocessConfig z;
  z.live_p = LiveP::kZero;
  LivePreprocessor live(z, L());
  const core::StepMatrix smooth = SmoothRobotState(e.x, L(), 3);
  for (int t = 0; t < e.length(); ++t)
    EXPECT_LT((live.Step(e.x.row(t).transpose()) - smooth.row(t).transpose()).cwiseAbs().maxCoeff(),
              1e-12);
  // Reset starts the window again.
  live.Reset();
  EXPECT_EQ(live.Step(e.x.row(10).transpose()), e.x.row(10).transpose());
}

TEST(PreprocessTest, JsonRoundTripAndStrictKeys) {
  PreprocessConfig c;
  c.smoothing_window = 5;
  c.filter_by_p = false;
  c.live_p = LiveP::kZero;
  c.augment_copies = 3;
  c.augment_u_std = 0.005;
  c.augment_seed = 77;
  c.keep_original = false;
  const std::string text = PreprocessConfigToJson(c);
  const PreprocessConfig back = PreprocessConfigFromJson(text);
  EXPECT_EQ(back.smoothing_window, 5);
  EXPECT_FALSE(back.filter_by_p);
  EXPECT_EQ(back.live_p, LiveP::kZero);
  EXPECT_EQ(back.augment_copies, 3);
  EXPECT_EQ(back.augment_u_std, 0.005);
  EXPECT_EQ(back.augment_seed, 77u);
  EXPECT_FALSE(back.keep_original);

  const std::string good = PreprocessConfigToJson({});
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from << " in " << good;
    return t.replace(at, from.size(), to);
  };
  auto error = [&](const std::string& t) { return ErrorOf([&] { PreprocessConfigFromJson(t); }); };
  EXPECT_NE(error(edit("{", "{\"bogus\":1,")).find("key 'bogus': unknown key"), std::string::npos);
  EXPECT_NE(error(edit("\"smoothing_window\":3", "\"smoothing_window\":\"3\""))
                .find("key 'smoothing_window': must be an integer"),
            std::string::npos);
  EXPECT_NE(error(edit("\"filter_by_p\":true", "\"filter_by_p\":1")).find("key 'filter_by_p'"),
            std::string::npos);
  EXPECT_NE(error(edit("\"live_p\":\"row\"", "\"live_p\":\"later\"")).find("key 'live_p'"),
            std::string::npos);
  EXPECT_NE(error(edit("\"augment_seed\":1,", "")).find("key 'augment_seed': missing"),
            std::string::npos);
  EXPECT_NE(error(edit("\"augment_seed\":1", "\"augment_seed\":-1")).find("'augment_seed'"),
            std::string::npos);
  EXPECT_NE(error(edit("\"augment_u_std\":0.01", "\"augment_u_std\":null")).find("'augment_u_std'"),
            std::string::npos);
  EXPECT_NE(
      error(edit("\"smoothing_window\":3", "\"smoothing_window\":0")).find("smoothing_window = 0"),
      std::string::npos);
  EXPECT_NE(error("[1]").find("must be an object"), std::string::npos);

  std::string why;
  PreprocessConfig bad;
  bad.augment_u_std = -1;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("augment_u_std"), std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              SmoothRobotState(core::StepMatrix::Zero(3, 38), L(), 3);
            }).find("x has 38 columns"),
            std::string::npos);
}

TEST(PreprocessTest, ModelFileRecordsItAndMismatchIsRefused) {
  core::AutoregressiveModel model(L(), core::Normalizer(L().dim()), 4, 1);
  EXPECT_NE(
      ErrorOf([&] { RequireMatchingPreprocess(model, {}); }).find("has no 'washing.preprocessing'"),
      std::string::npos);
  PreprocessConfig trained;
  trained.augment_copies = 5;
  StorePreprocessConfig(model, trained);
  const std::string path = ::testing::TempDir() + "/preprocess_test_model.bin";
  core::SaveModel(model, path);
  const core::AutoregressiveModel loaded = core::LoadModel(path, L());
  std::remove(path.c_str());
  EXPECT_EQ(loaded.metadata().at(kPreprocessMetadataKey), PreprocessConfigToJson(trained));
  EXPECT_EQ(StoredPreprocessConfig(loaded).augment_copies, 5);
  // Augmentation is training-only: a caller with none applies the same run-time transform.
  EXPECT_NO_THROW(RequireMatchingPreprocess(loaded, {}));
  PreprocessConfig other;
  other.smoothing_window = 5;
  const std::string msg = ErrorOf([&] { RequireMatchingPreprocess(loaded, other); });
  EXPECT_NE(msg.find("\"smoothing_window\":3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"smoothing_window\":5"), std::string::npos) << msg;
  other = {};
  other.live_p = LiveP::kZero;
  EXPECT_THROW(RequireMatchingPreprocess(loaded, other), std::runtime_error);
  other = {};
  other.filter_by_p = false;
  EXPECT_THROW(RequireMatchingPreprocess(loaded, other), std::runtime_error);
}

TEST(PreprocessConfig,
     MutatedJsonLoadsOrFailsCleanly) {  // issue 15: the config stored in model files
  const std::string good = PreprocessConfigToJson(PreprocessConfig{});
  std::mt19937_64 rng(16);
  int refused = 0;
  for (int i = 0; i < 3000; ++i) {
    try {
      PreprocessConfigFromJson(testing::Mutate(good, &rng));
    } catch (const std::exception& e) {
      ++refused;
      EXPECT_LT(std::string(e.what()).size(), 2000u);
    }
  }
  EXPECT_GT(refused, 1500);
}

}  // namespace
}  // namespace assistopt::robot::washing
