#include "toy2d/runner.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "core/layout.h"

namespace assistopt::toy2d {
namespace {

// Reports extras and records what OnExecuted told it.
class RecordingSource final : public ControlSource {
 public:
  void Reset(long long seed) override {
    reset_seed = seed;
    executed.clear();
  }
  Eigen::VectorXd Act(const Observation& s, int t, StepExtras* extras) override {
    (*extras)["p_pred"] = 0.01 * t;
    if (t % 2 == 0) (*extras)["even"] = 1.0;
    last_s = s;
    return Eigen::Vector2d(30.0, 25.0);
  }
  void OnExecuted(const Eigen::VectorXd& u, double p, int t) override {
    executed.push_back({u[0], u[1], p, double(t)});
  }
  long long reset_seed = -1;
  Observation last_s;
  std::vector<std::array<double, 4>> executed;
};

TEST(RunEpisode, RecordsTrajectoriesControlsAndExtras) {
  GameConfig config;
  RecordingSource source;
  const EpisodeResult r = RunEpisode(config, source, 17);
  EXPECT_EQ(source.reset_seed, 17);
  ASSERT_GT(r.steps, 0);
  EXPECT_EQ(r.agent.size(), size_t(r.steps + 1));
  EXPECT_EQ(r.obstacle.size(), size_t(r.steps + 1));
  EXPECT_EQ(r.u.size(), size_t(r.steps));
  EXPECT_EQ(r.p.size(), size_t(r.steps));
  ASSERT_EQ(source.executed.size(), size_t(r.steps));
  for (int t = 0; t < r.steps; ++t) {
    EXPECT_DOUBLE_EQ(r.extras.at("p_pred")[t], 0.01 * t);
    EXPECT_EQ(std::isnan(r.extras.at("even")[t]), t % 2 == 1);
    EXPECT_EQ(source.executed[t][3], t);
    EXPECT_EQ(source.executed[t][0], r.u[t].x());
    EXPECT_EQ(source.executed[t][2], 0.0);  // no human
    EXPECT_EQ(r.p[t], 0.0);
    const Eigen::Vector2d expected = r.agent[t] + config.dt * r.u[t];
    EXPECT_NEAR((r.agent[t + 1] - expected.cwiseMin(config.arena_size)).norm(), 0.0, 1e-9);
  }
}

TEST(RunEpisode, ConvertsToACoreEpisodeInTheToyLayout) {
  GameConfig config;
  InitialTrajectory straight(config);
  ScriptedHuman human(config);
  const EpisodeResult r = RunEpisode(config, straight, 4, &human);  // a game the human steers
  ASSERT_GT(r.human_steps, 0);
  const core::Episode e = r.ToEpisode();
  const core::Layout layout = core::Layout::Toy2d();
  ASSERT_EQ(e.x.cols(), layout.dim());
  ASSERT_EQ(e.length(), r.steps);
  EXPECT_EQ(e.task, "toy2d");
  EXPECT_EQ(e.seed, 4);
  EXPECT_EQ(e.outcome, r.outcome());
  for (int t = 0; t < r.steps; ++t) {
    EXPECT_EQ(e.x(t, layout.IndexOf("agent_x")), r.agent[t].x());
    EXPECT_EQ(e.x(t, layout.IndexOf("obstacle_y")), r.obstacle[t].y());
    EXPECT_EQ(e.x(t, layout.IndexOf("u_x")), r.u[t].x());
    EXPECT_EQ(e.x(t, layout.IndexOf("u_y")), r.u[t].y());
    EXPECT_EQ(e.x(t, layout.p_index()), r.p[t]);
  }
  EXPECT_EQ(e.extra.at("human_steps"), std::to_string(r.human_steps));
  core::Dataset dataset{layout, {e}};
  EXPECT_NO_THROW(dataset.Validate());
}

class WrongSize final : public ControlSource {
 public:
  Eigen::VectorXd Act(const Observation&, int, StepExtras*) override {
    return Eigen::VectorXd::Zero(3);
  }
};

TEST(RunEpisode, RejectsAControlOfTheWrongSize) {
  WrongSize source;
  EXPECT_THROW(RunEpisode(GameConfig{}, source, 1), std::invalid_argument);
}

TEST(EpisodeResult, NamesItsOutcome) {
  EpisodeResult r;
  r.reached = true;
  EXPECT_EQ(r.outcome(), "success");
  r.touched = true;
  EXPECT_EQ(r.outcome(), "reached_touched");
  r.reached = false;
  EXPECT_EQ(r.outcome(), "touch");
  r.touched = false;
  EXPECT_EQ(r.outcome(), "timeout");
}

}  // namespace
}  // namespace assistopt::toy2d
