// YAML <-> Toy2dExperimentConfig. Every key is optional (the struct defaults
// apply); an unknown key or a value of the wrong type is an error naming the
// file and the dotted key, so a typo never silently falls back to a default.
#include <yaml-cpp/yaml.h>

#include <set>
#include <stdexcept>

#include "experiments/config_section.h"
#include "experiments/toy2d_experiment.h"

namespace assistopt::experiments {

namespace {

void ReadGame(Section s, toy2d::GameConfig* g) {
  s.Get("arena_size", &g->arena_size);
  s.Get("start_x", &g->start_x);
  s.Get("start_y", &g->start_y);
  s.Get("goal_x", &g->goal_x);
  s.Get("goal_y", &g->goal_y);
  s.Get("goal_radius", &g->goal_radius);
  s.Get("dt", &g->dt);
  s.Get("agent_radius", &g->agent_radius);
  s.Get("obstacle_radius", &g->obstacle_radius);
  s.Get("u_max", &g->u_max);
  s.Get("nominal_speed", &g->nominal_speed);
  s.Get("obstacle_start_x", &g->obstacle_start_x);
  s.Get("obstacle_start_y", &g->obstacle_start_y);
  s.Get("obstacle_start_spread", &g->obstacle_start_spread);
  s.Get("obstacle_max_speed", &g->obstacle_max_speed);
  s.Get("obstacle_turn_std", &g->obstacle_turn_std);
  s.Get("obstacle_speed_std", &g->obstacle_speed_std);
  s.Get("max_steps", &g->max_steps);
  s.Get("end_on_touch", &g->end_on_touch);
  s.Get("clamp_agent_to_arena", &g->clamp_agent_to_arena);
  s.Finish();
}

void ReadHuman(Section s, toy2d::HumanConfig* h) {
  s.Get("lookahead_steps", &h->lookahead_steps);
  s.Get("margin_min", &h->margin_min);
  s.Get("margin_max", &h->margin_max);
  s.Get("reaction_delay_min", &h->reaction_delay_min);
  s.Get("reaction_delay_max", &h->reaction_delay_max);
  s.Get("steer_extra", &h->steer_extra);
  s.Get("release_extra", &h->release_extra);
  s.Get("release_steps", &h->release_steps);
  s.Get("speed", &h->speed);
  s.Get("heading_step_deg", &h->heading_step_deg);
  s.Get("max_deviation_deg", &h->max_deviation_deg);
  s.Get("heading_noise_deg", &h->heading_noise_deg);
  s.Finish();
}

}  // namespace

namespace {
Toy2dExperimentConfig FromYaml(const YAML::Node& root, const std::string& path);
// The config's spelling of a start point (evaluation.start).
const char* StartPointName(core::StartPoint start) {
  return start == core::StartPoint::kPredicted ? "predicted" : "previous";
}

}  // namespace

Toy2dExperimentConfig LoadToy2dConfig(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot open the config file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": not valid YAML: " + e.what());
  }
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

namespace {
Toy2dExperimentConfig FromYaml(const YAML::Node& root, const std::string& path) {
  Toy2dExperimentConfig c;
  Section top(root, path, "");
  ReadGame(top.Child("game"), &c.game);

  Section col = top.Child("collection");
  col.Get("datasets", &c.datasets);
  col.Get("num_episodes", &c.collection.num_episodes);
  col.Get("first_seed", &c.collection.first_seed);
  col.Get("max_attempts", &c.collection.max_attempts);
  col.Get("stop_on_touch", &c.collection.stop_on_touch);
  Section init = col.Child("initial");
  init.Get("speed", &c.collection.initial.speed);
  init.Get("exploration_std", &c.collection.initial.exploration_std);
  init.Get("exploration_correlation", &c.collection.initial.exploration_correlation);
  init.Finish();
  ReadHuman(col.Child("human"), &c.collection.human);
  col.Finish();

  Section tr = top.Child("training");
  tr.Get("hidden", &c.training.hidden);
  tr.Get("epochs", &c.training.epochs);
  tr.Get("batch_size", &c.training.batch_size);
  tr.Get("learning_rate", &c.training.adam.learning_rate);
  tr.Get("alpha_s", &c.training.loss.alpha_s);
  tr.Get("alpha_u", &c.training.loss.alpha_u);
  tr.Get("alpha_p", &c.training.loss.alpha_p);
  tr.Get("validation_fraction", &c.training.validation_fraction);
  tr.Get("patience", &c.training.patience);
  tr.Get("u_noise_std", &c.training.u_noise_std);
  tr.Get("gradient_clip_norm", &c.training.gradient_clip_norm);
  tr.Get("progress_every", &c.training.progress_every);
  tr.Get("seeds", &c.training_seeds);
  tr.Get("select_on", &c.selection.on);
  tr.Get("select_every", &c.selection.every);
  tr.Get("select_episodes", &c.selection.episodes);
  tr.Get("select_first_seed", &c.selection.first_seed);
  tr.Finish();

  Section ev = top.Child("evaluation");
  ev.Get("episodes", &c.episodes);
  ev.Get("first_seed", &c.first_eval_seed);
  ev.Get("solver", &c.solver);
  ev.Get("solver_options", &c.solver_options);
  ev.Get("iterations", &c.budget.max_iterations);
  ev.Get("beta_u", &c.beta_u);
  ev.Get("beta_p", &c.beta_p);
  std::string start = StartPointName(c.start);
  ev.Get("start", &start);
  if (start == "predicted") {
    c.start = core::StartPoint::kPredicted;
  } else if (start == "previous") {
    c.start = core::StartPoint::kPrevious;
  } else {
    ev.Fail("evaluation.start", "must be 'predicted' or 'previous', got '" + start + "'");
  }
  ev.Get("delta_window", &c.delta_window);
  ev.Get("horizon", &c.horizon);
  ev.Get("p_constraint", &c.p_constraint);
  ev.Get("p_max", &c.p_max);
  ev.Get("diagnostic_clearance", &c.diagnostic_clearance);
  ev.Get("threads", &c.threads);
  ev.Get("figure_seed_index", &c.figure_seed_index);
  ev.Get("ensemble", &c.ensemble);
  ev.Finish();

  // shifts: [{name: faster_obstacle, game: {obstacle_max_speed: 30.0}}, ...]: each the
  // config's game with the listed keys changed.
  for (Section shift : top.Children("shifts")) {
    GameShift g;
    g.game = c.game;
    shift.Get("name", &g.name);
    ReadGame(shift.Child("game"), &g.game);
    shift.Finish();
    c.shifts.push_back(std::move(g));
  }

  Section st = top.Child("solver_table");
  st.Get("solvers", &c.table_solvers);
  st.Get("episodes", &c.table_episodes);
  st.Get("horizon", &c.table_horizon);
  st.Get("p_max", &c.table_p_max);
  st.Finish();
  top.Finish();

  std::string why;
  if (!c.IsValid(&why)) throw std::runtime_error(path + ": " + why);
  return c;
}
}  // namespace

