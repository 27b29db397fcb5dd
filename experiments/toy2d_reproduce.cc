// The path-planning reproduction (paper Table 1) over one or more independent
// datasets: plan (datasets x training seeds) -> collect and train -> evaluate the
// four conditions, the shifted games and the solver table -> report (JSON, Markdown,
// figures). A figure holds only if it survives a new dataset, so every rate is
// pooled over all models and also given per dataset with the spread between them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "core/message.h"
#include "experiments/plot_script.h"
#include "experiments/run_record.h"
#include "experiments/toy2d_experiment.h"
#include "toy2d/figure_data.h"
#include "toy2d/oracle.h"

namespace assistopt::experiments {

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

const std::map<std::string, std::array<double, 3>> kPaper = {{"no_bp", {0.88, 0.55, 54}},
                                                             {"bp_u", {1.00, 0.62, 48}},
                                                             {"bp_p", {0.76, 0.50, 147}},
                                                             {"bp_up", {0.98, 0.90, 74}}};
const std::map<std::string, std::string> kLabel = {
    {"no_bp", "No BP"}, {"bp_u", "BP u"}, {"bp_p", "BP p"}, {"bp_up", "BP u and p"}};
const char* const kConditions[] = {"no_bp", "bp_u", "bp_p", "bp_up"};
// The issue-14 goal: BP u and p reach-and-avoid pooled over the datasets, and the worst dataset.
constexpr double kGoalPooled = 0.95, kGoalWorstDataset = 0.90;

// One dataset's demonstrations and its models (one per training seed).
struct DatasetModels {
  long long first_seed = 0;
  toy2d::CollectionReport report;
  std::vector<core::AutoregressiveModel> models;
  nlohmann::json training = nlohmann::json::array();
  std::vector<toy2d::LearningCurve> curves;  // one per model, for learning_curve.csv
};

// A controller under evaluation: one model, or a dataset's models as one ensemble.
struct Unit {
  int dataset = 0;
  std::string name;  // "data 1 / seed 2" or "data 1 / ensemble"
  std::vector<const core::AutoregressiveModel*> models;
};

std::string DatasetDir(const Toy2dExperimentConfig& c, long long first_seed) {
  return c.datasets == 1 ? "dataset" : "datasets/" + std::to_string(first_seed);
}
std::string ModelFile(const Toy2dExperimentConfig& c, long long first_seed,
                      long long training_seed) {
  const std::string seed = "seed" + std::to_string(training_seed) + ".model";
  return c.datasets == 1 ? "models/model_" + seed
                         : "models/data" + std::to_string(first_seed) + "_" + seed;
}

DatasetModels CollectAndTrain(const Toy2dExperimentConfig& config, int k, const std::string& out) {
  DatasetModels d;
  const toy2d::CollectionConfig collection = config.CollectionFor(k);
  d.first_seed = collection.first_seed;
  std::fprintf(stderr,
               "toy2d: dataset %d/%d (games from seed %lld): collecting %d successful games ...\n",
               k + 1, config.datasets, d.first_seed, collection.num_episodes);
  const core::Dataset data = toy2d::Collect(config.game, collection, &d.report);
  core::SaveDataset(data, out + "/" + DatasetDir(config, d.first_seed));
  for (long long s : config.training_seeds) {
    core::TrainerOptions options = config.TrainingFor(s);
    if (options.progress_every == 0) options.progress_every = std::max(1, options.epochs / 20);
    const auto t_train = Clock::now();
    core::TrainingResult r = core::Trainer(options).Train(data);
    r.model.metadata()["training_seed"] = std::to_string(s);
    r.model.metadata()["collection_first_seed"] = std::to_string(d.first_seed);
    r.model.metadata()["epochs_run"] = std::to_string(r.history.size());
    r.model.metadata()["best_epoch"] = std::to_string(r.best_epoch);
    core::SaveModel(r.model, out + "/" + ModelFile(config, d.first_seed, s));
    std::vector<double> train_loss;
    for (const auto& h : r.history) train_loss.push_back(h.train.total);
    d.curves.push_back({d.first_seed, s, r.validation_episodes > 0, r.history});
    d.training.push_back({{"collection_first_seed", d.first_seed},
                          {"seed", s},
                          {"epochs_run", r.history.size()},
                          {"best_epoch", r.best_epoch},
                          {"best_validation_loss", r.best_validation_loss},
                          {"selected_on", config.selection.on},
                          {"best_score", r.best_score},
                          {"final_train_loss", train_loss.back()},
                          {"train_episodes", r.train_episodes},
                          {"validation_episodes", r.validation_episodes},
                          {"seconds", Since(t_train)}});
    d.models.push_back(std::move(r.model));
  }
  return d;
}

std::vector<Unit> MakeUnits(const Toy2dExperimentConfig& config,
                            const std::vector<DatasetModels>& data) {
  std::vector<Unit> units;
  for (size_t k = 0; k < data.size(); ++k) {
    std::vector<const core::AutoregressiveModel*> models;
    for (const auto& m : data[k].models) models.push_back(&m);
    const auto controllers = DatasetControllers(models, config.ensemble);
    for (size_t i = 0; i < controllers.size(); ++i) {
      const std::string who =
          config.ensemble ? "ensemble" : "seed " + std::to_string(config.training_seeds[i]);
      units.push_back({static_cast<int>(k),
                       "data " + std::to_string(data[k].first_seed) + " / " + who, controllers[i]});
    }
  }
  return units;
}

// results[i] belongs to units[i].
using PerUnit = std::vector<ConditionResult>;

PerUnit EvaluateUnits(const std::vector<Unit>& units, const Toy2dExperimentConfig& config,
                      const Condition& c, const std::string& what) {
  PerUnit results;
  for (size_t i = 0; i < units.size(); ++i) {
    std::fprintf(stderr, "toy2d: %s, %s (%zu/%zu), %s: %d episodes ...\n", what.c_str(),
                 units[i].name.c_str(), i + 1, units.size(), c.name.c_str(), config.episodes);
    results.push_back(
        Evaluate(units[i].models, config, c, config.episodes, config.first_eval_seed));
  }
  return results;
}

// One condition's results pooled once: over every unit, per dataset, and the spread of
// reach-and-avoid between the datasets.
struct Pooled {
  ConditionResult all;
  std::vector<ConditionResult> datasets;  // [k]: dataset k's units
  std::vector<double> rates;              // [k]: its reach-and-avoid
  core::Spread spread;
};

Pooled PoolUnits(const PerUnit& results, const std::vector<Unit>& units, int datasets) {
  Pooled p;
  p.all = Pool(results);
  for (int k = 0; k < datasets; ++k) {
    PerUnit parts;
    for (size_t i = 0; i < units.size(); ++i) {
      if (units[i].dataset == k) parts.push_back(results[i]);
    }
    p.datasets.push_back(Pool(parts));
    p.rates.push_back(p.datasets.back().metrics.reach_and_avoid_rate);
  }
  p.spread = core::SpreadOf(p.rates);
  return p;
}

nlohmann::json SpreadJson(const Pooled& p) {
  const core::Spread& s = p.spread;
  return {{"datasets", s.groups},
          {"mean", s.mean},
          {"mean_ci95_between_datasets", {s.mean_ci.lower, s.mean_ci.upper}},
          {"min", s.min},
          {"max", s.max},
          {"per_dataset", p.rates}};
}

std::string Pct(double r) {
  char b[16];
  std::snprintf(b, sizeof(b), "%.0f%%", 100 * r);
  return b;
}
std::string PctCi(double r, const core::Interval& i) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.0f%% [%.0f, %.0f]", 100 * r, 100 * i.lower, 100 * i.upper);
  return b;
}
std::string Steps(const toy2d::Metrics& m) {
  if (m.reached == 0) return "–";
  char b[48];
  std::snprintf(b, sizeof(b), "%.1f [%.1f, %.1f]", m.mean_steps, m.mean_steps_ci.lower,
                m.mean_steps_ci.upper);
  return b;
}
std::string SpreadText(const core::Spread& s) {
  char b[96];
  std::snprintf(b, sizeof(b), "%.0f%% [%.0f, %.0f] | %.0f–%.0f%%", 100 * s.mean,
                100 * s.mean_ci.lower, 100 * s.mean_ci.upper, 100 * s.min, 100 * s.max);
  return b;
}
std::string ReachAvoid(const toy2d::Metrics& m) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.0f%% / %.0f%% / %.1f", 100 * m.reach_rate, 100 * m.avoid_rate,
                m.mean_steps);
  return b;
}

