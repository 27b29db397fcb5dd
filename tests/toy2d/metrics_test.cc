#include "toy2d/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "toy2d/runner.h"

namespace assistopt::toy2d {
namespace {

TEST(WilsonInterval, MatchesKnownValues) {
  const Interval a = WilsonInterval(8, 10);  // 0.4902, 0.9433
  EXPECT_NEAR(a.lower, 0.49016, 1e-4);
  EXPECT_NEAR(a.upper, 0.94331, 1e-4);
  const Interval b = WilsonInterval(0, 10);  // 0, 0.2775
  EXPECT_NEAR(b.lower, 0.0, 1e-12);
  EXPECT_NEAR(b.upper, 0.27753, 1e-4);
  const Interval c = WilsonInterval(50, 100);  // 0.4038, 0.5962
  EXPECT_NEAR(c.lower, 0.40383, 1e-4);
  EXPECT_NEAR(c.upper, 0.59617, 1e-4);
  const Interval empty = WilsonInterval(0, 0);
  EXPECT_EQ(empty.lower, 0.0);
  EXPECT_EQ(empty.upper, 1.0);
  EXPECT_THROW(WilsonInterval(11, 10), std::invalid_argument);
}

TEST(Quantiles, MatchTables) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959964, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.7062, 1e-3);
  EXPECT_NEAR(StudentTQuantile(0.975, 4), 2.776445, 1e-5);
  EXPECT_NEAR(StudentTQuantile(0.975, 29), 2.045230, 1e-5);
  EXPECT_NEAR(StudentTQuantile(0.025, 10), -2.228139, 1e-5);
  EXPECT_THROW(StudentTQuantile(1.0, 3), std::invalid_argument);
}

