#include "experiments/toy2d_experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "experiments/run_record.h"
#include "solvers/registry.h"
#include "toy2d/control.h"
#include "toy2d/oracle.h"
#include "toy2d/plot.h"

namespace assistopt::experiments {

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The learned controller behind the game's ControlSource seam (Algorithm 1).
class LearnedSource final : public toy2d::ControlSource {
 public:
  LearnedSource(const core::AutoregressiveModel& model, const toy2d::GameConfig& game,
                const core::ControllerOptions& options, std::unique_ptr<core::Optimizer> optimizer)
      : game_(game),
        optimizer_(std::move(optimizer)),
        controller_(model, game.ControlBox(), options, optimizer_.get()),
        refs_(core::ControlReferences::None(model.layout())),
        none_(core::ControlReferences::None(model.layout())),
        assistance_(model, AssistanceOnly()) {
    refs_.u_mask.setConstant(true);  // u_ref: the goal direction; s_ref is not set (paper 3.2)
  }

  Eigen::VectorXd Act(const toy2d::Observation& s, int t, toy2d::StepExtras* extras) override {
    s_ = s.AsVector();
    // u_ref: the unit direction to the goal times the nominal speed (paper 3.2).
    Eigen::VectorXd direction = (game_.goal() - s.agent).eval();
    const double distance = direction.norm();
    direction = distance > 1e-9 ? (direction / distance).eval() : Eigen::VectorXd::Zero(2);
    if (t == 0) controller_.Reset(direction * game_.nominal_speed);  // Algorithm 1 line 1: u_0
    refs_.u = direction * game_.nominal_speed;
    if (t == 0) p_prev_ = 0.0;
    const core::ControlDecision d = controller_.Decide(s_, refs_);
    // The diagnostic: grad_u BCE(p_pred, 0) = p_pred * grad_u logit, a positive
    // multiple of grad_u p_pred, at the control that is executed.
    assistance_.Reset(controller_.state(), s_, p_prev_, none_);
    double bce = 0.0;
    Eigen::Vector2d grad = Eigen::Vector2d::Zero();
    if (d.u.size() == 2 && assistance_.Evaluate(d.u.data(), &bce, grad.data()) && grad.allFinite()) {
      (*extras)["neg_grad_p_x"] = -grad.x();
      (*extras)["neg_grad_p_y"] = -grad.y();
    }
    p_prev_ = d.p_pred;  // what Commit feeds with x_{t+1} when the decision runs unchanged
    (*extras)["p_pred"] = d.p_pred;
    (*extras)["control_ms"] = 1e3 * d.seconds;
    (*extras)["abort"] = d.abort ? 1.0 : 0.0;
    return d.u;
  }

  void OnExecuted(const Eigen::VectorXd& u, double /*p*/, int /*t*/) override {
    // No person during evaluation: the buffer keeps the predicted p (Algorithm 1 line 7).
    controller_.Commit(s_, u);
  }

 private:
  static core::ControlObjectiveOptions AssistanceOnly() {
    core::ControlObjectiveOptions o;
    o.beta_s = 0.0;
    o.beta_u = 0.0;
    o.beta_p = 1.0;
    o.delta_window = false;
    return o;
  }

  toy2d::GameConfig game_;
  std::unique_ptr<core::Optimizer> optimizer_;
  core::Controller controller_;
  core::ControlReferences refs_, none_;
  core::ControlObjective assistance_;  // L_p alone, for the landscape diagnostic
  Eigen::VectorXd s_;
  double p_prev_ = 0.0;
};

core::ControllerOptions ControllerOptionsFor(const Toy2dExperimentConfig& config, const Condition& c) {
  core::ControllerOptions o;
  o.optimize = c.optimize;
  o.budget = config.budget;
  o.start = config.start;
  o.objective.beta_s = 0.0;  // s_ref is not set in the toy (paper 3.2)
  o.objective.beta_u = c.beta_u;
  o.objective.beta_p = c.beta_p;
  o.objective.horizon = c.horizon;
  o.objective.p_constraint = c.p_constraint;
  o.objective.p_max = c.p_max;
  o.objective.delta_window = config.delta_window;
  return o;
}

double MeanFinite(const std::vector<double>& v, double* count) {
  double sum = 0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  }
  if (count) *count = n;
  return n ? sum / n : 0.0;
}

}  // namespace

