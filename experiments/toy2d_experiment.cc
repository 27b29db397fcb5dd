#include "experiments/toy2d_experiment.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "core/message.h"
#include "solvers/registry.h"

namespace assistopt::experiments {

namespace {

// The parts' messages name their structs ("toy2d::GameConfig.dt = 0: ..."); a config's
// user reads dotted keys ("game.dt = 0: ...").
std::string DottedKeys(std::string message) {
  static const std::pair<const char*, const char*> kPrefixes[] = {
      {"toy2d::GameConfig.", "game."},
      {"toy2d::CollectionConfig.", "collection."},
      {"toy2d::HumanConfig.", "collection.human."},
      {"toy2d::InitialTrajectoryConfig.", "collection.initial."},
      {"trainer options: ", "training: "}};
  for (const auto& [from, to] : kPrefixes) {
    for (size_t at = message.find(from); at != std::string::npos; at = message.find(from, at)) {
      message.replace(at, std::strlen(from), to);
    }
  }
  return message;
}
}  // namespace

bool Toy2dExperimentConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  // The parts' own checks, their messages given the config's dotted keys (issue 15 D5).
  std::string why;
  if (!game.IsValid(&why)) return fail(DottedKeys(why));
  if (!collection.IsValid(&why)) return fail(DottedKeys(why));
  if (!training.IsValid(&why)) return fail(DottedKeys(why));
  if (training_seeds.empty()) return fail("training.seeds must not be empty");
  // 0 epochs wrote the random initial weights as "the trained model" (hostile input).
  if (training.epochs < 1) return fail("training.epochs must be >= 1 (0 trains nothing)");
  // Upper bounds (issue 15 D6): each far beyond a sensible run, below what only exhausts time.
  if (episodes <= 0 || episodes > 1000000) return fail("evaluation.episodes must lie in [1, 1e6]");
  if (table_episodes < 0 || table_episodes > 1000000)
    return fail("solver_table.episodes must lie in [0, 1e6]");
  if (!budget.IsValid(error)) return false;
  if (budget.max_iterations > 100000) return fail("evaluation.iterations must be <= 1e5");
  if (threads > 256) return fail("evaluation.threads must be <= 256");
  if (horizon > 100 || table_horizon > 100)
    return fail("evaluation.horizon and solver_table.horizon must be <= 100");
  if (figure_seed_index < 0 || figure_seed_index >= episodes) {
    return fail("evaluation.figure_seed_index must lie in [0, evaluation.episodes)");
  }
  // 1e6 bounds the betas far beyond any use (the sweeps go to 100), below where the cost
  // overflows (1e308 ran on with rc 0 and other numbers: hostile input).
  if (!(beta_u >= 0 && beta_p >= 0 && beta_u <= 1e6 && beta_p <= 1e6))
    return fail("evaluation.beta_u and beta_p must lie in [0, 1e6] (beta_u " +
                core::NumberText(beta_u) + ", beta_p " + core::NumberText(beta_p) + ")");
  // The solver and its options through the registry, before any work (issue 15 D5: an
  // unknown solver or a bad option was found after collection and training).
  try {
    solvers::MakeOptimizer(solver, solver_options);
  } catch (const std::invalid_argument& e) {
    return fail("evaluation.solver / evaluation.solver_options: " + std::string(e.what()));
  }
  if (threads <= 0) return fail("threads must be > 0");
  if (table_horizon < 1) return fail("solver_table.horizon must be >= 1");
  if (horizon < 1) return fail("evaluation.horizon must be >= 1");
  if (!(p_max > 0 && p_max < 1)) return fail("evaluation.p_max must be in (0, 1)");
  if (!(diagnostic_clearance > 0 && std::isfinite(diagnostic_clearance)))
    return fail("evaluation.diagnostic_clearance must be finite and > 0");
  if (!(table_p_max > 0 && table_p_max < 1)) return fail("solver_table.p_max must be in (0, 1)");
  if (datasets < 1 || datasets > 100)
    return fail("collection.datasets must be in [1, 100], got " + std::to_string(datasets));
  // Seeds stay far from the int64 edge, so first + datasets * attempts cannot overflow.
  constexpr long long kSeedLimit = 1LL << 52;
  if (collection.first_seed < 0 || collection.first_seed > kSeedLimit || first_eval_seed < 0 ||
      first_eval_seed > kSeedLimit) {
    return fail("collection.first_seed and evaluation.first_seed must be in [0, 2^52]");
  }
  for (const GameShift& shift : shifts) {
    if (shift.name.empty()) return fail("shifts: every shift needs a name");
    if (!shift.game.IsValid(&why)) return fail("shifts." + shift.name + ": " + DottedKeys(why));
    for (const GameShift& other : shifts) {
      if (&other != &shift && other.name == shift.name)
        return fail("shifts: the name '" + shift.name + "' is used twice");
    }
  }
  if (selection.on != "loss" && selection.on != "reach_and_avoid") {
    return fail("training.select_on must be 'loss' or 'reach_and_avoid', got '" + selection.on +
                "'");
  }
  if (selection.every < 1) return fail("training.select_every must be >= 1");
  if (selection.episodes < 1 || selection.episodes > 10000)
    return fail("training.select_episodes must be in [1, 10000]");
  if (selection.first_seed < 0 || selection.first_seed > kSeedLimit) {
    return fail("training.select_first_seed must be in [0, 2^52]");
  }
  // Seed ranges are half-open: [a0, a1) and [b0, b1) share a seed when each starts before the other
  // ends.
  auto overlap = [](long long a0, long long a1, long long b0, long long b1) {
    return a0 < b1 && b0 < a1;
  };
  // Every dataset's games: [first_seed, first_seed + datasets * max_attempts).
  const long long collection_end =
      collection.first_seed + static_cast<long long>(datasets) * collection.max_attempts;
  const long long eval_end = first_eval_seed + episodes;
  if (overlap(first_eval_seed, eval_end, collection.first_seed, collection_end)) {
    return fail("evaluation seeds [" + std::to_string(first_eval_seed) + ", +" +
                std::to_string(episodes) + ") overlap the collection seeds [" +
                std::to_string(collection.first_seed) + ", " + std::to_string(collection_end) +
                ")");
  }
  // The selection games are seeds of their own, apart from the evaluation and the data.
  if (selection.by_control()) {
    const long long a = selection.first_seed, b = selection.first_seed + selection.episodes;
    if (overlap(a, b, first_eval_seed, eval_end)) {
      return fail("training.select_first_seed: the selection games [" + std::to_string(a) + ", " +
                  std::to_string(b) + ") overlap the evaluation seeds");
    }
    if (overlap(a, b, collection.first_seed, collection_end)) {
      return fail("training.select_first_seed: the selection games [" + std::to_string(a) + ", " +
                  std::to_string(b) + ") overlap the collection seeds");
    }
  }
  for (const auto& name : table_solvers) {
    const auto names = solvers::RegisteredSolverNames();
    if (std::find(names.begin(), names.end(), name) == names.end())
      return fail("unknown solver '" + name + "'");
  }
  return true;
}