TEST(SampleQuantile, InterpolatesBetweenOrderStatisticsAndRefusesNoSample) {
  // Sorted: 1, 2, 4, 8; q * (n - 1) = 1.5 lies halfway between 2 and 4.
  EXPECT_DOUBLE_EQ(core::SampleQuantile({8, 1, 4, 2}, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(core::SampleQuantile({8, 1, 4, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(core::SampleQuantile({8, 1, 4, 2}, 1.0), 8.0);
  EXPECT_DOUBLE_EQ(core::SampleQuantile({8, 1, 4, 2}, 0.25), 1.75);  // pos 0.75
  EXPECT_DOUBLE_EQ(core::SampleQuantile({5}, 0.975), 5.0);
  EXPECT_THROW(core::SampleQuantile({}, 0.5), std::invalid_argument);
  EXPECT_THROW(core::SampleQuantile({1, 2}, 1.5), std::invalid_argument);
  EXPECT_THROW(core::SampleQuantile({1, 2}, std::nan("")), std::invalid_argument);
}

TEST(MeanTInterval, MatchesAHandComputedExample) {
  // mean 3, sd sqrt(2.5), se 0.7071, t_{0.975,4} = 2.776445 -> 3 -+ 1.963243
  const Interval ci = MeanTInterval({1, 2, 3, 4, 5});
  EXPECT_NEAR(ci.lower, 1.036757, 1e-5);
  EXPECT_NEAR(ci.upper, 4.963243, 1e-5);
  const Interval one = MeanTInterval({7});
  EXPECT_EQ(one.lower, 7.0);
  EXPECT_EQ(one.upper, 7.0);
  EXPECT_TRUE(std::isnan(MeanTInterval({}).lower));
}

TEST(SpreadOf, GivesTheBetweenGroupMeanRangeAndTInterval) {
  // Five datasets' reach-and-avoid: mean 0.8, sd sqrt(0.0025) = 0.05, se 0.02236,
  // t_{0.975,4} = 2.776445 -> 0.8 -+ 0.062083.
  const Spread s = SpreadOf({0.85, 0.75, 0.80, 0.86, 0.74});
  EXPECT_EQ(s.groups, 5);
  EXPECT_NEAR(s.mean, 0.80, 1e-12);
  EXPECT_EQ(s.min, 0.74);
  EXPECT_EQ(s.max, 0.86);
  const double sd = std::sqrt((0.0025 + 0.0025 + 0 + 0.0036 + 0.0036) / 4.0);
  EXPECT_NEAR(s.mean_ci.lower, 0.80 - 2.776445 * sd / std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(s.mean_ci.upper, 0.80 + 2.776445 * sd / std::sqrt(5.0), 1e-6);
  const Spread one = SpreadOf({0.9});
  EXPECT_EQ(one.mean_ci.lower, 0.9);
  EXPECT_EQ(one.mean_ci.upper, 0.9);
  EXPECT_TRUE(std::isnan(SpreadOf({}).mean));
}

TEST(ComputeMetrics, CountsRatesAndStepsOnHandMadeEpisodes) {
  // 10 episodes: 8 reached (2 of them touched), 2 timeouts (1 touched).
  std::vector<EpisodeOutcome> outcomes = {{true, false, 40}, {true, false, 50}, {true, false, 60},
                                          {true, false, 40}, {true, false, 50}, {true, false, 60},
                                          {true, true, 45},  {true, true, 55},  {false, false, 200},
                                          {false, true, 200}};
  const Metrics m = ComputeMetrics(outcomes);
  EXPECT_EQ(m.episodes, 10);
  EXPECT_EQ(m.reached, 8);
  EXPECT_EQ(m.avoided, 7);
  EXPECT_EQ(m.reached_and_avoided, 6);
  EXPECT_DOUBLE_EQ(m.reach_rate, 0.8);
  EXPECT_DOUBLE_EQ(m.avoid_rate, 0.7);
  EXPECT_DOUBLE_EQ(m.reach_and_avoid_rate, 0.6);
  EXPECT_NEAR(m.reach_ci.lower, 0.49016, 1e-4);
  EXPECT_NEAR(m.reach_ci.upper, 0.94331, 1e-4);
  EXPECT_DOUBLE_EQ(m.mean_steps, 50.0);  // over the 8 reached episodes
  // sd of {40,50,60,40,50,60,45,55} = sqrt(450/7); t_{0.975,7} = 2.364624
  EXPECT_NEAR(m.std_steps, std::sqrt(450.0 / 7.0), 1e-9);
  const double half = 2.364624 * std::sqrt(450.0 / 7.0) / std::sqrt(8.0);
  EXPECT_NEAR(m.mean_steps_ci.lower, 50.0 - half, 1e-4);
  EXPECT_NEAR(m.mean_steps_ci.upper, 50.0 + half, 1e-4);
  EXPECT_DOUBLE_EQ(m.mean_steps_all, 800.0 / 10.0);
  EXPECT_NE(m.Describe().find("reach 80.0%"), std::string::npos);
}

TEST(ComputeMetrics, HandlesNoEpisodesReached) {
  const Metrics m = ComputeMetrics(std::vector<EpisodeOutcome>{{false, true, 200}});
  EXPECT_EQ(m.reached, 0);
  EXPECT_TRUE(std::isnan(m.mean_steps));
}

}  // namespace
}  // namespace assistopt::toy2d

namespace assistopt::toy2d {
namespace {

TEST(AwayFromObstacle, CountsNearStepsWhoseDirectionPointsAway) {
  EpisodeResult r;
  r.steps = 4;
  // Obstacle at (50, 50); agent 10, 14, 30 and 12 units to its left (radii 4 + 8).
  for (double x : {40.0, 36.0, 20.0, 38.0, 38.0}) {
    r.agent.push_back({x, 50.0});
    r.obstacle.push_back({50.0, 50.0});
  }
  const double nan = std::nan("");
  r.extras["dx"] = {-1.0, 1.0, -1.0, nan};  // away, towards, (far), missing
  r.extras["dy"] = {0.0, 0.0, 0.0, 0.0};
  const DirectionDiagnostic d = AwayFromObstacle({r}, 4.0, 8.0, 5.0, "dx", "dy");
  EXPECT_EQ(d.steps, 2);  // step 2 is far (clearance 18), step 3 has no direction
  EXPECT_EQ(d.away, 1);
  EXPECT_DOUBLE_EQ(d.share, 0.5);
  EXPECT_EQ(AwayFromObstacle({r}, 4.0, 8.0, 5.0, "nope", "dy").steps, 0);
}

}  // namespace
}  // namespace assistopt::toy2d