bool Toy2dExperimentConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!game.IsValid(error) || !collection.IsValid(error) || !training.IsValid(error)) return false;
  if (training_seeds.empty()) return fail("training_seeds must not be empty");
  if (episodes <= 0) return fail("evaluation.episodes must be > 0");
  if (table_episodes < 0) return fail("solver_table.episodes must be >= 0");
  if (!budget.IsValid(error)) return false;
  if (!(beta_u >= 0 && beta_p >= 0 && std::isfinite(beta_u) && std::isfinite(beta_p)))
    return fail("evaluation.beta_u and beta_p must be finite and >= 0 (beta_u " +
                std::to_string(beta_u) + ", beta_p " + std::to_string(beta_p) + ")");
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
  if (!(diagnostic_clearance > 0)) return fail("evaluation.diagnostic_clearance must be > 0");
  if (!(table_p_max > 0 && table_p_max < 1)) return fail("solver_table.p_max must be in (0, 1)");
  const long long collection_end = collection.first_seed + collection.max_attempts;
  if (first_eval_seed < collection_end && first_eval_seed + episodes > collection.first_seed) {
    return fail("evaluation seeds [" + std::to_string(first_eval_seed) + ", +" + std::to_string(episodes) +
                ") overlap the collection seeds [" + std::to_string(collection.first_seed) + ", " +
                std::to_string(collection_end) + ")");
  }
  for (const auto& name : table_solvers) {
    const auto names = solvers::RegisteredSolverNames();
    if (std::find(names.begin(), names.end(), name) == names.end()) return fail("unknown solver '" + name + "'");
  }
  return true;
}

std::vector<Condition> Toy2dExperimentConfig::PaperConditions() const {
  Condition base;
  base.solver = solver;
  base.solver_options = solver_options;
  base.horizon = horizon;
  base.p_constraint = p_constraint;
  base.p_max = p_max;
  Condition no_bp = base, bp_u = base, bp_p = base, bp_up = base;
  no_bp.name = "no_bp";
  no_bp.optimize = false;
  bp_u.name = "bp_u";
  bp_u.beta_u = beta_u;
  bp_u.beta_p = 0.0;
  bp_p.name = "bp_p";
  bp_p.beta_u = 0.0;
  bp_p.beta_p = beta_p;
  bp_up.name = "bp_up";
  bp_up.beta_u = beta_u;
  bp_up.beta_p = beta_p;
  return {no_bp, bp_u, bp_p, bp_up};
}

