// YAML <-> Toy2dExperimentConfig from one declaration per field (BindToy2d): the reader,
// the JSON writer (run records; the sweep's cache keys hash its result-only form) and the
// key reference all visit the same list. Every key is optional (the struct defaults
// apply); an unknown key or a value of the wrong type is an error naming the file and the
// dotted key, so a typo never silently falls back to a default.
#include <yaml-cpp/yaml.h>

#include <stdexcept>

#include "experiments/config_binding.h"
#include "experiments/toy2d_experiment.h"

namespace assistopt::experiments {

namespace {

template <typename V>
void BindGame(V& v, toy2d::GameConfig& g) {
  v("arena_size", g.arena_size);
  v("start_x", g.start_x);
  v("start_y", g.start_y);
  v("goal_x", g.goal_x);
  v("goal_y", g.goal_y);
  v("goal_radius", g.goal_radius);
  v("dt", g.dt);
  v("agent_radius", g.agent_radius);
  v("obstacle_radius", g.obstacle_radius);
  v("u_max", g.u_max);
  v("nominal_speed", g.nominal_speed);
  v("obstacle_start_x", g.obstacle_start_x);
  v("obstacle_start_y", g.obstacle_start_y);
  v("obstacle_start_spread", g.obstacle_start_spread);
  v("obstacle_max_speed", g.obstacle_max_speed);
  v("obstacle_turn_std", g.obstacle_turn_std);
  v("obstacle_speed_std", g.obstacle_speed_std);
  v("max_steps", g.max_steps);
  v("end_on_touch", g.end_on_touch);
  v("clamp_agent_to_arena", g.clamp_agent_to_arena);
}

template <typename V>
void BindHuman(V& v, toy2d::HumanConfig& h) {
  v("lookahead_steps", h.lookahead_steps);
  v("margin_min", h.margin_min);
  v("margin_max", h.margin_max);
  v("reaction_delay_min", h.reaction_delay_min);
  v("reaction_delay_max", h.reaction_delay_max);
  v("steer_extra", h.steer_extra);
  v("release_extra", h.release_extra);
  v("release_steps", h.release_steps);
  v("speed", h.speed);
  v("heading_step_deg", h.heading_step_deg);
  v("max_deviation_deg", h.max_deviation_deg);
  v("heading_noise_deg", h.heading_noise_deg);
}

template <typename V>
void BindToy2d(V& v, Toy2dExperimentConfig& c) {
  v.Child("game", [&](auto& s) { BindGame(s, c.game); });
  v.Child("collection", [&](auto& s) {
    s("datasets", c.datasets);
    s("num_episodes", c.collection.num_episodes);
    s("first_seed", c.collection.first_seed);
    s("max_attempts", c.collection.max_attempts);
    s("stop_on_touch", c.collection.stop_on_touch);
    s.Child("initial", [&](auto& i) {
      i("speed", c.collection.initial.speed);
      i("exploration_std", c.collection.initial.exploration_std);
      i("exploration_correlation", c.collection.initial.exploration_correlation);
    });
    s.Child("human", [&](auto& h) { BindHuman(h, c.collection.human); });
  });
  v.Child("training", [&](auto& s) {
    BindTrainerOptions(s, c.training);
    s("checkpoints", c.checkpoints, FieldRole::kRunOnly);
    s("checkpoint_every", c.training.checkpoint_every, FieldRole::kRunOnly);
    s("seeds", c.training_seeds);
    s("select_on", c.selection.on);
    s("select_every", c.selection.every);
    s("select_episodes", c.selection.episodes);
    s("select_first_seed", c.selection.first_seed);
  });
  v.Child("evaluation", [&](auto& s) {
    s("episodes", c.episodes);
    s("first_seed", c.first_eval_seed);
    s("solver", c.solver);
    s("solver_options", c.solver_options);
    s("iterations", c.budget.max_iterations);
    s("beta_u", c.beta_u);
    s("beta_p", c.beta_p);
    s("start", c.start);
    s("delta_window", c.delta_window);
    s("horizon", c.horizon);
    s("p_constraint", c.p_constraint);
    s("p_max", c.p_max);
    s("diagnostic_clearance", c.diagnostic_clearance);
    s("ensemble", c.ensemble);
    s("float_pass", c.float_pass);
    s("threads", c.threads, FieldRole::kRunOnly);
    s("figure_seed_index", c.figure_seed_index, FieldRole::kRunOnly);
  });
  // shifts: [{name: faster_obstacle, game: {obstacle_max_speed: 30.0}}, ...]: each the
  // config's game (read above) with the listed keys changed.
  v.List("shifts", c.shifts, GameShift{"", c.game}, [](auto& s, GameShift& g) {
    s("name", g.name);
    s.Child("game", [&](auto& gs) { BindGame(gs, g.game); });
  });
  v.Child("solver_table", [&](auto& s) {
    s("solvers", c.table_solvers);
    s("episodes", c.table_episodes);
    s("horizon", c.table_horizon);
    s("p_max", c.table_p_max);
  });
}

Toy2dExperimentConfig FromYaml(const YAML::Node& root, const std::string& path) {
  Toy2dExperimentConfig c;
  YamlReader r(Section(root, path, ""));
  BindToy2d(r, c);
  r.Finish();
  std::string why;
  if (!c.IsValid(&why)) throw std::runtime_error(path + ": " + why);
  return c;
}

}  // namespace

Toy2dExperimentConfig LoadToy2dConfig(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path, "config");
  return FromYaml(root, path);
}

Toy2dExperimentConfig ParseToy2dConfig(const std::string& yaml, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(name + ": not valid YAML: " + e.what());
  }
  return FromYaml(root, name);
}

nlohmann::json ToJson(const Toy2dExperimentConfig& config, bool result_only) {
  Toy2dExperimentConfig c = config;  // the binder takes references
  nlohmann::json j = nlohmann::json::object();
  JsonWriter w(&j, result_only);
  BindToy2d(w, c);
  return j;
}

std::vector<ConfigKey> Toy2dConfigKeys() {
  Toy2dExperimentConfig c;
  std::vector<ConfigKey> keys;
  KeyLister l(&keys);
  BindToy2d(l, c);
  return keys;
}

std::string Toy2dKeyReference() {
  return "<!-- written by `assistopt toy2d keys > docs/config/toy2d_keys.md`; the test "
         "Toy2dConfig.TheKeyReferenceIsCurrent fails when it is stale -->\n"
         "# Keys of a toy2d config (`experiments/toy2d/*.yaml`)\n\n"
         "Every key is optional; the default is the struct's (`experiments/toy2d/paper.yaml` "
         "sets most of them). Role *result*: the key can change data, models or numbers and is "
         "part of the sweep's model keys and point ids; *run only*: it changes how a run "
         "executes, never what it computes.\n\n" +
         KeyReferenceMarkdown(Toy2dConfigKeys());
}

}  // namespace assistopt::experiments