// What a shift changes: the game keys whose values differ from the base game.
std::string ShiftText(const nlohmann::json& base, const nlohmann::json& shifted) {
  std::string text;
  for (const auto& [key, value] : shifted.items()) {
    if (base.contains(key) && base[key] == value) continue;
    text += (text.empty() ? "" : ", ") + key + " " + base.value(key, nlohmann::json()).dump() +
            " → " + value.dump();
  }
  return text.empty() ? "(none)" : text;
}

}  // namespace

nlohmann::json Reproduce(const Toy2dExperimentConfig& config, const std::string& out,
                         long long seed, const std::string& config_path) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument(config_path + ": " + why);
  const auto t0 = Clock::now();
  std::filesystem::create_directories(out + "/models");
  nlohmann::json json = RunRecord(seed, ToJson(config));
  json["config_file"] = config_path;

  // 1. What the teacher does, on seeds apart from collection and evaluation.
  std::fprintf(stderr, "toy2d: measuring the scripted human ...\n");
  const toy2d::TeacherEffect teacher =
      toy2d::MeasureTeacher(config.game, config.collection.initial, config.collection.human,
                            config.first_eval_seed + 5000000, 500);
  json["teacher"] = {{"seeds", teacher.seeds},
                     {"straight_line_touch_rate", teacher.straight_touch_rate()},
                     {"human_prevented_rate", teacher.prevented_rate()},
                     {"human_success_rate", teacher.success_rate()}};

  // 2. Demonstrations and models, dataset by dataset.
  std::vector<DatasetModels> data;
  nlohmann::json collections = nlohmann::json::array(), training = nlohmann::json::array();
  for (int k = 0; k < config.datasets; ++k) {
    data.push_back(CollectAndTrain(config, k, out));
    const toy2d::CollectionReport& r = data.back().report;
    collections.push_back({{"first_seed", data.back().first_seed},
                           {"attempts", r.attempts},
                           {"kept", r.kept},
                           {"discarded_touch", r.discarded_touch},
                           {"discarded_timeout", r.discarded_timeout},
                           {"kept_steps", r.kept_steps},
                           {"kept_human_steps", r.kept_human_steps}});
    for (const auto& t : data.back().training) training.push_back(t);
  }
  std::vector<toy2d::LearningCurve> curves;
  for (const DatasetModels& d : data) curves.insert(curves.end(), d.curves.begin(), d.curves.end());
  core::WriteFileAtomically(out + "/learning_curve.csv", toy2d::LearningCurvesCsv(curves));
  json["collection"] = collections.front();  // the first dataset (one dataset: the only one)
  json["collections"] = collections;
  json["training"] = training;
  const std::vector<Unit> units = MakeUnits(config, data);

  // 3. The paper's four conditions, for every unit, then pooled and per dataset.
  std::map<std::string, PerUnit> by_condition;
  std::map<std::string, Pooled> pooled;
  for (const Condition& c : config.PaperConditions()) {
    by_condition[c.name] = EvaluateUnits(units, config, c, "table");
    pooled[c.name] = PoolUnits(by_condition[c.name], units, config.datasets);
  }
  nlohmann::json conditions, per_unit = nlohmann::json::array(),
                             per_dataset = nlohmann::json::array(), between;
  std::vector<toy2d::FigureEpisode> panels;
  for (const Condition& c : config.PaperConditions()) {
    conditions[c.name] = MetricsJson(pooled[c.name].all);
    between[c.name] = SpreadJson(pooled[c.name]);
    const int idx = std::min<int>(config.figure_seed_index, config.episodes - 1);
    panels.push_back({c.name, kLabel.at(c.name), by_condition[c.name][0].episodes[idx]});
  }
  for (size_t i = 0; i < units.size(); ++i) {
    nlohmann::json row = {{"unit", units[i].name},
                          {"collection_first_seed", data[units[i].dataset].first_seed}};
    for (const char* c : kConditions) row[c] = MetricsJson(by_condition[c][i]);
    per_unit.push_back(row);
  }
  for (int k = 0; k < config.datasets; ++k) {
    nlohmann::json row = {{"collection_first_seed", data[k].first_seed}};
    for (const char* c : kConditions) row[c] = MetricsJson(pooled[c].datasets[k]);
    per_dataset.push_back(row);
  }
  json["conditions"] = conditions;
  json["conditions_per_model"] = per_unit;
  json["conditions_per_dataset"] = per_dataset;
  json["between_datasets"] = between;
  const double pooled_up = pooled["bp_up"].all.metrics.reach_and_avoid_rate;
  const double worst_up = pooled["bp_up"].spread.min;
  const bool goal_met = pooled_up >= kGoalPooled && worst_up >= kGoalWorstDataset;
  json["goal"] = {{"bp_up_reach_and_avoid_pooled_at_least", kGoalPooled},
                  {"worst_dataset_at_least", kGoalWorstDataset},
                  {"pooled", pooled_up},
                  {"worst_dataset", worst_up},
                  {"met", goal_met}};
  core::WriteFileAtomically(out + "/figure_episodes.csv", toy2d::FigureEpisodesCsv(panels));

  // 4. Shifted games: the same units, No BP and BP u and p.
  struct ShiftResult {
    std::string name, change;
    Pooled no_bp, bp_up;
  };
  std::vector<ShiftResult> shift_rows;
  nlohmann::json shifts_json = nlohmann::json::array();
  const nlohmann::json settings = ToJson(config);
  for (size_t i = 0; i < config.shifts.size(); ++i) {
    Toy2dExperimentConfig shifted = config;
    shifted.game = config.shifts[i].game;
    ShiftResult r;
    r.name = config.shifts[i].name;
    r.change = ShiftText(settings["game"], settings["shifts"][i]["game"]);
    nlohmann::json sj = {{"name", r.name}, {"change", r.change}};
    for (const char* name : {"no_bp", "bp_up"}) {
      const Condition c = config.PaperCondition(name);
      Pooled& p = c.name == "no_bp" ? r.no_bp : r.bp_up;
      p = PoolUnits(EvaluateUnits(units, shifted, c, "shift " + r.name), units, config.datasets);
      sj[name] = MetricsJson(p.all);
      sj[name]["between_datasets"] = SpreadJson(p);
    }
    shifts_json.push_back(sj);
    shift_rows.push_back(std::move(r));
  }
  json["shifts"] = shifts_json;

  // 5. The solver table on the first unit.
  nlohmann::json solvers_json;
  std::vector<ConditionResult> solver_rows;
  if (config.table_episodes > 0) {
    for (const Condition& c : config.SolverConditions()) {
      std::fprintf(stderr, "toy2d: solver table, %s: %d episodes ...\n", c.name.c_str(),
                   config.table_episodes);
      solver_rows.push_back(
          Evaluate(units[0].models, config, c, config.table_episodes, config.first_eval_seed));
      solvers_json[c.name] = MetricsJson(solver_rows.back());
    }
    // The ceiling: a planner that knows the obstacle's future, on the same seeds.
    std::fprintf(stderr, "toy2d: oracle (knows the obstacle's future): %d episodes ...\n",
                 config.table_episodes);
    ConditionResult oracle;
    oracle.condition.name = "oracle";
    oracle.condition.solver = "none";  // it plans; no learned control is optimised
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
  const int per_dataset_units =
      config.ensemble ? 1 : static_cast<int>(config.training_seeds.size());
  std::ostringstream md;
  md << "# Path planning (paper Table 1) reproduced on the Box2D toy game\n\n"
     << "Generated by `assistopt toy2d reproduce --config " << config_path << "` (git "
     << json["git"].get<std::string>() << ", seed " << seed << ", "
     << json["cpu"].get<std::string>() << "), in " << static_cast<int>(Since(t0)) << " s. "
     << config.datasets << " independent dataset(s) of " << config.collection.num_episodes
     << " games × " << config.training_seeds.size() << " training seed(s)"
     << (config.ensemble ? ", each dataset's models acting as one ensemble controller" : "")
     << ". Rates are over all " << units.size() * config.episodes << " evaluation episodes of all "
     << units.size() << " controller(s) pooled (" << config.episodes
     << " episodes per condition and controller, the same evaluation seeds in every condition), "
     << "with 95% Wilson intervals; steps are the mean over episodes that reached the goal with a "
        "95% t-interval.\n\n";
  md << "| | paper No BP | measured No BP | paper BP u | measured BP u | paper BP p | measured BP "
        "p | paper BP u and p | measured BP u and p |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const char* label, int which) {
    md << "| " << label;
    for (const char* c : kConditions) {
      const toy2d::Metrics& m = pooled[c].all.metrics;
      const auto& paper = kPaper.at(c);
      if (which == 2) {
        char b[16];
        std::snprintf(b, sizeof(b), "%.0f", paper[2]);
        md << " | " << b << " | " << Steps(m);
      } else if (which == 3) {
        md << " | – | " << PctCi(m.reach_and_avoid_rate, m.reach_and_avoid_ci);
      } else {
        md << " | " << Pct(paper[which]) << " | "
           << (which == 0 ? PctCi(m.reach_rate, m.reach_ci) : PctCi(m.avoid_rate, m.avoid_ci));
      }
    }
    md << " |\n";
  };
  row("Reach goal", 0);
  row("Avoid obstacle", 1);
  row("Average steps", 2);
  row("Reach and avoid", 3);
  if (config.datasets > 1) {
    md << "\n## Between datasets\n\nReach and avoid of each dataset (its " << per_dataset_units
       << " controller(s) pooled): the mean over the " << config.datasets
       << " datasets with its 95% t-interval (the datasets are the samples, " << config.datasets - 1
       << " degrees of freedom), and the range.\n\n| condition | pooled | mean over datasets [95%] "
          "| min–max |\n|---|---|---|---|\n";
    for (const char* c : kConditions) {
      md << "| " << kLabel.at(c) << " | " << Pct(pooled[c].all.metrics.reach_and_avoid_rate)
         << " | " << SpreadText(pooled[c].spread) << " |\n";
    }
    md << "\nPer dataset (reach / avoid / steps):\n\n| dataset (first game seed) | games played | "
          "steps with p = 1 | No BP | BP u | BP p | BP u and p |\n|---|---|---|---|---|---|---|\n";
    for (int k = 0; k < config.datasets; ++k) {
      const toy2d::CollectionReport& r = data[k].report;
      char b[64];
      std::snprintf(b, sizeof(b), "%.1f%%",
                    100.0 * r.kept_human_steps / std::max<long long>(1, r.kept_steps));
      md << "| " << data[k].first_seed << " | " << r.attempts << " | " << b;
      for (const char* c : kConditions) md << " | " << ReachAvoid(pooled[c].datasets[k].metrics);
      md << " |\n";
    }
  }
  char goal[320];
  std::snprintf(
      goal, sizeof(goal),
      "\nGoal (issue 14): BP u and p reach-and-avoid >= %.0f%% pooled and no dataset below %.0f%%: "
      "pooled %.1f%%, worst dataset %.1f%% -> **%s**.\n",
      100 * kGoalPooled, 100 * kGoalWorstDataset, 100 * pooled_up, 100 * worst_up,
      goal_met ? "met" : "not met");
  md << goal;
  md << "\nPer controller (reach / avoid / steps):\n\n| controller | No BP | BP u | BP p | BP u "
        "and p |\n|---|---|---|---|---|\n";
  for (size_t i = 0; i < units.size(); ++i) {
    md << "| " << units[i].name;
    for (const char* c : kConditions) md << " | " << ReachAvoid(by_condition[c][i].metrics);
    md << " |\n";
  }
  md << "\nDiagnostics (pooled): mean predicted p, share of steps with p_pred >= 0.5, control time "
        "per step, and "
        "the learned assistance landscape on steps where the obstacle is close: the mean cosine "
        "between "
        "-grad_u p_pred and the direction away from the obstacle, and the share of those steps "
        "where it is "
        "positive (chance: 0 and 50%"
     << (config.ensemble ? "; an ensemble's first model" : "") << ").\n\n"
     << "| condition | mean p_pred | steps p_pred >= 0.5 | ms / step | mean cos(-grad p, away) | "
        "share away [95%] |\n"
     << "|---|---|---|---|---|---|\n";
  for (const char* c : kConditions) {
    const ConditionResult& all = pooled[c].all;
    const GradientDiagnostic& g = all.gradient;
    char b[192];
    std::snprintf(b, sizeof(b),
                  "| %s | %.3f | %.1f%% | %.4f | %.3f | %.0f%% [%.0f, %.0f] (%d steps) |\n",
                  kLabel.at(c).c_str(), all.mean_p_pred, 100 * all.share_p_pred_high,
                  all.control_ms_per_step, g.mean_cosine, 100 * g.share_away,
                  100 * g.share_ci.lower, 100 * g.share_ci.upper, g.near_steps);
    md << b;
  }
  if (!shift_rows.empty()) {
    md << "\n## Shifted games\n\nThe same models (trained on the standard game) on games unlike "
          "the demonstrations, "
       << "the same evaluation seeds. Reach and avoid pooled [95% Wilson]; per dataset: mean [95% "
          "t] | min–max.\n\n"
       << "| shift | what changes | No BP | BP u and p | BP u and p per dataset | BP u and p reach "
          "/ avoid / steps |\n"
       << "|---|---|---|---|---|---|\n";
    for (const ShiftResult& r : shift_rows) {
      md << "| " << r.name << " | " << r.change << " | "
         << PctCi(r.no_bp.all.metrics.reach_and_avoid_rate, r.no_bp.all.metrics.reach_and_avoid_ci)
         << " | "
         << PctCi(r.bp_up.all.metrics.reach_and_avoid_rate, r.bp_up.all.metrics.reach_and_avoid_ci)
         << " | " << SpreadText(r.bp_up.spread) << " | " << ReachAvoid(r.bp_up.all.metrics)
         << " |\n";
    }
  }
  if (!solver_rows.empty()) {
    md << "\n## Solvers (BP u and p, " << units[0].name << ", " << config.table_episodes
       << " episodes each, budget " << config.budget.max_iterations << " iterations)\n\n"
       << "| solver | reach goal | avoid obstacle | reach and avoid | avg steps | mean p_pred | ms "
          "/ step |\n"
       << "|---|---|---|---|---|---|---|\n";
    for (const auto& r : solver_rows) {
      char b[64];
      if (r.condition.name == "oracle") {
        std::snprintf(b, sizeof(b),
                      " | – | – |\n");  // a planner: no model, no per-step control time
      } else {
        std::snprintf(b, sizeof(b), " | %.3f | %.4f |\n", r.mean_p_pred, r.control_ms_per_step);
      }
      md << "| " << r.condition.name << " | " << PctCi(r.metrics.reach_rate, r.metrics.reach_ci)
         << " | " << PctCi(r.metrics.avoid_rate, r.metrics.avoid_ci) << " | "
         << PctCi(r.metrics.reach_and_avoid_rate, r.metrics.reach_and_avoid_ci) << " | "
         << Steps(r.metrics) << b;
    }
  }
  char teach[256];
  std::snprintf(teach, sizeof(teach),
                "\nThe scripted human over %d seeds: the straight line alone touches the obstacle "
                "in %.0f%% of games; "
                "the human prevents %.0f%% of those touches.\n",
                teacher.seeds, 100 * teacher.straight_touch_rate(), 100 * teacher.prevented_rate());
  md << teach;
  for (const DatasetModels& d : data) {
    const toy2d::CollectionReport& r = d.report;
    md << "\nCollection (games from seed " << d.first_seed << "): " << r.kept
       << " successful games kept out of " << r.attempts << " played (" << r.discarded_touch
       << " touched, " << r.discarded_timeout << " timed out); " << r.kept_human_steps << " of "
       << r.kept_steps << " recorded steps have p = 1.\n";
  }
  md << "\nFigures (`plots/toy2d_figures.py` from `figure_episodes.csv` and `learning_curve.csv`): "
        "`trajectories.png` (one evaluation seed, the four conditions, "
     << units[0].name << "), `assistance.png` (p over time), `learning_curve.png` (every model).\n";
  core::WriteFileAtomically(out + "/path_planning.md", md.str());
  core::WriteFileAtomically(out + "/path_planning.json", json.dump(2) + "\n");
  DrawPlotScript("toy2d_figures.py", out);  // from figure_episodes.csv, learning_curve.csv
  return json;
}