std::vector<Condition> Toy2dExperimentConfig::SolverConditions() const {
  std::vector<Condition> rows;
  for (const auto& name : table_solvers) {
    Condition c;
    c.name = name;
    c.solver = name;
    if (name == solver) c.solver_options = solver_options;
    c.beta_u = beta_u;
    c.beta_p = beta_p;
    rows.push_back(c);
  }
  Condition constrained;
  constrained.name = "ipopt+p<=" + std::to_string(table_p_max).substr(0, 4);
  constrained.solver = "ipopt";
  constrained.beta_u = beta_u;
  constrained.beta_p = 0.0;  // the assistance rate is a constraint instead of a penalty
  constrained.p_constraint = true;
  constrained.p_max = table_p_max;
  rows.push_back(constrained);
  Condition horizon;
  horizon.name = solver + "+H=" + std::to_string(table_horizon);
  horizon.solver = solver;
  horizon.solver_options = solver_options;
  horizon.beta_u = beta_u;
  horizon.beta_p = beta_p;
  horizon.horizon = table_horizon;
  rows.push_back(horizon);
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

ConditionResult Evaluate(const core::AutoregressiveModel& model, const Toy2dExperimentConfig& config,
                         const Condition& condition, int episodes) {
  return Evaluate(model, config, condition, episodes, config.first_eval_seed);
}

GradientDiagnostic ComputeGradientDiagnostic(const std::vector<toy2d::EpisodeResult>& episodes,
                                             const toy2d::GameConfig& game, double near_clearance) {
  GradientDiagnostic d;
  const toy2d::DirectionDiagnostic share = toy2d::AwayFromObstacle(
      episodes, game.agent_radius, game.obstacle_radius, near_clearance, "neg_grad_p_x", "neg_grad_p_y");
  double sum_cos = 0.0;
  int n = 0;
  for (const toy2d::EpisodeResult& r : episodes) {
    const auto ix = r.extras.find("neg_grad_p_x"), iy = r.extras.find("neg_grad_p_y");
    if (ix == r.extras.end() || iy == r.extras.end()) continue;
    for (int t = 0; t < r.steps; ++t) {
      const Eigen::Vector2d away = r.agent[t] - r.obstacle[t];
      if (away.norm() - game.agent_radius - game.obstacle_radius >= near_clearance) continue;
      const Eigen::Vector2d dir(ix->second[t], iy->second[t]);
      if (!dir.allFinite() || dir.squaredNorm() == 0.0 || away.squaredNorm() == 0.0) continue;
      sum_cos += dir.dot(away) / (dir.norm() * away.norm());
      ++n;
    }
  }
  d.near_steps = share.steps;
  d.mean_cosine = n ? sum_cos / n : 0.0;
  d.share_away = share.share;
  d.share_ci = share.ci;
  return d;
}

nlohmann::json ToJson(const GradientDiagnostic& d) {
  return {{"near_steps", d.near_steps},
          {"mean_cosine", d.mean_cosine},
          {"share_away", d.share_away},
          {"share_away_ci95", {d.share_ci.lower, d.share_ci.upper}}};
}

ConditionResult Evaluate(const core::AutoregressiveModel& model, const Toy2dExperimentConfig& config,
                         const Condition& condition, int episodes, long long first_seed) {
  ConditionResult result;
  result.condition = condition;
  result.episodes.resize(episodes);
  const core::ControllerOptions options = ControllerOptionsFor(config, condition);
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("condition " + condition.name + ": " + why);
  const int workers = std::max(1, std::min(config.threads, episodes));
  std::vector<std::exception_ptr> errors(workers);
  auto work = [&](int w) {
    try {
      toy2d::Game game(config.game);
      for (int i = w; i < episodes; i += workers) {
        // A fresh solver per episode, so no solver state (a sampler's RNG) crosses
        // episodes: results do not depend on the number of workers.
        std::unique_ptr<core::Optimizer> optimizer;
        if (condition.optimize) optimizer = solvers::MakeOptimizer(condition.solver, condition.solver_options);
        LearnedSource source(model, config.game, options, std::move(optimizer));
        result.episodes[i] = toy2d::RunEpisode(game, source, first_seed + i);
      }
    } catch (...) {
      errors[w] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  result.metrics = toy2d::ComputeMetrics(result.episodes);
  double n_p = 0, n_ms = 0, sum_p = 0, sum_ms = 0, high = 0;
  for (const auto& e : result.episodes) {
    double c1 = 0, c2 = 0;
    const auto& p = e.extras.at("p_pred");
    const double mp = MeanFinite(p, &c1);
    sum_p += mp * c1;
    n_p += c1;
    for (double v : p) high += v >= 0.5;
    const double ms = MeanFinite(e.extras.at("control_ms"), &c2);
    sum_ms += ms * c2;
    n_ms += c2;
    for (double a : e.extras.at("abort")) result.aborts += a > 0.5;
  }
  result.mean_p_pred = n_p ? sum_p / n_p : 0.0;
  result.share_p_pred_high = n_p ? high / n_p : 0.0;
  result.control_ms_per_step = n_ms ? sum_ms / n_ms : 0.0;
  result.gradient = ComputeGradientDiagnostic(result.episodes, config.game, config.diagnostic_clearance);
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

namespace {

std::string Pct(double r) {
  char b[16];
  std::snprintf(b, sizeof(b), "%.0f%%", 100 * r);
  return b;
}
std::string PctCi(double r, const toy2d::Interval& i) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.0f%% [%.0f, %.0f]", 100 * r, 100 * i.lower, 100 * i.upper);
  return b;
}
std::string Steps(const toy2d::Metrics& m) {
  if (m.reached == 0) return "–";
  char b[48];
  std::snprintf(b, sizeof(b), "%.1f [%.1f, %.1f]", m.mean_steps, m.mean_steps_ci.lower, m.mean_steps_ci.upper);
  return b;
}

}  // namespace

ConditionResult Pool(const std::vector<ConditionResult>& parts) {
  ConditionResult pooled;
  pooled.condition = parts.front().condition;
  double n = 0;
  for (const auto& p : parts) {
    pooled.episodes.insert(pooled.episodes.end(), p.episodes.begin(), p.episodes.end());
    const double k = static_cast<double>(p.episodes.size());
    pooled.mean_p_pred += k * p.mean_p_pred;
    pooled.share_p_pred_high += k * p.share_p_pred_high;
    pooled.control_ms_per_step += k * p.control_ms_per_step;
    pooled.aborts += p.aborts;
    n += k;
  }
  pooled.mean_p_pred /= n;
  pooled.share_p_pred_high /= n;
  pooled.control_ms_per_step /= n;
  pooled.metrics = toy2d::ComputeMetrics(pooled.episodes);
  // The diagnostic pooled over the near steps of every part.
  double cos = 0, away = 0;
  for (const auto& p : parts) {
    cos += p.gradient.mean_cosine * p.gradient.near_steps;
    away += p.gradient.share_away * p.gradient.near_steps;
    pooled.gradient.near_steps += p.gradient.near_steps;
  }
  const int near = pooled.gradient.near_steps;
  pooled.gradient.mean_cosine = near ? cos / near : 0.0;
  pooled.gradient.share_away = near ? away / near : 0.0;
  pooled.gradient.share_ci = toy2d::WilsonInterval(static_cast<int>(std::lround(away)), near);
  return pooled;
}

namespace {

const std::map<std::string, std::array<double, 3>> kPaper = {
    {"no_bp", {0.88, 0.55, 54}}, {"bp_u", {1.00, 0.62, 48}}, {"bp_p", {0.76, 0.50, 147}}, {"bp_up", {0.98, 0.90, 74}}};
const std::map<std::string, std::string> kLabel = {
    {"no_bp", "No BP"}, {"bp_u", "BP u"}, {"bp_p", "BP p"}, {"bp_up", "BP u and p"}};

}  // namespace

nlohmann::json Reproduce(const Toy2dExperimentConfig& config, const std::string& out, long long seed,
                         const std::string& config_path) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument(config_path + ": " + why);
  const auto t0 = Clock::now();
  std::filesystem::create_directories(out + "/models");
  nlohmann::json json = RunRecord(seed, ToJson(config));
  json["config_file"] = config_path;

  // 1. What the teacher does, on seeds apart from collection and evaluation.
  std::fprintf(stderr, "toy2d: measuring the scripted human ...\n");
  const toy2d::TeacherEffect teacher = toy2d::MeasureTeacher(
      config.game, config.collection.initial, config.collection.human, config.first_eval_seed + 5000000, 500);
  json["teacher"] = {{"seeds", teacher.seeds},
                     {"straight_line_touch_rate", teacher.straight_touch_rate()},
                     {"human_prevented_rate", teacher.prevented_rate()},
                     {"human_success_rate", teacher.success_rate()}};

  // 2. Demonstrations.
  std::fprintf(stderr, "toy2d: collecting %d successful games ...\n", config.collection.num_episodes);
  toy2d::CollectionReport report;
  const core::Dataset data = toy2d::Collect(config.game, config.collection, &report);
  core::SaveDataset(data, out + "/dataset");
  json["collection"] = {{"attempts", report.attempts},
                        {"kept", report.kept},
                        {"discarded_touch", report.discarded_touch},
                        {"discarded_timeout", report.discarded_timeout},
                        {"kept_steps", report.kept_steps},
                        {"kept_human_steps", report.kept_human_steps},
                        {"seconds", Since(t0)}};

  // 3. Models, one per training seed.
  std::vector<core::AutoregressiveModel> models;
  nlohmann::json training = nlohmann::json::array();
  for (long long s : config.training_seeds) {
    core::TrainerOptions options = config.training;
    options.seed = static_cast<uint64_t>(s);
    if (options.progress_every == 0) options.progress_every = std::max(1, options.epochs / 20);
    const auto t_train = Clock::now();
    core::TrainingResult r = core::Trainer(options).Train(data);
    r.model.metadata()["training_seed"] = std::to_string(s);
    r.model.metadata()["epochs_run"] = std::to_string(r.history.size());
    r.model.metadata()["best_epoch"] = std::to_string(r.best_epoch);
    core::SaveModel(r.model, out + "/models/model_seed" + std::to_string(s) + ".model");
    std::vector<double> train_loss, val_loss;
    for (const auto& h : r.history) {
      train_loss.push_back(h.train.total);
      val_loss.push_back(h.validation.total);
    }
    if (models.empty()) toy2d::WriteLearningCurve(out + "/learning_curve.png", train_loss, val_loss, {}, "toy2d model, training seed " + std::to_string(s));
    training.push_back({{"seed", s},
                        {"epochs_run", r.history.size()},
                        {"best_epoch", r.best_epoch},
                        {"best_validation_loss", r.best_validation_loss},
                        {"final_train_loss", train_loss.back()},
                        {"train_episodes", r.train_episodes},
                        {"validation_episodes", r.validation_episodes},
                        {"seconds", Since(t_train)}});
    models.push_back(std::move(r.model));
  }
  json["training"] = training;

  // 4. The paper's four conditions, for every model, then pooled.
  std::map<std::string, std::vector<ConditionResult>> by_condition;
  for (size_t m = 0; m < models.size(); ++m) {
    for (const Condition& c : config.PaperConditions()) {
      std::fprintf(stderr, "toy2d: model %zu/%zu, %s: %d episodes ...\n", m + 1, models.size(), c.name.c_str(),
                   config.episodes);
      by_condition[c.name].push_back(Evaluate(models[m], config, c, config.episodes));
    }
  }
  nlohmann::json conditions, per_seed;
  std::vector<toy2d::TrajectoryPanel> panels;
  for (const Condition& c : config.PaperConditions()) {
    const ConditionResult pooled = Pool(by_condition[c.name]);
    conditions[c.name] = MetricsJson(pooled);
    for (size_t m = 0; m < models.size(); ++m) {
      per_seed[std::to_string(config.training_seeds[m])][c.name] = MetricsJson(by_condition[c.name][m]);
    }
    const int idx = std::min<int>(config.figure_seed_index, config.episodes - 1);
    panels.push_back({kLabel.at(c.name), by_condition[c.name][0].episodes[idx]});
  }
  json["conditions"] = conditions;
  json["conditions_per_training_seed"] = per_seed;
  toy2d::WriteTrajectoryFigure(out + "/trajectories.png", config.game, panels);
  toy2d::WriteAssistanceFigure(out + "/assistance.png", panels);

  // 5. The solver table on the first model.
  nlohmann::json solvers_json;
  std::vector<ConditionResult> solver_rows;
  if (config.table_episodes > 0) {
    for (const Condition& c : config.SolverConditions()) {
      std::fprintf(stderr, "toy2d: solver table, %s: %d episodes ...\n", c.name.c_str(), config.table_episodes);
      solver_rows.push_back(Evaluate(models[0], config, c, config.table_episodes));
      solvers_json[c.name] = MetricsJson(solver_rows.back());
    }
  }
  // The ceiling: a planner that knows the obstacle's future, on the same seeds.
  if (config.table_episodes > 0) {
    std::fprintf(stderr, "toy2d: oracle (knows the obstacle's future): %d episodes ...\n", config.table_episodes);
    ConditionResult oracle;
    oracle.condition.name = "oracle";
    oracle.condition.optimize = false;
    for (int i = 0; i < config.table_episodes; ++i) {
      oracle.episodes.push_back(toy2d::PlanOracle(config.game, config.first_eval_seed + i).episode);
    }
    oracle.metrics = toy2d::ComputeMetrics(oracle.episodes);
    solvers_json["oracle"] = MetricsJson(oracle);
    solver_rows.push_back(oracle);
  }
  json["solvers"] = solvers_json;
  json["seconds"] = Since(t0);

  // 6. The report.
  std::ostringstream md;
  md << "# Path planning (paper Table 1) reproduced on the Box2D toy game\n\n"
     << "Generated by `assistopt toy2d reproduce --config " << config_path << "` (git " << json["git"].get<std::string>()
     << ", seed " << seed << ", " << json["cpu"].get<std::string>() << "), in " << static_cast<int>(Since(t0))
     << " s. Rates are over all evaluation episodes of all " << models.size()
     << " training seeds pooled (" << config.episodes << " episodes per condition and seed, the same evaluation seeds "
     << "in every condition), with 95% Wilson intervals; steps are the mean over episodes that reached the goal with a "
        "95% t-interval.\n\n";
  md << "| | paper No BP | measured No BP | paper BP u | measured BP u | paper BP p | measured BP p | paper BP u and p | measured BP u and p |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const char* label, int which) {
    md << "| " << label;
    for (const char* c : {"no_bp", "bp_u", "bp_p", "bp_up"}) {
      const ConditionResult pooled = Pool(by_condition[c]);
      const auto& paper = kPaper.at(c);
      if (which == 2) {
        char b[16];
        std::snprintf(b, sizeof(b), "%.0f", paper[2]);
        md << " | " << b << " | " << Steps(pooled.metrics);
      } else if (which == 3) {
        md << " | – | " << PctCi(pooled.metrics.reach_and_avoid_rate, pooled.metrics.reach_and_avoid_ci);
      } else {
        const double r = which == 0 ? pooled.metrics.reach_rate : pooled.metrics.avoid_rate;
        const auto& ci = which == 0 ? pooled.metrics.reach_ci : pooled.metrics.avoid_ci;
        md << " | " << Pct(paper[which]) << " | " << PctCi(r, ci);
      }
    }
    md << " |\n";
  };
  row("Reach goal", 0);
  row("Avoid obstacle", 1);
  row("Average steps", 2);
  row("Reach and avoid", 3);
  md << "\nPer training seed (reach / avoid / steps):\n\n| seed | No BP | BP u | BP p | BP u and p |\n|---|---|---|---|---|\n";
  for (size_t m = 0; m < models.size(); ++m) {
    md << "| " << config.training_seeds[m];
    for (const char* c : {"no_bp", "bp_u", "bp_p", "bp_up"}) {
      const auto& mm = by_condition[c][m].metrics;
      char b[64];
      std::snprintf(b, sizeof(b), "%.0f%% / %.0f%% / %.1f", 100 * mm.reach_rate, 100 * mm.avoid_rate, mm.mean_steps);
      md << " | " << b;
    }
    md << " |\n";
  }
  md << "\nDiagnostics (pooled): mean predicted p, share of steps with p_pred >= 0.5, control time per step, and "
        "the learned assistance landscape on steps where the obstacle is close: the mean cosine between "
        "-grad_u p_pred and the direction away from the obstacle, and the share of those steps where it is "
        "positive (chance: 0 and 50%).\n\n"
     << "| condition | mean p_pred | steps p_pred >= 0.5 | ms / step | mean cos(-grad p, away) | share away [95%] |\n"
     << "|---|---|---|---|---|---|\n";
  for (const char* c : {"no_bp", "bp_u", "bp_p", "bp_up"}) {
    const ConditionResult pooled = Pool(by_condition[c]);
    const GradientDiagnostic& g = pooled.gradient;
    char b[192];
    std::snprintf(b, sizeof(b), "| %s | %.3f | %.1f%% | %.4f | %.3f | %.0f%% [%.0f, %.0f] (%d steps) |\n",
                  kLabel.at(c).c_str(), pooled.mean_p_pred, 100 * pooled.share_p_pred_high,
                  pooled.control_ms_per_step, g.mean_cosine, 100 * g.share_away, 100 * g.share_ci.lower,
                  100 * g.share_ci.upper, g.near_steps);
    md << b;
  }
  if (!solver_rows.empty()) {
    md << "\n## Solvers (BP u and p, first training seed, " << config.table_episodes
       << " episodes each, budget " << config.budget.max_iterations << " iterations)\n\n"
       << "| solver | reach goal | avoid obstacle | reach and avoid | avg steps | mean p_pred | ms / step |\n"
       << "|---|---|---|---|---|---|---|\n";
    for (const auto& r : solver_rows) {
      char b[64];
      if (r.condition.name == "oracle") {
        std::snprintf(b, sizeof(b), " | – | – |\n");  // a planner: no model, no per-step control time
      } else {
        std::snprintf(b, sizeof(b), " | %.3f | %.4f |\n", r.mean_p_pred, r.control_ms_per_step);
      }
      md << "| " << r.condition.name << " | " << PctCi(r.metrics.reach_rate, r.metrics.reach_ci) << " | "
         << PctCi(r.metrics.avoid_rate, r.metrics.avoid_ci) << " | "
         << PctCi(r.metrics.reach_and_avoid_rate, r.metrics.reach_and_avoid_ci) << " | " << Steps(r.metrics) << b;
    }
  }
  char teach[256];
  std::snprintf(teach, sizeof(teach),
                "\nThe scripted human over %d seeds: the straight line alone touches the obstacle in %.0f%% of games; "
                "the human prevents %.0f%% of those touches.\n",
                teacher.seeds, 100 * teacher.straight_touch_rate(), 100 * teacher.prevented_rate());
  md << teach;
  md << "\nCollection: " << report.kept << " successful games kept out of " << report.attempts << " played ("
     << report.discarded_touch << " touched, " << report.discarded_timeout << " timed out); "
     << report.kept_human_steps << " of " << report.kept_steps << " recorded steps have p = 1.\n";
  md << "\nFigures: `trajectories.png` (one evaluation seed, the four conditions), `assistance.png` (p over time), "
        "`learning_curve.png`.\n";
  core::WriteFileAtomically(out + "/path_planning.md", md.str());
  core::WriteFileAtomically(out + "/path_planning.json", json.dump(2) + "\n");
  return json;
}

}  // namespace assistopt::experiments
