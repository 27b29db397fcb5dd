#include "toy2d/collect.h"

#include <gtest/gtest.h>

namespace assistopt::toy2d {
namespace {

TEST(Collect, KeepsOnlySuccessfulGamesUntilTheTarget) {
  GameConfig game;
  CollectionConfig config;
  config.num_episodes = 40;
  config.first_seed = 1000;
  config.initial.exploration_std = 25.0;  // noisy enough that some games fail
  config.human.reaction_delay_min = config.human.reaction_delay_max = 6;
  CollectionReport report;
  std::vector<EpisodeResult> kept;
  const core::Dataset dataset = Collect(game, config, &report, &kept);
  ASSERT_EQ(dataset.episodes.size(), 40u);
  EXPECT_EQ(report.kept, 40);
  EXPECT_EQ(report.attempts, report.kept + report.discarded_touch + report.discarded_timeout);
  EXPECT_GT(report.discarded_touch, 0);  // there was something to discard
  EXPECT_NO_THROW(dataset.Validate());
  EXPECT_EQ(dataset.layout, core::Layout::Toy2d());
  ASSERT_EQ(kept.size(), 40u);
  long long steps = 0;
  for (size_t i = 0; i < kept.size(); ++i) {
    EXPECT_TRUE(kept[i].reached);
    EXPECT_FALSE(kept[i].touched);
    EXPECT_EQ(dataset.episodes[i].outcome, "success");
    EXPECT_EQ(dataset.episodes[i].task, "toy2d");
    EXPECT_EQ(dataset.episodes[i].seed, report.kept_seeds[i]);
    EXPECT_GE(report.kept_seeds[i], 1000);
    if (i > 0) {
      EXPECT_GT(report.kept_seeds[i], report.kept_seeds[i - 1]);
    }
    steps += dataset.episodes[i].length();
  }
  EXPECT_EQ(steps, report.kept_steps);
  EXPECT_EQ(dataset.TotalSteps(), report.kept_steps);
  EXPECT_GT(report.kept_human_steps, 0);
}

TEST(Collect, IsDeterministic) {
  CollectionConfig config;
  config.num_episodes = 10;
  config.initial.exploration_std = 10.0;
  const core::Dataset a = Collect(GameConfig{}, config), b = Collect(GameConfig{}, config);
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (size_t i = 0; i < a.episodes.size(); ++i) EXPECT_EQ(a.episodes[i].x, b.episodes[i].x);
}

TEST(Collect, PaperSizeDatasetHasOneHundredFiftyGames) {
  CollectionReport report;
  const core::Dataset dataset = Collect(GameConfig{}, CollectionConfig{}, &report);
  EXPECT_EQ(dataset.episodes.size(), 150u);
  EXPECT_GT(report.kept_with_intervention, 30);  // the human shows up in the data
}

TEST(Collect, GivesUpAfterMaxAttempts) {
  GameConfig game;
  game.max_steps = 5;  // nobody reaches the goal in 5 steps
  CollectionConfig config;
  config.num_episodes = 3;
  config.max_attempts = 10;
  EXPECT_THROW(Collect(game, config), std::runtime_error);
  config.max_attempts = 2;
  EXPECT_THROW(Collect(game, config), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::toy2d