std::string SummaryTable(const std::vector<std::pair<std::string, nlohmann::json>>& runs) {
  auto pct_ci = [](const nlohmann::json& m, const char* key) {
    const auto& ci = m.at(std::string(key) + "_ci95");
    char b[48];
    std::snprintf(b, sizeof(b), "%.0f%% [%.0f, %.0f]", 100 * m.at(key).get<double>(),
                  100 * ci.at(0).get<double>(), 100 * ci.at(1).get<double>());
    return std::string(b);
  };
  std::ostringstream md;
  md << "| run (config) | condition | reach goal | avoid obstacle | reach and avoid | datasets "
        "min–max | avg steps |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& [folder, j] : runs) {
    const std::string where = folder + "/path_planning.json";
    try {
      const std::string config = j.value("config_file", std::string("?"));
      for (const char* c : kConditions) {
        const nlohmann::json& m = j.at("conditions").at(c);
        std::string range = "–";
        if (j.contains("between_datasets") && j["between_datasets"].contains(c) &&
            j["between_datasets"][c].value("datasets", 0) > 1) {
          const auto& b = j["between_datasets"][c];
          char r[40];
          std::snprintf(r, sizeof(r), "%.0f–%.0f%%", 100 * b.at("min").get<double>(),
                        100 * b.at("max").get<double>());
          range = r;
        }
        char steps[32] = "–";
        if (m.at("avg_steps").is_number() && std::isfinite(m.at("avg_steps").get<double>())) {
          std::snprintf(steps, sizeof(steps), "%.1f", m.at("avg_steps").get<double>());
        }
        md << "| " << folder << " (`" << config << "`) | " << kLabel.at(c) << " | "
           << pct_ci(m, "reach_goal") << " | " << pct_ci(m, "avoid_obstacle") << " | "
           << pct_ci(m, "reach_and_avoid") << " | " << range << " | " << steps << " |\n";
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(
          where + ": not a path-planning result: " + core::ClipForMessage(e.what(), 200));
    }
  }
  md << "\nPaper (Table 1): No BP 88% / 55% / 54 steps, BP u 100% / 62% / 48, BP p 76% / 50% / "
        "147, "
        "BP u and p 98% / 90% / 74 (reach / avoid / steps).\n";
  return md.str();
}

}  // namespace assistopt::experiments