toy2d::CollectionConfig Toy2dExperimentConfig::CollectionFor(int k) const {
  if (k < 0 || k >= datasets)
    throw std::out_of_range("dataset " + std::to_string(k) + " of " + std::to_string(datasets));
  toy2d::CollectionConfig c = collection;
  c.first_seed = collection.first_seed + static_cast<long long>(k) * collection.max_attempts;
  return c;
}

core::TrainerOptions Toy2dExperimentConfig::TrainingFor(long long training_seed) const {
  core::TrainerOptions options = training;
  options.seed = static_cast<uint64_t>(training_seed);
  if (!selection.by_control()) return options;
  Toy2dExperimentConfig scoring = *this;
  scoring.threads = 1;  // inside a training job; the sweep already runs jobs in parallel
  const Condition bp_up = PaperCondition("bp_up");
  options.score_every = selection.every;
  options.snapshot_score = [scoring, bp_up](const core::AutoregressiveModel& model) {
    return Evaluate(model, scoring, bp_up, scoring.selection.episodes, scoring.selection.first_seed)
        .metrics.reach_and_avoid_rate;
  };
  return options;
}

core::ControllerOptions Toy2dExperimentConfig::ControllerBase() const {
  core::ControllerOptions o;
  o.budget = budget;
  o.start = start;
  o.objective.beta_s = 0.0;  // s_ref is not set in the toy (paper 3.2)
  o.objective.delta_window = delta_window;
  return o;
}

std::vector<Condition> Toy2dExperimentConfig::PaperConditions() const {
  Condition base;
  base.controller = ControllerBase();
  base.solver = solver;
  base.solver_options = solver_options;
  base.controller.objective.horizon = horizon;
  base.controller.objective.float_pass = float_pass && horizon == 1;
  base.controller.objective.p_constraint = p_constraint;
  base.controller.objective.p_max = p_max;
  auto with = [&](const char* name, bool optimize, double b_u, double b_p) {
    Condition c = base;
    c.name = name;
    if (!optimize) {  // No BP is the solver that does not optimise
      c.solver = "none";
      c.solver_options.clear();
    }
    c.controller.objective.beta_u = b_u;
    c.controller.objective.beta_p = b_p;
    return c;
  };
  // No BP keeps the objective's default betas (it optimises nothing; the betas only
  // shape the reported objective).
  return {with("no_bp", false, 1.0, 1.0), with("bp_u", true, beta_u, 0.0),
          with("bp_p", true, 0.0, beta_p), with("bp_up", true, beta_u, beta_p)};
}

Condition Toy2dExperimentConfig::PaperCondition(const std::string& name) const {
  for (const Condition& c : PaperConditions()) {
    if (c.name == name) return c;
  }
  throw std::invalid_argument("unknown condition '" + name + "' (no_bp, bp_u, bp_p, bp_up)");
}

