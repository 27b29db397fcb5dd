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

}  // namespace
}  // namespace assistopt::robot::washing
