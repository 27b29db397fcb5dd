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
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "core/elapsed.h"
#include "core/message.h"
#include "core/parallel_for.h"
#include "experiments/paper_reference.h"
#include "experiments/plot_script.h"
#include "experiments/report_format.h"
#include "experiments/run_record.h"
#include "experiments/toy2d_experiment.h"
#include "experiments/train_model.h"
#include "toy2d/figure_data.h"
#include "toy2d/oracle.h"

namespace assistopt::experiments {

namespace {

using Clock = std::chrono::steady_clock;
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

// Dataset k's demonstrations (saved into out), its report in *d.
core::Dataset CollectDataset(const Toy2dExperimentConfig& config, int k, const std::string& out,
                             DatasetModels* d) {
  const toy2d::CollectionConfig collection = config.CollectionFor(k);
  d->first_seed = collection.first_seed;
  std::fprintf(stderr,
               "toy2d: dataset %d/%d (games from seed %lld): collecting %d successful games ...\n",
               k + 1, config.datasets, d->first_seed, collection.num_episodes);
  core::Dataset data = toy2d::Collect(config.game, collection, &d->report);
  core::SaveDataset(data, out + "/" + DatasetDir(config, d->first_seed));
  return data;
}

// One model of a dataset: trained, saved, with its record and learning curve.
struct TrainedModel {
  core::AutoregressiveModel model;
  nlohmann::json training;
  toy2d::LearningCurve curve;
};

TrainedModel TrainOne(const Toy2dExperimentConfig& config, const core::Dataset& data,
                      long long first_seed, long long s, const std::string& out, bool progress) {
  core::TrainerOptions options = config.TrainingFor(s);
  // Progress lines from several trainings at once would interleave: one line per model then.
  if (!progress) {
    options.progress_every = 0;
  } else if (options.progress_every == 0) {
    options.progress_every = std::max(1, options.epochs / 20);
  }
  const auto t_train = Clock::now();
  const std::string file = out + "/" + ModelFile(config, first_seed, s);
  if (config.checkpoints) options.checkpoint_path = file + ".checkpoint";
  core::TrainingResult r = TrainAndSaveModel(
      data, options, {{"collection_first_seed", std::to_string(first_seed)}}, file);
  if (!progress) {
    std::fprintf(stderr, "toy2d: model data %lld / seed %lld: %zu epochs (best %d) in %.1f s\n",
                 first_seed, s, r.history.size(), r.best_epoch, core::SecondsSince(t_train));
  }
  std::vector<double> train_loss;
  for (const auto& h : r.history) train_loss.push_back(h.train.total);
  nlohmann::json training = {{"collection_first_seed", first_seed},
                             {"seed", s},
                             {"epochs_run", r.history.size()},
                             {"best_epoch", r.best_epoch},
                             {"best_validation_loss", r.best_validation_loss},
                             {"selected_on", config.selection.on},
                             {"best_score", r.best_score},
                             {"final_train_loss", train_loss.back()},
                             {"train_episodes", r.train_episodes},
                             {"validation_episodes", r.validation_episodes},
                             {"seconds", core::SecondsSince(t_train)}};
  return {std::move(r.model),
          std::move(training),
          {first_seed, s, r.validation_episodes > 0, r.history}};
}

// Every dataset, then every (dataset, training seed) model, one per worker thread: each is
// seeded on its own and lands at its index, so nothing depends on the number of threads.
std::vector<DatasetModels> CollectAndTrainAll(const Toy2dExperimentConfig& config,
                                              const std::string& out) {
  const int datasets = config.datasets, seeds = static_cast<int>(config.training_seeds.size());
  std::vector<DatasetModels> data(datasets);
  std::vector<core::Dataset> demonstrations(datasets);
  core::ParallelFor(datasets, config.threads, [&](int k, int) {
    demonstrations[k] = CollectDataset(config, k, out, &data[k]);
  });
  std::vector<std::optional<TrainedModel>> models(static_cast<size_t>(datasets) * seeds);
  core::ParallelFor(datasets * seeds, config.threads, [&](int j, int) {
    const int k = j / seeds;
    models[j] = TrainOne(config, demonstrations[k], data[k].first_seed,
                         config.training_seeds[j % seeds], out, config.threads <= 1);
  });
  for (int j = 0; j < datasets * seeds; ++j) {
    DatasetModels& d = data[j / seeds];
    d.models.push_back(std::move(models[j]->model));
    d.training.push_back(std::move(models[j]->training));
    d.curves.push_back(std::move(models[j]->curve));
  }
  return data;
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

std::string Pct(double r) { return PercentText(r); }
std::string PctCi(double r, const core::Interval& i) { return PercentCiText(r, i.lower, i.upper); }
std::string Steps(const toy2d::Metrics& m) {
  if (m.reached == 0) return "–";
  return MeanCiText(m.mean_steps, m.mean_steps_ci.lower, m.mean_steps_ci.upper);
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

// What a reproduction computed: the stages below fill it, the reporters read it.
struct ShiftResult {
  std::string name, change;
  Pooled no_bp, bp_up;
};

struct ReproduceResult {
  toy2d::TeacherEffect teacher;
  std::vector<DatasetModels> data;
  std::vector<Unit> units;  // point into data's models
  std::map<std::string, PerUnit> by_condition;
  std::map<std::string, Pooled> pooled;
  std::vector<toy2d::FigureEpisode> panels;  // the figure's episode of each condition
  std::vector<ShiftResult> shifts;
  std::vector<ConditionResult> solver_rows;  // the solver table, the oracle last
  double seconds = 0.0;                      // up to the end of the solver table

  double PooledUp() const { return pooled.at("bp_up").all.metrics.reach_and_avoid_rate; }
  double WorstUp() const { return pooled.at("bp_up").spread.min; }
  bool GoalMet() const { return PooledUp() >= kGoalPooled && WorstUp() >= kGoalWorstDataset; }
};

// 1. What the teacher does, on seeds apart from collection and evaluation.
toy2d::TeacherEffect MeasureTeacher(const Toy2dExperimentConfig& config) {
  std::fprintf(stderr, "toy2d: measuring the scripted human ...\n");
  return toy2d::MeasureTeacher(config.game, config.collection.initial, config.collection.human,
                               config.first_eval_seed + 5000000, 500);
}

// 3. The paper's four conditions, for every unit, then pooled and per dataset.
void EvaluatePaperConditions(const Toy2dExperimentConfig& config, ReproduceResult* r) {
  for (const Condition& c : config.PaperConditions()) {
    r->by_condition[c.name] = EvaluateUnits(r->units, config, c, "table");
    r->pooled[c.name] = PoolUnits(r->by_condition[c.name], r->units, config.datasets);
  }
  const int idx = std::min<int>(config.figure_seed_index, config.episodes - 1);
  for (const Condition& c : config.PaperConditions())
    r->panels.push_back({c.name, kLabel.at(c.name), r->by_condition[c.name][0].episodes[idx]});
}

// 4. Shifted games: the same units, No BP and BP u and p.
std::vector<ShiftResult> EvaluateShifts(const Toy2dExperimentConfig& config,
                                        const std::vector<Unit>& units) {
  std::vector<ShiftResult> rows;
  const nlohmann::json settings = ToJson(config);
  for (size_t i = 0; i < config.shifts.size(); ++i) {
    Toy2dExperimentConfig shifted = config;
    shifted.game = config.shifts[i].game;
    ShiftResult r;
    r.name = config.shifts[i].name;
    r.change = ShiftText(settings["game"], settings["shifts"][i]["game"]);
    for (const char* name : {"no_bp", "bp_up"}) {
      const Condition c = config.PaperCondition(name);
      Pooled& p = c.name == "no_bp" ? r.no_bp : r.bp_up;
      p = PoolUnits(EvaluateUnits(units, shifted, c, "shift " + r.name), units, config.datasets);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

// 5. The solver table on the first unit, and the oracle's ceiling on the same seeds.
std::vector<ConditionResult> EvaluateSolverTable(const Toy2dExperimentConfig& config,
                                                 const Unit& unit) {
  std::vector<ConditionResult> rows;
  if (config.table_episodes <= 0) return rows;
  for (const Condition& c : config.SolverConditions()) {
    std::fprintf(stderr, "toy2d: solver table, %s: %d episodes ...\n", c.name.c_str(),
                 config.table_episodes);
    rows.push_back(Evaluate(unit.models, config, c, config.table_episodes, config.first_eval_seed));
  }
  std::fprintf(stderr, "toy2d: oracle (knows the obstacle's future): %d episodes ...\n",
               config.table_episodes);
  ConditionResult oracle;
  oracle.condition.name = "oracle";
  oracle.condition.solver = "none";  // it plans; no learned control is optimised
  for (int i = 0; i < config.table_episodes; ++i)
    oracle.episodes.push_back(toy2d::PlanOracle(config.game, config.first_eval_seed + i).episode);
  oracle.metrics = toy2d::ComputeMetrics(oracle.episodes);
  rows.push_back(oracle);
  return rows;
}

ReproduceResult Compute(const Toy2dExperimentConfig& config, const std::string& out,
                        Clock::time_point t0) {
  ReproduceResult r;
  r.teacher = MeasureTeacher(config);
  // 2. Demonstrations and models.
  r.data = CollectAndTrainAll(config, out);
  r.units = MakeUnits(config, r.data);
  EvaluatePaperConditions(config, &r);
  r.shifts = EvaluateShifts(config, r.units);
  r.solver_rows = EvaluateSolverTable(config, r.units[0]);
  r.seconds = core::SecondsSince(t0);
  return r;
}

// path_planning.json: the run record plus every number of the result.
nlohmann::json ResultJson(const ReproduceResult& r, const Toy2dExperimentConfig& config,
                          nlohmann::json json) {
  const toy2d::TeacherEffect& t = r.teacher;
  json["teacher"] = {{"seeds", t.seeds},
                     {"straight_line_touch_rate", t.straight_touch_rate()},
                     {"human_prevented_rate", t.prevented_rate()},
                     {"human_success_rate", t.success_rate()}};
  nlohmann::json collections = nlohmann::json::array(), training = nlohmann::json::array();
  for (const DatasetModels& d : r.data) {
    const toy2d::CollectionReport& c = d.report;
    collections.push_back({{"first_seed", d.first_seed},
                           {"attempts", c.attempts},
                           {"kept", c.kept},
                           {"discarded_touch", c.discarded_touch},
                           {"discarded_timeout", c.discarded_timeout},
                           {"kept_steps", c.kept_steps},
                           {"kept_human_steps", c.kept_human_steps}});
    for (const auto& one : d.training) training.push_back(one);
  }
  json["collection"] = collections.front();  // the first dataset (one dataset: the only one)
  json["collections"] = collections;
  json["training"] = training;
  nlohmann::json conditions, per_unit = nlohmann::json::array(),
                             per_dataset = nlohmann::json::array(), between;
  for (const char* c : kConditions) {
    conditions[c] = MetricsJson(r.pooled.at(c).all);
    between[c] = SpreadJson(r.pooled.at(c));
  }
  for (size_t i = 0; i < r.units.size(); ++i) {
    nlohmann::json row = {{"unit", r.units[i].name},
                          {"collection_first_seed", r.data[r.units[i].dataset].first_seed}};
    for (const char* c : kConditions) row[c] = MetricsJson(r.by_condition.at(c)[i]);
    per_unit.push_back(row);
  }
  for (int k = 0; k < config.datasets; ++k) {
    nlohmann::json row = {{"collection_first_seed", r.data[k].first_seed}};
    for (const char* c : kConditions) row[c] = MetricsJson(r.pooled.at(c).datasets[k]);
    per_dataset.push_back(row);
  }
  json["conditions"] = conditions;
  json["conditions_per_model"] = per_unit;
  json["conditions_per_dataset"] = per_dataset;
  json["between_datasets"] = between;
  json["goal"] = {{"bp_up_reach_and_avoid_pooled_at_least", kGoalPooled},
                  {"worst_dataset_at_least", kGoalWorstDataset},
                  {"pooled", r.PooledUp()},
                  {"worst_dataset", r.WorstUp()},
                  {"met", r.GoalMet()}};
  nlohmann::json shifts = nlohmann::json::array();
  for (const ShiftResult& s : r.shifts) {
    nlohmann::json sj = {{"name", s.name}, {"change", s.change}};
    for (const auto& [name, p] : {std::pair<const char*, const Pooled*>{"no_bp", &s.no_bp},
                                  std::pair<const char*, const Pooled*>{"bp_up", &s.bp_up}}) {
      sj[name] = MetricsJson(p->all);
      sj[name]["between_datasets"] = SpreadJson(*p);
    }
    shifts.push_back(sj);
  }
  json["shifts"] = shifts;
  nlohmann::json solvers;
  for (const ConditionResult& row : r.solver_rows) solvers[row.condition.name] = MetricsJson(row);
  json["solvers"] = solvers;
  json["seconds"] = r.seconds;
  return json;
}

// The paper's table beside the measured one, pooled over every controller.
void WritePaperTable(const ReproduceResult& r, std::ostream& md) {
  md << "| | paper No BP | measured No BP | paper BP u | measured BP u | paper BP p | measured BP "
        "p | paper BP u and p | measured BP u and p |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const char* label, int which) {
    md << "| " << label;
    for (const char* c : kConditions) {
      const toy2d::Metrics& m = r.pooled.at(c).all.metrics;
      const auto& paper = kPaperPathPlanning.at(c);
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
}

void WriteBetweenDatasets(const ReproduceResult& r, const Toy2dExperimentConfig& config,
                          std::ostream& md) {
  if (config.datasets <= 1) return;
  const int per_dataset_units =
      config.ensemble ? 1 : static_cast<int>(config.training_seeds.size());
  md << "\n## Between datasets\n\nReach and avoid of each dataset (its " << per_dataset_units
     << " controller(s) pooled): the mean over the " << config.datasets
     << " datasets with its 95% t-interval (the datasets are the samples, " << config.datasets - 1
     << " degrees of freedom), and the range.\n\n| condition | pooled | mean over datasets [95%] "
        "| min–max |\n|---|---|---|---|\n";
  for (const char* c : kConditions) {
    md << "| " << kLabel.at(c) << " | " << Pct(r.pooled.at(c).all.metrics.reach_and_avoid_rate)
       << " | " << SpreadText(r.pooled.at(c).spread) << " |\n";
  }
  md << "\nPer dataset (reach / avoid / steps):\n\n| dataset (first game seed) | games played | "
        "steps with p = 1 | No BP | BP u | BP p | BP u and p |\n|---|---|---|---|---|---|---|\n";
  for (int k = 0; k < config.datasets; ++k) {
    const toy2d::CollectionReport& c = r.data[k].report;
    char b[64];
    std::snprintf(b, sizeof(b), "%.1f%%",
                  100.0 * c.kept_human_steps / std::max<long long>(1, c.kept_steps));
    md << "| " << r.data[k].first_seed << " | " << c.attempts << " | " << b;
    for (const char* cond : kConditions)
      md << " | " << ReachAvoid(r.pooled.at(cond).datasets[k].metrics);
    md << " |\n";
  }
}

void WriteGoalAndControllers(const ReproduceResult& r, std::ostream& md) {
  char goal[320];
  std::snprintf(
      goal, sizeof(goal),
      "\nGoal (issue 14): BP u and p reach-and-avoid >= %.0f%% pooled and no dataset below %.0f%%: "
      "pooled %.1f%%, worst dataset %.1f%% -> **%s**.\n",
      100 * kGoalPooled, 100 * kGoalWorstDataset, 100 * r.PooledUp(), 100 * r.WorstUp(),
      r.GoalMet() ? "met" : "not met");
  md << goal;
  md << "\nPer controller (reach / avoid / steps):\n\n| controller | No BP | BP u | BP p | BP u "
        "and p |\n|---|---|---|---|---|\n";
  for (size_t i = 0; i < r.units.size(); ++i) {
    md << "| " << r.units[i].name;
    for (const char* c : kConditions) md << " | " << ReachAvoid(r.by_condition.at(c)[i].metrics);
    md << " |\n";
  }
}

void WriteDiagnostics(const ReproduceResult& r, const Toy2dExperimentConfig& config,
                      std::ostream& md) {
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
    const ConditionResult& all = r.pooled.at(c).all;
    const GradientDiagnostic& g = all.gradient;
    char b[192];
    std::snprintf(b, sizeof(b),
                  "| %s | %.3f | %.1f%% | %.4f | %.3f | %.0f%% [%.0f, %.0f] (%d steps) |\n",
                  kLabel.at(c).c_str(), all.mean_p_pred, 100 * all.share_p_pred_high,
                  all.control_ms_per_step, g.mean_cosine, 100 * g.share_away,
                  100 * g.share_ci.lower, 100 * g.share_ci.upper, g.near_steps);
    md << b;
  }
}

void WriteShifts(const std::vector<ShiftResult>& shifts, std::ostream& md) {
  if (shifts.empty()) return;
  md << "\n## Shifted games\n\nThe same models (trained on the standard game) on games unlike "
        "the demonstrations, "
     << "the same evaluation seeds. Reach and avoid pooled [95% Wilson]; per dataset: mean [95% "
        "t] | min–max.\n\n"
     << "| shift | what changes | No BP | BP u and p | BP u and p per dataset | BP u and p reach "
        "/ avoid / steps |\n"
     << "|---|---|---|---|---|---|\n";
  for (const ShiftResult& r : shifts) {
    md << "| " << r.name << " | " << r.change << " | "
       << PctCi(r.no_bp.all.metrics.reach_and_avoid_rate, r.no_bp.all.metrics.reach_and_avoid_ci)
       << " | "
       << PctCi(r.bp_up.all.metrics.reach_and_avoid_rate, r.bp_up.all.metrics.reach_and_avoid_ci)
       << " | " << SpreadText(r.bp_up.spread) << " | " << ReachAvoid(r.bp_up.all.metrics) << " |\n";
  }
}

void WriteSolverTable(const ReproduceResult& r, const Toy2dExperimentConfig& config,
                      std::ostream& md) {
  if (r.solver_rows.empty()) return;
  md << "\n## Solvers (BP u and p, " << r.units[0].name << ", " << config.table_episodes
     << " episodes each, budget " << config.budget.max_iterations << " iterations)\n\n"
     << "| solver | reach goal | avoid obstacle | reach and avoid | avg steps | mean p_pred | ms "
        "/ step |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& row : r.solver_rows) {
    char b[64];
    if (row.condition.name == "oracle") {
      std::snprintf(b, sizeof(b), " | – | – |\n");  // a planner: no model, no per-step control time
    } else {
      std::snprintf(b, sizeof(b), " | %.3f | %.4f |\n", row.mean_p_pred, row.control_ms_per_step);
    }
    md << "| " << row.condition.name << " | " << PctCi(row.metrics.reach_rate, row.metrics.reach_ci)
       << " | " << PctCi(row.metrics.avoid_rate, row.metrics.avoid_ci) << " | "
       << PctCi(row.metrics.reach_and_avoid_rate, row.metrics.reach_and_avoid_ci) << " | "
       << Steps(row.metrics) << b;
  }
}

void WriteTeacherAndCollections(const ReproduceResult& r, std::ostream& md) {
  char teach[256];
  std::snprintf(teach, sizeof(teach),
                "\nThe scripted human over %d seeds: the straight line alone touches the obstacle "
                "in %.0f%% of games; "
                "the human prevents %.0f%% of those touches.\n",
                r.teacher.seeds, 100 * r.teacher.straight_touch_rate(),
                100 * r.teacher.prevented_rate());
  md << teach;
  for (const DatasetModels& d : r.data) {
    const toy2d::CollectionReport& c = d.report;
    md << "\nCollection (games from seed " << d.first_seed << "): " << c.kept
       << " successful games kept out of " << c.attempts << " played (" << c.discarded_touch
       << " touched, " << c.discarded_timeout << " timed out); " << c.kept_human_steps << " of "
       << c.kept_steps << " recorded steps have p = 1.\n";
  }
}

// path_planning.md, section by section.
std::string ResultMarkdown(const ReproduceResult& r, const Toy2dExperimentConfig& config,
                           const nlohmann::json& json, long long seed,
                           const std::string& config_path, double seconds) {
  std::ostringstream md;
  md << "# Path planning (paper Table 1) reproduced on the Box2D toy game\n\n"
     << "Generated by `assistopt toy2d reproduce --config " << config_path << "` (git "
     << json["git"].get<std::string>() << ", seed " << seed << ", "
     << json["cpu"].get<std::string>() << "), in " << static_cast<int>(seconds) << " s. "
     << config.datasets << " independent dataset(s) of " << config.collection.num_episodes
     << " games × " << config.training_seeds.size() << " training seed(s)"
     << (config.ensemble ? ", each dataset's models acting as one ensemble controller" : "")
     << ". Rates are over all " << r.units.size() * config.episodes
     << " evaluation episodes of all " << r.units.size() << " controller(s) pooled ("
     << config.episodes
     << " episodes per condition and controller, the same evaluation seeds in every condition), "
     << "with 95% Wilson intervals; steps are the mean over episodes that reached the goal with a "
        "95% t-interval.\n\n";
  WritePaperTable(r, md);
  WriteBetweenDatasets(r, config, md);
  WriteGoalAndControllers(r, md);
  WriteDiagnostics(r, config, md);
  WriteShifts(r.shifts, md);
  WriteSolverTable(r, config, md);
  WriteTeacherAndCollections(r, md);
  md << "\nFigures (`plots/toy2d_figures.py` from `figure_episodes.csv` and `learning_curve.csv`): "
        "`trajectories.png` (one evaluation seed, the four conditions, "
     << r.units[0].name
     << "), `assistance.png` (p over time), `learning_curve.png` (every model).\n";
  return md.str();
}

}  // namespace

// plan -> compute (ReproduceResult) -> reporters (JSON, Markdown, the figures' CSV).
nlohmann::json Reproduce(const Toy2dExperimentConfig& config, const std::string& out,
                         long long seed, const std::string& config_path) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument(config_path + ": " + why);
  const auto t0 = Clock::now();
  std::filesystem::create_directories(out + "/models");
  nlohmann::json record = RunRecord(seed, ToJson(config));
  record["config_file"] = config_path;
  const ReproduceResult r = Compute(config, out, t0);

  std::vector<toy2d::LearningCurve> curves;
  for (const DatasetModels& d : r.data)
    curves.insert(curves.end(), d.curves.begin(), d.curves.end());
  core::WriteFileAtomically(out + "/learning_curve.csv", toy2d::LearningCurvesCsv(curves));
  core::WriteFileAtomically(out + "/figure_episodes.csv", toy2d::FigureEpisodesCsv(r.panels));
  const nlohmann::json json = ResultJson(r, config, std::move(record));
  core::WriteFileAtomically(
      out + "/path_planning.md",
      ResultMarkdown(r, config, json, seed, config_path, core::SecondsSince(t0)));
  core::WriteFileAtomically(out + "/path_planning.json", json.dump(2) + "\n");
  DrawPlotScript("toy2d_figures.py", out);  // from figure_episodes.csv, learning_curve.csv
  return json;
}

core::Dataset LoadToy2dDataset(const std::string& directory) {
  core::Dataset data = core::LoadDataset(directory);
  if (!(data.layout == core::Layout::Toy2d()))
    throw std::runtime_error(directory + "/manifest.json: the layout is not the toy game's (" +
                             core::ClipForMessage(data.layout.Describe(), 120) + ")");
  return data;
}

std::string SummaryTable(const std::vector<std::pair<std::string, nlohmann::json>>& runs) {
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
        const std::string name = std::string("conditions.") + c + ".";
        std::string range = "–";
        if (j.contains("between_datasets") && j["between_datasets"].contains(c) &&
            j["between_datasets"][c].value("datasets", 0) > 1) {
          const auto& b = j["between_datasets"][c];
          const std::string at = std::string("between_datasets.") + c + ".";
          const double lo = RateValue(b.at("min"), at + "min");
          const double hi = RateValue(b.at("max"), at + "max");
          if (lo > hi) throw std::invalid_argument(at + "min is above " + at + "max");
          char r[40];
          std::snprintf(r, sizeof(r), "%.0f–%.0f%%", 100 * lo, 100 * hi);
          range = r;
        }
        char steps[32] = "–";
        if (const nlohmann::json& v = m.at("avg_steps"); !v.is_null()) {
          // null: no episode reached the goal. A game has at most max_steps (<= 1e6) steps.
          if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= 1e6))
            throw std::invalid_argument(name + "avg_steps = " + core::ClipForMessage(v.dump(), 40) +
                                        " is not a step count in [0, 1e6]");
          std::snprintf(steps, sizeof(steps), "%.1f", v.get<double>());
        }
        try {
          // Reaching and avoiding cannot be more common than reaching, or than avoiding.
          const double both = RateValue(m.at("reach_and_avoid"), "reach_and_avoid");
          if (both > RateValue(m.at("reach_goal"), "reach_goal") + 1e-12 ||
              both > RateValue(m.at("avoid_obstacle"), "avoid_obstacle") + 1e-12)
            throw std::invalid_argument("reach_and_avoid is above reach_goal or avoid_obstacle");
          md << "| " << folder << " (`" << config << "`) | " << kLabel.at(c) << " | "
             << PercentCiText(m, "reach_goal") << " | " << PercentCiText(m, "avoid_obstacle")
             << " | " << PercentCiText(m, "reach_and_avoid") << " | " << range << " | " << steps
             << " |\n";
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(name + e.what());
        }
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(
          where + ": not a path-planning result: " + core::ClipForMessage(e.what(), 200));
    } catch (const std::invalid_argument& e) {  // a rate outside [0, 1] (RateValue)
      throw std::runtime_error(where + ": not a path-planning result: " + e.what());
    }
  }
  md << "\nPaper (Table 1): No BP 88% / 55% / 54 steps, BP u 100% / 62% / 48, BP p 76% / 50% / "
        "147, "
        "BP u and p 98% / 90% / 74 (reach / avoid / steps).\n";
  return md.str();
}

}  // namespace assistopt::experiments