namespace {
nlohmann::json GameJson(const toy2d::GameConfig& g) {
  return {{"arena_size", g.arena_size},
          {"start_x", g.start_x},
          {"start_y", g.start_y},
          {"goal_x", g.goal_x},
          {"goal_y", g.goal_y},
          {"goal_radius", g.goal_radius},
          {"dt", g.dt},
          {"agent_radius", g.agent_radius},
          {"obstacle_radius", g.obstacle_radius},
          {"u_max", g.u_max},
          {"nominal_speed", g.nominal_speed},
          {"obstacle_start_x", g.obstacle_start_x},
          {"obstacle_start_y", g.obstacle_start_y},
          {"obstacle_start_spread", g.obstacle_start_spread},
          {"obstacle_max_speed", g.obstacle_max_speed},
          {"obstacle_turn_std", g.obstacle_turn_std},
          {"obstacle_speed_std", g.obstacle_speed_std},
          {"max_steps", g.max_steps},
          {"end_on_touch", g.end_on_touch},
          {"clamp_agent_to_arena", g.clamp_agent_to_arena}};
}
}  // namespace

nlohmann::json ToJson(const Toy2dExperimentConfig& c) {
  const toy2d::HumanConfig& h = c.collection.human;
  const toy2d::InitialTrajectoryConfig& i = c.collection.initial;
  nlohmann::json shifts = nlohmann::json::array();
  for (const GameShift& s : c.shifts)
    shifts.push_back({{"name", s.name}, {"game", GameJson(s.game)}});
  // Every key the loader reads for the data and the model (the sweep hashes these to cache models).
  return {
      {"game", GameJson(c.game)},
      {"collection",
       {{"datasets", c.datasets},
        {"num_episodes", c.collection.num_episodes},
        {"first_seed", c.collection.first_seed},
        {"max_attempts", c.collection.max_attempts},
        {"stop_on_touch", c.collection.stop_on_touch},
        {"exploration_std", i.exploration_std},
        {"exploration_correlation", i.exploration_correlation},
        {"initial_speed", i.speed},
        {"human",
         {{"lookahead_steps", h.lookahead_steps},
          {"margin_min", h.margin_min},
          {"margin_max", h.margin_max},
          {"reaction_delay_min", h.reaction_delay_min},
          {"reaction_delay_max", h.reaction_delay_max},
          {"steer_extra", h.steer_extra},
          {"release_extra", h.release_extra},
          {"release_steps", h.release_steps},
          {"speed", h.speed},
          {"heading_step_deg", h.heading_step_deg},
          {"max_deviation_deg", h.max_deviation_deg},
          {"heading_noise_deg", h.heading_noise_deg}}}}},
      {"training",
       {{"hidden", c.training.hidden},
        {"epochs", c.training.epochs},
        {"batch_size", c.training.batch_size},
        {"learning_rate", c.training.adam.learning_rate},
        {"alpha_s", c.training.loss.alpha_s},
        {"alpha_u", c.training.loss.alpha_u},
        {"alpha_p", c.training.loss.alpha_p},
        {"validation_fraction", c.training.validation_fraction},
        {"patience", c.training.patience},
        {"u_noise_std", c.training.u_noise_std},
        {"gradient_clip_norm", c.training.gradient_clip_norm},
        {"seeds", c.training_seeds},
        {"select_on", c.selection.on},
        {"select_every", c.selection.every},
        {"select_episodes", c.selection.episodes},
        {"select_first_seed", c.selection.first_seed}}},
      {"evaluation",
       {{"episodes", c.episodes},
        {"first_seed", c.first_eval_seed},
        {"solver", c.solver},
        {"solver_options", c.solver_options},
        {"iterations", c.budget.max_iterations},
        {"beta_u", c.beta_u},
        {"beta_p", c.beta_p},
        {"start", StartPointName(c.start)},
        {"delta_window", c.delta_window},
        {"horizon", c.horizon},
        {"p_constraint", c.p_constraint},
        {"p_max", c.p_max},
        {"diagnostic_clearance", c.diagnostic_clearance},
        {"ensemble", c.ensemble}}},
      {"shifts", shifts},
      {"solver_table",
       {{"solvers", c.table_solvers},
        {"episodes", c.table_episodes},
        {"horizon", c.table_horizon},
        {"p_max", c.table_p_max}}},
  };
}

}  // namespace assistopt::experiments
