#include "toy2d/game.h"

#include <gtest/gtest.h>

#include <cmath>

#include "toy2d/control.h"
#include "toy2d/runner.h"
#include "toy2d/world.h"

namespace assistopt::toy2d {
namespace {

TEST(ContactWorld, ReportsATouchWhenTheCirclesOverlapAndNoneWhenApart) {
  ContactWorld world(4.0, 8.0);
  EXPECT_FALSE(world.Place({10.0, 10.0}, {40.0, 40.0}));
  EXPECT_EQ(world.begin_contacts(), 0);
  EXPECT_TRUE(world.Place({10.0, 10.0}, {20.0, 10.0}));  // distance 10 < 12
  EXPECT_EQ(world.begin_contacts(), 1);
  EXPECT_TRUE(world.Place({10.0, 10.0}, {21.0, 10.0}));  // still touching: no new begin
  EXPECT_EQ(world.begin_contacts(), 1);
  EXPECT_FALSE(world.Place({10.0, 10.0}, {22.5, 10.0}));  // distance 12.5 > 12
  EXPECT_TRUE(world.Place({50.0, 50.0}, {50.0, 50.0}));   // concentric
  EXPECT_EQ(world.begin_contacts(), 2);
}

TEST(ContactWorld, AgreesWithTheCentreDistanceAwayFromTheBoundary) {
  ContactWorld world(4.0, 8.0);
  int checked = 0;
  for (double d = 0.0; d < 30.0; d += 0.37) {
    if (std::abs(d - 12.0) < 0.05) continue;  // float rounding band
    const double angle = 0.1 * d;
    const Eigen::Vector2d a(60.0, 60.0);
    const Eigen::Vector2d o = a + d * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    EXPECT_EQ(world.Place(a, o), d < 12.0) << "distance " << d;
    ++checked;
  }
  EXPECT_GT(checked, 70);
}

TEST(GameConfig, DefaultsAreValidAndBadValuesAreNamed) {
  GameConfig config;
  std::string error;
  EXPECT_TRUE(config.IsValid(&error)) << error;
  config.dt = 0.0;
  EXPECT_FALSE(config.IsValid(&error));
  EXPECT_NE(error.find("dt"), std::string::npos);
  EXPECT_THROW(Game{config}, std::invalid_argument);
}

TEST(ObstaclePath, StaysInTheArenaWithBoundedSpeed) {
  GameConfig config;
  for (long long seed = 0; seed < 50; ++seed) {
    const auto path = ObstaclePath(config, seed, config.max_steps);
    ASSERT_EQ(path.size(), static_cast<size_t>(config.max_steps + 1));
    for (size_t t = 0; t < path.size(); ++t) {
      EXPECT_GE(path[t].minCoeff(), config.obstacle_radius - 1e-9);
      EXPECT_LE(path[t].maxCoeff(), config.arena_size - config.obstacle_radius + 1e-9);
      if (t > 0) {
        EXPECT_LE((path[t] - path[t - 1]).norm(), config.obstacle_max_speed * config.dt + 1e-9);
      }
    }
  }
}

TEST(ObstaclePath, DiffersBetweenSeedsAndRepeatsForOneSeed) {
  GameConfig config;
  const auto a = ObstaclePath(config, 7, 50), b = ObstaclePath(config, 7, 50),
             c = ObstaclePath(config, 8, 50);
  for (size_t t = 0; t < a.size(); ++t) EXPECT_EQ(a[t], b[t]);
  EXPECT_GT((a[0] - c[0]).norm(), 1e-6);
}

// A source that goes anywhere but the goal, with controls far outside the box.
class WildSource final : public ControlSource {
 public:
  Eigen::VectorXd Act(const Observation& /*s*/, int t, StepExtras* /*extras*/) override {
    Eigen::VectorXd u(2);
    u << 500.0 * std::sin(0.3 * t), -300.0 * std::cos(0.7 * t);
    if (t % 17 == 5) u[0] = std::nan("");
    return u;
  }
};

TEST(Game, ObstaclePathIsTheSameWhateverTheAgentDoes) {
  GameConfig config;
  for (long long seed : {3LL, 11LL, 42LL}) {
    InitialTrajectory straight(config);
    WildSource wild;
    const EpisodeResult a = RunEpisode(config, straight, seed);
    const EpisodeResult b = RunEpisode(config, wild, seed);
    InitialTrajectoryConfig noisy;
    noisy.exploration_std = 15.0;
    InitialTrajectory explore(config, noisy);
    ScriptedHuman human(config);
    const EpisodeResult c = RunEpisode(config, explore, seed, &human);
    const auto path = ObstaclePath(config, seed, config.max_steps);
    for (const EpisodeResult* r : {&a, &b, &c}) {
      for (size_t t = 0; t < r->obstacle.size(); ++t) ASSERT_EQ(r->obstacle[t], path[t]);
    }
    EXPECT_NE(a.agent.back(), b.agent.back());
  }
}

TEST(Game, EveryExecutedControlIsInsideTheBox) {
  GameConfig config;
  const core::Box box = config.ControlBox();
  WildSource wild;
  ScriptedHuman human(config);
  for (long long seed = 0; seed < 20; ++seed) {
    const EpisodeResult r = RunEpisode(config, wild, seed, seed % 2 ? &human : nullptr);
    // A long game (the wild controls rarely find the goal; whether one does within 200
    // steps depends on the last bit of rounding, which differs between compilers).
    ASSERT_GT(r.steps, 100);
    for (int t = 0; t < r.steps; ++t) {
      EXPECT_TRUE(box.Contains(r.u[t])) << r.u[t].transpose();
      EXPECT_TRUE(box.Contains(r.u_proposed[t]));
      const Eigen::Vector2d moved = r.agent[t + 1] - r.agent[t];
      EXPECT_LE(moved.cwiseAbs().maxCoeff(), config.u_max * config.dt + 1e-9);
      EXPECT_GE(r.agent[t + 1].minCoeff(), 0.0);
      EXPECT_LE(r.agent[t + 1].maxCoeff(), config.arena_size);
    }
  }
}

TEST(Game, TouchesMatchTheDistanceBetweenCentres) {
  GameConfig config;
  InitialTrajectory straight(config);
  int touching_steps = 0;
  for (long long seed = 0; seed < 40; ++seed) {
    const EpisodeResult r = RunEpisode(config, straight, seed);
    for (int t = 0; t < r.steps; ++t) {
      const double d = (r.agent[t + 1] - r.obstacle[t + 1]).norm();
      if (std::abs(d - config.touch_distance()) < 1e-3) continue;
      EXPECT_EQ(r.touching[t], d < config.touch_distance()) << "seed " << seed << " t " << t;
      touching_steps += r.touching[t];
    }
    EXPECT_EQ(r.touched, r.first_touch_step >= 0);
  }
  EXPECT_GT(touching_steps, 0);
}

TEST(Game, StraightLineReachesTheGoalInAboutFortyFiveSteps) {
  GameConfig config;
  InitialTrajectory straight(config);
  const EpisodeResult r = RunEpisode(config, straight, 5);
  EXPECT_TRUE(r.reached);
  EXPECT_EQ(r.steps, 45);  // ceil((181.02 - 4) / 4)
  EXPECT_LE((r.agent.back() - config.goal()).norm(), config.goal_radius);
}

TEST(Game, EndOnTouchStopsAtTheFirstTouch) {
  GameConfig config;
  config.end_on_touch = true;
  InitialTrajectory straight(config);
  int stopped = 0;
  for (long long seed = 0; seed < 30; ++seed) {
    const EpisodeResult r = RunEpisode(config, straight, seed);
    if (r.touched) {
      EXPECT_EQ(r.steps, r.first_touch_step + 1);
      EXPECT_FALSE(r.reached);
      ++stopped;
    }
  }
  EXPECT_GT(stopped, 0);
}

TEST(Game, StepAfterTheEndThrows) {
  GameConfig config;
  config.max_steps = 3;
  Game game(config);
  EXPECT_THROW(game.Step({0.0, 0.0}), std::logic_error);
  game.Reset(1);
  for (int i = 0; i < 3; ++i) game.Step({1.0, 1.0});
  EXPECT_TRUE(game.done());
  EXPECT_THROW(game.Step({0.0, 0.0}), std::logic_error);
}

TEST(Game, SameSeedGivesTheSameEpisode) {
  GameConfig config;
  InitialTrajectoryConfig noisy;
  noisy.exploration_std = 10.0;
  InitialTrajectory a_source(config, noisy), b_source(config, noisy);
  ScriptedHuman a_human(config), b_human(config);
  Game game(config);
  const EpisodeResult a = RunEpisode(config, a_source, 99, &a_human);
  RunEpisode(game, b_source, 12, &b_human);  // another episode first: no state leaks
  const EpisodeResult b = RunEpisode(game, b_source, 99, &b_human);
  ASSERT_EQ(a.steps, b.steps);
  const core::Episode ea = a.ToEpisode(), eb = b.ToEpisode();
  EXPECT_EQ(ea.x, eb.x);
  EXPECT_EQ(ea.outcome, eb.outcome);
}

}  // namespace
}  // namespace assistopt::toy2d
