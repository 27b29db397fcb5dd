#include "toy2d/collect.h"

#include <stdexcept>

#include "core/layout.h"

namespace assistopt::toy2d {

bool CollectionConfig::IsValid(std::string* error) const {
  if (num_episodes < 1 || num_episodes > 100000) {
    if (error) *error = "toy2d::CollectionConfig.num_episodes must lie in [1, 100000]";
    return false;
  }
  if (max_attempts > 10000000) {
    if (error) *error = "toy2d::CollectionConfig.max_attempts must be <= 1e7";
    return false;
  }
  if (max_attempts < num_episodes) {
    if (error) *error = "toy2d::CollectionConfig.max_attempts must be >= num_episodes";
    return false;
  }
  return initial.IsValid(error) && human.IsValid(error);
}

core::Dataset Collect(const GameConfig& game_config, const CollectionConfig& config,
                      CollectionReport* report, std::vector<EpisodeResult>* kept_results) {
  std::string error;
  if (!config.IsValid(&error)) throw std::invalid_argument(error);
  GameConfig play = game_config;
  if (config.stop_on_touch) play.end_on_touch = true;
  Game game(play);
  InitialTrajectory initial(play, config.initial);
  ScriptedHuman human(play, config.human);
  CollectionReport local;
  CollectionReport& r = report ? *report : local;
  r = CollectionReport{};
  core::Dataset dataset;
  dataset.layout = core::Layout::Toy2d();
  if (kept_results) kept_results->clear();
  for (int i = 0; r.kept < config.num_episodes; ++i) {
    if (i >= config.max_attempts) {
      throw std::runtime_error("toy2d::Collect: only " + std::to_string(r.kept) + " of " +
                               std::to_string(config.num_episodes) + " successful games in " +
                               std::to_string(config.max_attempts) + " attempts");
    }
    const long long seed = config.first_seed + i;
    EpisodeResult result = RunEpisode(game, initial, seed, &human);
    ++r.attempts;
    if (result.touched) {
      ++r.discarded_touch;
      continue;
    }
    if (!result.reached) {
      ++r.discarded_timeout;
      continue;
    }
    ++r.kept;
    r.kept_seeds.push_back(seed);
    r.kept_steps += result.steps;
    r.kept_human_steps += result.human_steps;
    r.kept_with_intervention += result.human_steps > 0;
    dataset.episodes.push_back(result.ToEpisode());
    if (kept_results) kept_results->push_back(std::move(result));
  }
  return dataset;
}

TeacherEffect MeasureTeacher(const GameConfig& game_config, const InitialTrajectoryConfig& initial,
                             const HumanConfig& human_config, long long first_seed, int num_seeds) {
  Game game(game_config);
  InitialTrajectory straight(game_config, InitialTrajectoryConfig{initial.speed, 0.0, 0.8});
  InitialTrajectory source(game_config, initial);
  ScriptedHuman human(game_config, human_config);
  TeacherEffect effect;
  for (int i = 0; i < num_seeds; ++i) {
    const long long seed = first_seed + i;
    const EpisodeResult alone = RunEpisode(game, straight, seed, nullptr);
    const EpisodeResult helped = RunEpisode(game, source, seed, &human);
    ++effect.seeds;
    effect.straight_touched += alone.touched;
    effect.human_touched += helped.touched;
    effect.prevented += alone.touched && !helped.touched;
    effect.human_reached += helped.reached;
    effect.human_success += helped.success();
    effect.human_intervened += helped.human_steps > 0;
  }
  return effect;
}

}  // namespace assistopt::toy2d
