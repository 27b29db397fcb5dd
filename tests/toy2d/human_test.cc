#include "toy2d/human.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "toy2d/collect.h"
#include "toy2d/control.h"
#include "toy2d/runner.h"

namespace assistopt::toy2d {
namespace {

TEST(HumanConfig, DefaultsAreValidAndBadValuesAreRejected) {
  std::string error;
  HumanConfig config;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.margin_max = config.margin_min - 1.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("margin"), std::string::npos);
  EXPECT_THROW(ScriptedHuman(GameConfig{}, config), std::invalid_argument);
}

// Measured over seeds 1..200 with the defaults: the straight line touches in 82
// games (41%), the human prevents all 82 (500 seeds: 215 of 215).
TEST(ScriptedHuman, PreventsMostTouchesOfTheStraightLine) {
  const TeacherEffect effect = MeasureTeacher(GameConfig{}, {}, HumanConfig{}, 1, 200);
  EXPECT_EQ(effect.seeds, 200);
  EXPECT_GT(effect.straight_touch_rate(), 0.25);
  EXPECT_LT(effect.straight_touch_rate(), 0.6);
  EXPECT_GE(effect.prevented_rate(), 0.95);
  EXPECT_GE(effect.success_rate(), 0.95);
  EXPECT_LT(effect.human_intervened, effect.seeds);  // it does not steer every game
}

TEST(ScriptedHuman, StillPreventsTouchesWithExplorationNoise) {
  InitialTrajectoryConfig noisy;
  noisy.exploration_std = 20.0;
  const TeacherEffect effect = MeasureTeacher(GameConfig{}, noisy, HumanConfig{}, 1, 200);
  EXPECT_GE(effect.prevented_rate(), 0.9);
  EXPECT_GE(effect.success_rate(), 0.9);
}

TEST(ScriptedHuman, PIsOneExactlyWhenTheHumansControlIsExecuted) {
  GameConfig config;
  InitialTrajectory straight(config);
  ScriptedHuman human(config);
  int human_steps = 0;
  for (long long seed = 1; seed <= 30; ++seed) {
    const EpisodeResult r = RunEpisode(config, straight, seed, &human);
    for (int t = 0; t < r.steps; ++t) {
      ASSERT_TRUE(r.p[t] == 0.0 || r.p[t] == 1.0);
      if (r.p[t] == 0.0) {
        EXPECT_EQ(r.u[t], r.u_proposed[t]) << "seed " << seed << " t " << t;
      } else {
        ++human_steps;
        EXPECT_NEAR(r.u[t].norm(), config.nominal_speed, 1e-9);  // steers at nominal speed
      }
    }
    EXPECT_EQ(r.human_steps, std::count(r.p.begin(), r.p.end(), 1.0));
  }
  EXPECT_GT(human_steps, 0);
}

TEST(ScriptedHuman, WaitsItsReactionDelayBeforeTakingOver) {
  GameConfig config;
  HumanConfig slow;
  slow.reaction_delay_min = slow.reaction_delay_max = 4;
  HumanConfig fast = slow;
  fast.reaction_delay_min = fast.reaction_delay_max = 0;
  InitialTrajectory straight(config);
  ScriptedHuman slow_human(config, slow), fast_human(config, fast);
  int compared = 0;
  for (long long seed = 1; seed <= 40; ++seed) {
    const EpisodeResult a = RunEpisode(config, straight, seed, &fast_human);
    const EpisodeResult b = RunEpisode(config, straight, seed, &slow_human);
    const auto first = [](const EpisodeResult& r) {
      return int(std::find(r.p.begin(), r.p.end(), 1.0) - r.p.begin());
    };
    if (a.human_steps == 0 || b.human_steps == 0) continue;
    // Same margin draw (same seed, same stream); danger must persist 4 more steps.
    EXPECT_EQ(fast_human.margin(), slow_human.margin());
    EXPECT_GE(first(b), first(a) + 4) << "seed " << seed;
    ++compared;
  }
  EXPECT_GT(compared, 5);
}

TEST(ScriptedHuman, GamesDifferBetweenSeedsEvenForTheSameObstacle) {
  // The human's randomness (margin, delay, heading noise) comes from its own
  // stream: two seeds give two different people.
  GameConfig config;
  ScriptedHuman human(config);
  std::set<std::pair<double, int>> people;
  for (long long seed = 0; seed < 20; ++seed) {
    human.Reset(seed);
    people.insert({human.margin(), human.reaction_delay()});
  }
  EXPECT_GE(people.size(), 15u);
}

}  // namespace
}  // namespace assistopt::toy2d
