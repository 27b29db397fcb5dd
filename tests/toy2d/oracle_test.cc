#include "toy2d/oracle.h"

#include <gtest/gtest.h>

#include "toy2d/collect.h"
#include "toy2d/control.h"

namespace assistopt::toy2d {
namespace {

TEST(PlanOracle, FindsTouchFreePlansNoLongerThanTheHumans) {
  GameConfig config;
  InitialTrajectory straight(config);
  ScriptedHuman human(config);
  int straight_touched = 0;
  for (long long seed = 1; seed <= 40; ++seed) {
    const OracleResult oracle = PlanOracle(config, seed);
    ASSERT_TRUE(oracle.found) << "seed " << seed;
    EXPECT_TRUE(oracle.episode.success());
    EXPECT_GE(oracle.episode.steps, 45);  // ceil((|goal - start| - goal_radius) / 4)
    const EpisodeResult alone = RunEpisode(config, straight, seed);
    const EpisodeResult helped = RunEpisode(config, straight, seed, &human);
    straight_touched += alone.touched;
    if (!alone.touched) EXPECT_EQ(oracle.episode.steps, alone.steps);
    // Discrete headings and the safety margin can cost the oracle a step.
    if (helped.success()) EXPECT_LE(oracle.episode.steps, helped.steps + 1) << "seed " << seed;
    const core::Box box = config.ControlBox();
    for (const auto& u : oracle.episode.u) EXPECT_TRUE(box.Contains(u));
  }
  EXPECT_GT(straight_touched, 5);  // the oracle had something to avoid
}

TEST(PlanOracle, ReportsFailureWhenTheGoalIsOutOfReach) {
  GameConfig config;
  config.max_steps = 20;  // 20 steps of 4 units cannot cover 181
  const OracleResult oracle = PlanOracle(config, 3);
  EXPECT_FALSE(oracle.found);
  EXPECT_FALSE(oracle.episode.reached);
}

}  // namespace
}  // namespace assistopt::toy2d
