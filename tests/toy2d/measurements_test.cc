// The numbers quoted in toy2d/README.md, re-measured (run with
// `ctest -L toy2d -R Measurements -V` or the binary directly to see them).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "toy2d/collect.h"
#include "toy2d/metrics.h"
#include "toy2d/oracle.h"

namespace assistopt::toy2d {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(Measurements, StraightLineTouchRateAndHumanPreventionOverFiveHundredSeeds) {
  const TeacherEffect e = MeasureTeacher(GameConfig{}, {}, HumanConfig{}, 1, 500);
  std::printf(
      "straight line touches %d/500 (%.1f%%); human prevents %d/%d (%.1f%%); "
      "human games touched %d, succeeded %d, steered %d\n",
      e.straight_touched, 100.0 * e.straight_touch_rate(), e.prevented, e.straight_touched,
      100.0 * e.prevented_rate(), e.human_touched, e.human_success, e.human_intervened);
  // README: 215/500 (43.0%), 215/215 prevented.
  EXPECT_NEAR(e.straight_touch_rate(), 0.43, 0.08);
  EXPECT_GE(e.prevented_rate(), 0.97);
}

TEST(Measurements, GameStepsPerSecond) {
  const GameConfig config;
  Game game(config);
  long steps = 0;
  auto t0 = Clock::now();
  for (int i = 0; i < 2000; ++i) {
    game.Reset(i);
    while (!game.done()) {
      game.Step(StraightLineControl(config, game.observation().agent, config.nominal_speed));
      ++steps;
    }
  }
  const double bare = steps / Since(t0);
  InitialTrajectory straight(config);
  ScriptedHuman human(config);
  steps = 0;
  t0 = Clock::now();
  for (int i = 0; i < 2000; ++i) steps += RunEpisode(game, straight, i, &human).steps;
  const double with_human = steps / Since(t0);
  std::printf("Game::Step: %.0f steps/s; RunEpisode with the human: %.0f steps/s\n", bare,
              with_human);
  EXPECT_GT(bare, 1e4);
}

TEST(Measurements, PaperCollectionAndOracle) {
  CollectionReport r;
  Collect(GameConfig{}, CollectionConfig{}, &r);
  std::printf(
      "collection: %d attempts for %d games, %lld steps, p = 1 on %lld (%.1f%%), "
      "%d games with a take-over\n",
      r.attempts, r.kept, r.kept_steps, r.kept_human_steps,
      100.0 * r.kept_human_steps / r.kept_steps, r.kept_with_intervention);
  std::vector<EpisodeResult> oracle;
  for (long long seed = 1; seed <= 100; ++seed)
    oracle.push_back(PlanOracle(GameConfig{}, seed).episode);
  const Metrics m = ComputeMetrics(oracle);
  std::printf("oracle, seeds 1-100: %s\n", m.Describe().c_str());
  EXPECT_EQ(m.reached_and_avoided, 100);
}

}  // namespace
}  // namespace assistopt::toy2d
