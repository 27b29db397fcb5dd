#include "toy2d/runner.h"

#include <limits>
#include <stdexcept>

namespace assistopt::toy2d {

std::string EpisodeResult::outcome() const {
  if (reached) return touched ? "reached_touched" : "success";
  return touched ? "touch" : "timeout";
}

core::Episode EpisodeResult::ToEpisode() const {
  core::Episode episode;
  episode.task = "toy2d";
  episode.seed = seed;
  episode.outcome = outcome();
  episode.x.resize(steps, 7);
  for (int t = 0; t < steps; ++t) {
    episode.x.row(t) << agent[t].x(), agent[t].y(), obstacle[t].x(), obstacle[t].y(), u[t].x(),
        u[t].y(), p[t];
  }
  episode.extra["steps"] = std::to_string(steps);
  episode.extra["human_steps"] = std::to_string(human_steps);
  episode.extra["human_interventions"] = std::to_string(human_interventions);
  episode.extra["touch_steps"] = std::to_string(touch_steps);
  return episode;
}

EpisodeResult RunEpisode(const GameConfig& config, ControlSource& source, long long seed,
                         ScriptedHuman* human) {
  Game game(config);
  return RunEpisode(game, source, seed, human);
}

EpisodeResult RunEpisode(Game& game, ControlSource& source, long long seed, ScriptedHuman* human) {
  EpisodeResult result;
  result.seed = seed;
  Observation s = game.Reset(seed);
  source.Reset(seed);
  if (human) human->Reset(seed);
  const int max_steps = game.config().max_steps;
  result.agent.reserve(max_steps + 1);
  result.obstacle.reserve(max_steps + 1);
  result.agent.push_back(s.agent);
  result.obstacle.push_back(s.obstacle);
  StepExtras extras;
  bool previous_human = false;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  while (!game.done()) {
    const int t = game.t();
    extras.clear();
    Eigen::VectorXd proposed = source.Act(s, t, &extras);
    if (proposed.size() != 2) {
      throw std::invalid_argument("toy2d::RunEpisode: the control source returned " +
                                  std::to_string(proposed.size()) + " values at step " +
                                  std::to_string(t) + ", expected 2");
    }
    game.control_box().Project(proposed);
    Eigen::Vector2d u = proposed;
    double p = 0.0;
    if (human) {
      const ScriptedHuman::Decision decision = human->Decide(s, u, t);
      if (decision.override) {
        u = decision.u;
        p = 1.0;
      }
    }
    Eigen::VectorXd executed = u;
    game.control_box().Project(executed);
    u = executed;
    source.OnExecuted(executed, p, t);
    const StepResult step = game.Step(u);
    s = step.observation;

    result.u_proposed.push_back(proposed);
    result.u.push_back(step.u_executed);
    result.p.push_back(p);
    result.touching.push_back(step.touching);
    result.agent.push_back(s.agent);
    result.obstacle.push_back(s.obstacle);
    if (p > 0.5) {
      ++result.human_steps;
      if (!previous_human) ++result.human_interventions;
    }
    previous_human = p > 0.5;
    for (const auto& [key, value] : extras) {
      auto& series = result.extras[key];
      series.resize(t, nan);  // a key that appears late is NaN before
      series.push_back(value);
    }
  }
  result.steps = game.t();
  for (auto& [key, series] : result.extras) series.resize(result.steps, nan);
  result.reached = game.reached();
  result.touched = game.touched();
  result.touch_steps = game.touch_steps();
  result.first_touch_step = game.first_touch_step();
  return result;
}

}  // namespace assistopt::toy2d