std::vector<Condition> Toy2dExperimentConfig::SolverConditions() const {
  auto row = [&](const std::string& name, const std::string& row_solver, double b_u, double b_p,
                 int h) {
    Condition c;
    c.name = name;
    c.controller = ControllerBase();
    c.solver = row_solver;
    c.controller.objective.beta_u = b_u;
    c.controller.objective.beta_p = b_p;
    c.controller.objective.horizon = h;
    c.controller.objective.float_pass = float_pass && h == 1;  // the float pass is H = 1 only
    return c;
  };
  std::vector<Condition> rows;
  for (const auto& name : table_solvers) {
    // The four conditions' H, so the nsgd row is the BP u and p row.
    Condition c = row(name, name, beta_u, beta_p, horizon);
    if (name == solver) c.solver_options = solver_options;
    rows.push_back(c);
  }
  // The assistance rate as a constraint instead of a penalty.
  Condition constrained =
      row("ipopt+p<=" + std::to_string(table_p_max).substr(0, 4), "ipopt", beta_u, 0.0, horizon);
  constrained.controller.objective.p_constraint = true;
  constrained.controller.objective.p_max = table_p_max;
  rows.push_back(constrained);
  Condition receding =
      row(solver + "+H=" + std::to_string(table_horizon), solver, beta_u, beta_p, table_horizon);
  receding.solver_options = solver_options;
  rows.push_back(receding);
  return rows;
}

void MakeQuick(Toy2dExperimentConfig* c) {
  c->collection.num_episodes = 12;
  c->training.epochs = 15;
  c->training.hidden = 16;
  c->training_seeds = {c->training_seeds.front()};
  c->episodes = 6;
  c->table_episodes = 3;
}

ConditionResult Evaluate(const core::AutoregressiveModel& model,
                         const Toy2dExperimentConfig& config, const Condition& condition,
                         int episodes) {
  return Evaluate(model, config, condition, episodes, config.first_eval_seed);
}

nlohmann::json ToJson(const GradientDiagnostic& d) {
  return {{"near_steps", d.near_steps},
          {"mean_cosine", d.mean_cosine},
          {"share_away", d.share_away},
          {"share_away_ci95", {d.share_ci.lower, d.share_ci.upper}}};
}

ConditionResult Evaluate(const core::AutoregressiveModel& model,
                         const Toy2dExperimentConfig& config, const Condition& condition,
                         int episodes, long long first_seed) {
  return Evaluate(std::vector<const core::AutoregressiveModel*>{&model}, config, condition,
                  episodes, first_seed);
}

ConditionResult Evaluate(const std::vector<const core::AutoregressiveModel*>& models,
                         const Toy2dExperimentConfig& config, const Condition& condition,
                         int episodes, long long first_seed) {
  toy2d::EvaluationOptions o;
  o.controller = condition.controller;
  std::string why;
  if (!o.controller.IsValid(&why))
    throw std::invalid_argument("condition " + condition.name + ": " + why);
  o.optimizer = [&condition] {
    return solvers::MakeOptimizer(condition.solver, condition.solver_options);
  };
  o.episodes = episodes;
  o.first_seed = first_seed;
  o.threads = config.threads;
  o.diagnostic_clearance = config.diagnostic_clearance;
  ConditionResult result;
  static_cast<toy2d::EvaluationResult&>(result) = toy2d::Evaluate(models, config.game, o);
  result.condition = condition;
  return result;
}

namespace {

nlohmann::json IntervalJson(const toy2d::Interval& i) { return {i.lower, i.upper}; }

}  // namespace

nlohmann::json MetricsJson(const ConditionResult& r) {
  const toy2d::Metrics& m = r.metrics;
  return {{"reach_goal", m.reach_rate},
          {"reach_goal_ci95", IntervalJson(m.reach_ci)},
          {"avoid_obstacle", m.avoid_rate},
          {"avoid_obstacle_ci95", IntervalJson(m.avoid_ci)},
          {"reach_and_avoid", m.reach_and_avoid_rate},
          {"reach_and_avoid_ci95", IntervalJson(m.reach_and_avoid_ci)},
          {"avg_steps", m.mean_steps},
          {"avg_steps_ci95", IntervalJson(m.mean_steps_ci)},
          {"episodes", m.episodes},
          {"mean_p_pred", r.mean_p_pred},
          {"share_steps_p_pred_ge_0.5", r.share_p_pred_high},
          {"control_ms_per_step", r.control_ms_per_step},
          {"aborts", r.aborts},
          {"grad_p_away", ToJson(r.gradient)}};
}

std::vector<std::vector<const core::AutoregressiveModel*>> DatasetControllers(
    const std::vector<const core::AutoregressiveModel*>& models, bool ensemble) {
  if (ensemble) return {models};
  std::vector<std::vector<const core::AutoregressiveModel*>> alone;
  for (const core::AutoregressiveModel* m : models) alone.push_back({m});
  return alone;
}

ConditionResult Pool(const std::vector<ConditionResult>& parts) {
  ConditionResult pooled;
  static_cast<toy2d::EvaluationResult&>(pooled) =
      toy2d::Pool(std::vector<toy2d::EvaluationResult>(parts.begin(), parts.end()));
  pooled.condition = parts.front().condition;
  return pooled;
}

}  // namespace assistopt::experiments
