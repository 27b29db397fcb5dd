#include "robot/washing/assist_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace assistopt::robot::washing {
namespace {

TEST(RocAuc, IsOneForAPerfectRankingAndHalfForTies) {
  EXPECT_DOUBLE_EQ(RocAuc({0.1, 0.2, 0.8, 0.9}, {0, 0, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(RocAuc({0.9, 0.8, 0.2, 0.1}, {0, 0, 1, 1}), 0.0);
  EXPECT_DOUBLE_EQ(RocAuc({0.5, 0.5, 0.5, 0.5}, {0, 1, 0, 1}), 0.5);
}

TEST(RocAuc, MatchesTheCountOfOrderedPairs) {
  // positives 0.4, 0.7; negatives 0.1, 0.5, 0.7: pairs won 1 + 2 + 0.5 (tie) = 3.5 of 6.
  EXPECT_DOUBLE_EQ(RocAuc({0.1, 0.4, 0.5, 0.7, 0.7}, {0, 1, 0, 1, 0}), 3.5 / 6.0);
}

TEST(RocAuc, IsNanWithOneClassAndThrowsOnBadInput) {
  EXPECT_TRUE(std::isnan(RocAuc({0.1, 0.2}, {0, 0})));
  EXPECT_THROW(RocAuc({0.1}, {0, 1}), std::invalid_argument);
  EXPECT_THROW(RocAuc({0.1, 0.2}, {0, 2}), std::invalid_argument);
}

TEST(EpisodeBootstrapAuc, PoolsTheStepsAndBracketsTheAucByResamplingWholeEpisodes) {
  // Pooled: positives 0.9, 0.6, 0.4; negatives 0.1, 0.5, 0.2, 0.3: 4 + 4 + 3 of 12 pairs.
  const std::vector<std::vector<double>> scores = {{0.1, 0.9, 0.5}, {0.2, 0.6}, {0.3, 0.4}, {}};
  const std::vector<std::vector<int>> labels = {{0, 1, 0}, {0, 1}, {0, 1}, {}};
  const PooledAuc a = EpisodeBootstrapAuc(scores, labels, 400, 7);
  EXPECT_DOUBLE_EQ(a.auc, 11.0 / 12.0);
  EXPECT_EQ(a.steps, 7);
  EXPECT_EQ(a.positives, 3);
  // Each episode alone ranks perfectly (AUC 1), the pooled figure is lower: the draws
  // spread between the worst mix and 1.
  EXPECT_LE(a.lower, a.auc);
  EXPECT_LT(a.lower, 0.9);
  EXPECT_DOUBLE_EQ(a.upper, 1.0);
  // The same seed, the same interval.
  const PooledAuc b = EpisodeBootstrapAuc(scores, labels, 400, 7);
  EXPECT_EQ(a.lower, b.lower);
  // Perfectly separated in every episode and pooled: a degenerate interval at 1.
  const PooledAuc c = EpisodeBootstrapAuc({{0.1, 0.9}, {0.2, 0.8}}, {{0, 1}, {0, 1}}, 100, 1);
  EXPECT_DOUBLE_EQ(c.auc, 1.0);
  EXPECT_DOUBLE_EQ(c.lower, 1.0);
  // One class only: no AUC, no interval.
  const PooledAuc d = EpisodeBootstrapAuc({{0.1, 0.2}}, {{0, 0}}, 100, 1);
  EXPECT_TRUE(std::isnan(d.auc) && std::isnan(d.lower) && std::isnan(d.upper));
  EXPECT_THROW(EpisodeBootstrapAuc({{0.1}}, {{0, 1}}, 10, 1), std::invalid_argument);
  EXPECT_THROW(EpisodeBootstrapAuc({{0.1}}, {}, 10, 1), std::invalid_argument);
  EXPECT_THROW(EpisodeBootstrapAuc({{0.1}}, {{1}}, 0, 1), std::invalid_argument);
}

TEST(AnticipatedPushes, CountsPushesWithAHighPredictionShortlyBefore) {
  //                 0    1    2    3    4    5    6    7    8    9
  const std::vector<int> label = {0, 0, 0, 1, 1, 0, 0, 0, 0, 1};
  const std::vector<double> pred = {0, 0.6, 0, 0.1, 0.9, 0, 0, 0, 0, 0.2};
  const Anticipation a = AnticipatedPushes(pred, label, 2);
  EXPECT_EQ(a.pushes, 2);
  EXPECT_EQ(a.anticipated, 1);  // the first (0.6 two steps before), not the second
  EXPECT_DOUBLE_EQ(a.share(), 0.5);
  EXPECT_EQ(AnticipatedPushes(pred, label, 1).anticipated, 0);
}

TEST(ThresholdAlarms, CountsTheStepsAtTheAbortLevelAndWhichOfThemAPushBearsOut) {
  //                 0    1    2    3    4    5    6    7    8    9
  const std::vector<int> label = {0, 0, 0, 1, 1, 0, 0, 0, 0, 1};
  const std::vector<double> pred = {0.9, 0.85, 0, 0.8, 0.1, 0.95, 0, 0, 0.7, 0.99};
  const Alarms a = ThresholdAlarms(pred, label, 2, 0.8);
  EXPECT_EQ(a.steps, 9);        // step 0 is no prediction: its 0.9 does not count
  EXPECT_EQ(a.alarms, 4);       // steps 1, 3, 5, 9 (0.8 counts: the abort is p_pred >= 0.8)
  EXPECT_EQ(a.at_push, 2);      // 3 and 9
  EXPECT_EQ(a.push_within, 3);  // and 1 (the push at 3 is two steps on); not 5
  EXPECT_DOUBLE_EQ(a.precision(), 0.5);
  EXPECT_DOUBLE_EQ(a.precision_within(), 0.75);
  EXPECT_EQ(ThresholdAlarms(pred, label, 1, 0.8).push_within, 2);
  Alarms sum = a;
  sum += a;
  EXPECT_EQ(sum.alarms, 8);
  EXPECT_DOUBLE_EQ(sum.rate(), 8.0 / 18.0);
  EXPECT_THROW(ThresholdAlarms({0.1}, {0, 1}, 1, 0.8), std::invalid_argument);
  EXPECT_THROW(ThresholdAlarms({0.1, 0.2}, {0, 2}, 1, 0.8), std::invalid_argument);
  EXPECT_THROW(ThresholdAlarms({0.1, 0.2}, {0, 1}, -1, 0.8), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::robot::washing
