#include "experiments/robot_ablation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/message.h"
#include "core/parallel_for.h"
#include "core/strict_json.h"
#include "experiments/plot_script.h"
#include "experiments/report_format.h"
#include "experiments/robot_prepare.h"
#include "experiments/sweep_shard.h"
#include "robot/washing/figures.h"
#include "solvers/registry.h"

namespace assistopt::experiments {

namespace fs = std::filesystem;
using robot::WashPhase;
using robot::washing::Condition;

namespace {
// A bound on a row's horizon: an evaluation rolls the model H steps, and the controller's
// per-step time grows with H (H = 10 is ~10x the paper's H = 1).
constexpr int kMaxHorizon = 50;
}  // namespace

bool AblationConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (phases.empty()) return fail("phases is empty");
  if (seeds < 1 || seeds > 100000)
    return fail("seeds = " + std::to_string(seeds) + " is outside [1, 100000]");
  if (first_seed < 1 || first_seed > (1ull << 40))
    return fail("first_seed = " + std::to_string(first_seed) + " is outside [1, 2^40]");
  if (training_seeds.empty()) return fail("training_seeds is empty");
  if (conditions.empty() && more_solvers.empty()) return fail("no condition and no solver to run");
  if (threads < 1 || threads > 256)
    return fail("threads = " + std::to_string(threads) + " is outside [1, 256]");
  try {
    ResolveObjects(objects);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  // Every solver and its options through the registry before any episode runs.
  std::vector<const SolverSpec*> specs{&solver};
  for (const SolverSpec& s : more_solvers) specs.push_back(&s);
  for (const SolverSpec* s : specs) {
    if (!(s->p_max > 0 && s->p_max < 1))
      return fail("solver " + s->name + ": p_max must be in (0, 1)");
    if (s->horizon < 0 || s->horizon > kMaxHorizon)
      return fail("solver " + s->Label() + ": horizon = " + std::to_string(s->horizon) +
                  " is outside [0, " + std::to_string(kMaxHorizon) + "] (0: the controller's)");
    if (!(s->anchor_radius >= 0 && std::isfinite(s->anchor_radius)))
      return fail("solver " + s->name + ": anchor_radius must be >= 0 (rad; 0: the controller's)");
    // The row's controller as a full BP episode of it will run.
    const robot::washing::WashControllerOptions row = EpisodeControllerOptions(
        wash.controller, WashEpisodeSpec{.condition = Condition::kFullBp, .solver = *s});
    std::string why;
    if (!row.IsValid(&why)) return fail("solver " + s->Label() + ": " + why);
    try {
      solvers::MakeOptimizer(s->name, s->options);
    } catch (const std::invalid_argument& e) {
      return fail("solver " + s->name + ": " + e.what());
    }
  }
  // A row listed twice ran one episode twice (two workers at once, one file) and counted it
  // twice, narrowing its interval (hostile input, 2026-12-24).
  for (size_t i = 0; i < conditions.size(); ++i)
    if (std::find(conditions.begin(), conditions.begin() + i, conditions[i]) !=
        conditions.begin() + i)
      return fail(std::string("conditions: ") + robot::washing::ToString(conditions[i]) +
                  " is listed twice");
  for (size_t i = 0; i < more_solvers.size(); ++i) {
    const std::string label = more_solvers[i].Label();
    if (label == solver.Label() &&
        std::find(conditions.begin(), conditions.end(), Condition::kFullBp) != conditions.end())
      return fail("more_solvers[" + std::to_string(i) + "] (" + label +
                  ") is the conditions' solver: its full BP row is already run");
    for (size_t k = 0; k < i; ++k)
      if (more_solvers[k].Label() == label)
        return fail("more_solvers[" + std::to_string(i) + "] (" + label +
                    ") repeats more_solvers[" + std::to_string(k) + "]");
  }
  return wash.IsValid(error);
}

AblationConfig DefaultAblationConfig() {
  AblationConfig c;
  c.more_solvers = {SolverSpec{.name = "nlopt:lbfgs"},
                    SolverSpec{.name = "ipopt", .p_constraint = true, .p_max = 0.5}};
  return c;
}

void MakeQuickAblation(AblationConfig* c) {
  c->objects = "test_fork,flat_bowl";
  c->seeds = 1;
  c->training_seeds.resize(1);
  c->conditions = {Condition::kNoBp, Condition::kFullBp};
  c->more_solvers.clear();
  c->wash.controller.rinse_steps = 12;
  c->wash.controller.scrub_steps = 12;
  c->wash.controller.max_retries = 1;
}

std::vector<WashEpisodeSpec> PlanAblation(const AblationConfig& c) {
  std::vector<WashEpisodeSpec> plan;
  const std::vector<std::string> objects = ResolveObjects(c.objects);
  for (WashPhase phase : c.phases)
    for (const std::string& object : objects)
      for (int k = 0; k < c.seeds; ++k) {
        WashEpisodeSpec s;
        s.phase = phase;
        s.object = object;
        s.seed = c.first_seed + static_cast<unsigned long long>(k);
        s.training_seed = c.training_seeds[k % c.training_seeds.size()];
        for (Condition condition : c.conditions) {
          s.condition = condition;
          s.solver = c.solver;
          plan.push_back(s);
        }
        for (const SolverSpec& solver : c.more_solvers) {
          s.condition = Condition::kFullBp;
          s.solver = solver;
          plan.push_back(s);
        }
      }
  return plan;
}

namespace {

std::string FileKey(const WashEpisodeSpec& s) {
  std::string key = s.Key();
  for (char& ch : key)
    if (ch == '/' || ch == '<' || ch == '=' || ch == '+' || ch == ':') ch = '_';
  return key;
}

const std::vector<std::string>& TableMetrics() {
  static const std::vector<std::string> names{"assistance_share",
                                              "mean_p_pred",
                                              "u_error",
                                              "s_obj_error",
                                              "box_position_error_m",
                                              "coverage",
                                              "splash",
                                              "dish_displacement_m",
                                              "dirt_removed",
                                              "in_band_share",
                                              "peak_force_n",
                                              "dropped",
                                              "sim_diverged",
                                              "aborts",
                                              "recoveries",
                                              "failed_recoveries",
                                              "steps",
                                              "decide_ms",
                                              "wall_seconds",
                                              "pushes"};
  return names;
}

bool SharesMetric(const std::string& m) {
  for (const char* share : {"assistance_share", "mean_p_pred", "coverage", "splash", "dirt_removed",
                            "in_band_share", "dropped", "sim_diverged"})
    if (m == share) return true;
  return false;
}

// A metric that cannot exceed 1: the shares pooled with clipped intervals, and the others
// that are a share or a probability.
bool AtMostOne(const std::string& m) {
  return SharesMetric(m) || m == "max_p_pred" || m == "contact_share" || m == "success";
}

std::string MeanCi(const AblationCell& c, const std::string& metric, int digits) {
  if (!c.mean.count(metric)) return "-";
  const core::Interval ci = c.ci.at(metric);
  return FixedText(c.mean.at(metric), digits) + " [" + FixedText(ci.lower, digits) + ", " +
         FixedText(ci.upper, digits) + "]";
}

// Episodes whose physics blew up, "k/n" ("-" for records from before the check).
std::string Diverged(const AblationCell& c) {
  if (!c.mean.count("sim_diverged")) return "-";
  return std::to_string(static_cast<int>(std::lround(c.mean.at("sim_diverged") * c.episodes))) +
         "/" + std::to_string(c.episodes);
}

std::string Percent(int k, int n, const core::Interval& ci) {
  if (n == 0) return "-";
  return FixedText(100.0 * k / n, 0) + "% [" + FixedText(100 * ci.lower, 0) + ", " +
         FixedText(100 * ci.upper, 0) + "] (" + std::to_string(k) + "/" + std::to_string(n) + ")";
}

nlohmann::json CellJson(const AblationCell& c) {
  nlohmann::json j = {
      {"phase", c.phase},         {"condition", c.condition},
      {"solver", c.solver},       {"episodes", c.episodes},
      {"successes", c.successes}, {"success_ci", {c.success_ci.lower, c.success_ci.upper}}};
  for (const auto& [k, v] : c.mean) j["mean"][k] = v;
  for (const auto& [k, v] : c.ci) j["ci"][k] = {v.lower, v.upper};
  if (c.graded) {
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    j["p_pred_vs_person"] = {
        {"auc", number(c.auc.auc)},   {"auc_ci", {number(c.auc.lower), number(c.auc.upper)}},
        {"steps", c.auc.steps},       {"person_steps", c.auc.positives},
        {"flagged_steps", c.flagged}, {"flagged_with_person", c.flagged_with_person},
        {"recall", c.recall()},       {"precision", c.precision()}};
  }
  return j;
}

// The episodes pooled once for the goals, the tables and washing.json: all objects, and
// per object.
struct Pooled {
  std::vector<AblationCell> all;
  std::map<std::string, std::vector<AblationCell>> per_object;
};
Pooled PoolAll(const std::vector<nlohmann::json>& episodes,
               const std::vector<std::string>& objects) {
  Pooled p;
  p.all = PoolAblation(episodes);
  for (const std::string& o : objects) p.per_object[o] = PoolAblation(episodes, o);
  return p;
}

// The goals of issue 11, checked on the pooled cells: full BP needs the person at least 50%
// less often than No BP with non-overlapping intervals, and succeeds on every test dish (a
// majority of its episodes succeed).
nlohmann::json CheckGoals(const Pooled& pooled, const std::vector<std::string>& objects,
                          const std::string& phase, const std::string& solver) {
  const AblationCell* none = nullptr;
  const AblationCell* full = nullptr;
  for (const AblationCell& c : pooled.all) {
    if (c.phase != phase || c.solver != solver) continue;
    if (c.condition == "no_bp") none = &c;
    if (c.condition == "full_bp") full = &c;
  }
  nlohmann::json g = {{"phase", phase}};
  if (!none || !full) return g;
  const double a0 = none->mean.at("assistance_share"), a1 = full->mean.at("assistance_share");
  const core::Interval c0 = none->ci.at("assistance_share"), c1 = full->ci.at("assistance_share");
  g["no_bp_assistance"] = a0;
  g["full_bp_assistance"] = a1;
  g["reduction"] = a0 > 0 ? 1.0 - a1 / a0 : 0.0;
  g["intervals_overlap"] = !(c1.upper < c0.lower || c0.upper < c1.lower);
  g["half_as_often"] = a0 > 0 && a1 <= 0.5 * a0 && c1.upper < c0.lower;
  int dishes_ok = 0;
  nlohmann::json per = nlohmann::json::object();
  for (const std::string& o : objects) {
    for (const AblationCell& c : pooled.per_object.at(o)) {
      if (c.phase == phase && c.solver == solver && c.condition == "full_bp") {
        per[o] = c.episodes ? static_cast<double>(c.successes) / c.episodes : 0.0;
        if (2 * c.successes > c.episodes) ++dishes_ok;
      }
    }
  }
  g["full_bp_success_per_dish"] = per;
  g["dishes_succeeded"] = dishes_ok;
  g["dishes"] = objects.size();
  g["all_dishes"] = dishes_ok == static_cast<int>(objects.size());
  return g;
}

double EpisodeSeconds(const std::vector<nlohmann::json>& episodes) {
  double sum = 0;
  for (const nlohmann::json& e : episodes) sum += e["metrics"].value("wall_seconds", 0.0);
  return sum;
}

std::string Markdown(const AblationConfig& config, const std::vector<nlohmann::json>& episodes,
                     const Pooled& pooled_cells, const nlohmann::json& goals, double wall_seconds) {
  const std::vector<std::string> objects = ResolveObjects(config.objects);
  std::ostringstream md;
  md << "# Washing by back-propagation: the ablation on the test dishes\n\n"
     << "`assistopt robot ablation` (or `robot reproduce`): " << episodes.size() << " episodes on "
     << objects.size() << " test objects, " << config.seeds << " seeds each (scene seeds "
     << config.first_seed << "-" << config.first_seed + config.seeds - 1
     << ", never used for the data), models of " << config.training_seeds.size()
     << " training seeds (episode k: seed k mod " << config.training_seeds.size()
     << "); the episodes took " << FixedText(EpisodeSeconds(episodes), 0)
     << " s of worker time (this run: " << FixedText(wall_seconds, 0)
     << " s wall, resumed episodes not re-run). The simulated person watches every episode and "
        "pushes when its rules fire "
        "(as in the teaching): its share of steps is the ground truth of \"needs help\". "
        "95% intervals: Wilson for rates, Student t for means, over episodes.\n\n"
     << "Success (fixed before the run): the phase runs to its end (not aborted out of "
     << config.wash.controller.max_retries
     << " retries), the collection's judgement passes "
        "(rinse: splash <= "
     << config.wash.success.outcome.max_splash
     << ", coverage >= " << config.wash.success.outcome.min_coverage
     << "; scrub: not too hard, not too light), no near drop; scrub: dirt removed >= "
     << config.wash.success.min_dirt_removed << ".\n\n";
  const std::vector<AblationCell>& pooled = pooled_cells.all;
  for (WashPhase phase : config.phases) {
    const std::string ph = robot::ToString(phase);
    md << "## " << ph << "\n\n";
    md << "| condition | solver | success | person's share of steps | mean p_pred | |u - u_ref| "
          "rad | |s_obj - s_obj^ref| | ";
    md << (phase == WashPhase::kRinse ? "coverage | splash | dish displacement m"
                                      : "dirt removed | force in band | peak force N");
    md << " | aborts | drops | sim diverged "
          "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const AblationCell& c : pooled) {
      if (c.phase != ph) continue;
      md << "| " << c.condition << " | " << c.solver << " | "
         << Percent(c.successes, c.episodes, c.success_ci) << " | "
         << MeanCi(c, "assistance_share", 3) << " | " << MeanCi(c, "mean_p_pred", 3) << " | "
         << MeanCi(c, "u_error", 3) << " | " << MeanCi(c, "s_obj_error", 3) << " | ";
      if (phase == WashPhase::kRinse) {
        md << MeanCi(c, "coverage", 2) << " | " << MeanCi(c, "splash", 3) << " | "
           << MeanCi(c, "dish_displacement_m", 4);
      } else {
        md << MeanCi(c, "dirt_removed", 2) << " | " << MeanCi(c, "in_band_share", 2) << " | "
           << MeanCi(c, "peak_force_n", 1);
      }
      md << " | " << MeanCi(c, "aborts", 2) << " | " << MeanCi(c, "dropped", 2) << " | "
         << Diverged(c) << " |\n";
    }
    bool graded = false;
    for (const AblationCell& c : pooled) graded |= c.phase == ph && c.graded;
    if (graded) {
      md << "\nHow well p_pred foretold the person (every step of every episode; AUC with a 95% "
            "interval from 500 bootstrap draws of whole episodes; flagged: p_pred >= 0.5):\n\n"
            "| condition | solver | AUC | person's steps flagged | flags with the person | "
            "steps |\n|---|---|---|---|---|---|\n";
      for (const AblationCell& c : pooled) {
        if (c.phase != ph || !c.graded) continue;
        md << "| " << c.condition << " | " << c.solver << " | "
           << (std::isfinite(c.auc.auc)
                   ? FixedText(c.auc.auc, 2) + " [" + FixedText(c.auc.lower, 2) + ", " +
                         FixedText(c.auc.upper, 2) + "]"
                   : std::string("-"))
           << " | " << FixedText(100 * c.recall(), 0) << "% (" << c.flagged_with_person << "/"
           << c.auc.positives << ") | " << FixedText(100 * c.precision(), 0) << "% ("
           << c.flagged_with_person << "/" << c.flagged << ") | " << c.auc.steps << " |\n";
      }
    }
    md << "\nPer object (success, person's share of steps):\n\n| object |";
    std::vector<std::string> columns;
    for (const AblationCell& c : pooled)
      if (c.phase == ph) columns.push_back(c.condition + " / " + c.solver);
    for (const std::string& col : columns) md << " " << col << " |";
    md << "\n|---|";
    for (size_t i = 0; i < columns.size(); ++i) md << "---|";
    md << "\n";
    for (const std::string& o : objects) {
      md << "| " << o << " |";
      for (const AblationCell& c : pooled_cells.per_object.at(o)) {
        if (c.phase != ph) continue;
        md << " " << c.successes << "/" << c.episodes << ", "
           << FixedText(c.mean.count("assistance_share") ? c.mean.at("assistance_share") : 0, 3)
           << " |";
      }
      md << "\n";
    }
    for (const nlohmann::json& g : goals) {
      if (g["phase"] != ph || !g.contains("reduction")) continue;
      const double reduction = g["reduction"].get<double>();
      md << "\nGoals (" << config.solver.Label() << "): full BP needs the person "
         << FixedText(100 * std::abs(reduction), 0) << (reduction >= 0 ? "% less" : "% MORE")
         << " often than No BP (" << FixedText(g["full_bp_assistance"].get<double>(), 3) << " vs "
         << FixedText(g["no_bp_assistance"].get<double>(), 3) << "; intervals "
         << (g["intervals_overlap"].get<bool>() ? "overlap" : "do not overlap")
         << "): " << (g["half_as_often"].get<bool>() ? "met" : "NOT met")
         << ". Full BP succeeds on " << g["dishes_succeeded"].get<int>() << " of "
         << g["dishes"].get<int>() << " dishes (a majority of a dish's episodes): "
         << (g["all_dishes"].get<bool>() ? "met" : "NOT met") << ".\n";
    }
    md << "\n";
  }
  md << "Paper (section 4.3, figs. 16-19): with full BP the robot \"achieved scrubbing and "
        "rinsing of all seven types of tableware\"; without p the predicted assistance rose, "
        "without u the motion left the reference, without s the dish moved in the hand. The "
        "paper reports these as time series of one trial per condition, with no rates.\n";
  return md.str();
}

}  // namespace

namespace {

// Every step's p_pred and the person's help, per episode of one cell; `complete` until an
// episode without them (an older record) turns up.
struct CellSteps {
  std::vector<std::vector<double>> scores;
  std::vector<std::vector<int>> labels;
  bool complete = true;
};

void AddSteps(const nlohmann::json& e, CellSteps* steps) {
  if (!e.contains("p_steps")) {
    steps->complete = false;
    return;
  }
  steps->scores.push_back(e["p_steps"]["p_pred"].get<std::vector<double>>());
  steps->labels.push_back(e["p_steps"]["person"].get<std::vector<int>>());
  if (steps->scores.back().size() != steps->labels.back().size())
    throw std::runtime_error("robot ablation: episode " + e.value("key", std::string("?")) +
                             ": p_steps has " + std::to_string(steps->scores.back().size()) +
                             " predictions for " + std::to_string(steps->labels.back().size()) +
                             " person steps");
}

// AblationCell's p_pred grade from the steps of every one of its episodes.
void GradePredictions(const CellSteps& steps, AblationCell* c) {
  if (!steps.complete || steps.scores.empty()) return;
  for (size_t e = 0; e < steps.scores.size(); ++e)
    for (size_t t = 0; t < steps.scores[e].size(); ++t) {
      const bool flag = steps.scores[e][t] >= 0.5;
      c->flagged += flag;
      c->flagged_with_person += flag && steps.labels[e][t] == 1;
    }
  c->auc = robot::washing::EpisodeBootstrapAuc(steps.scores, steps.labels, 500, 1);
  c->graded = true;
}

}  // namespace

std::vector<AblationCell> PoolAblation(const std::vector<nlohmann::json>& episodes,
                                       const std::string& object) {
  std::vector<AblationCell> cells;
  std::map<std::string, std::map<std::string, std::vector<double>>> values;
  std::map<std::string, CellSteps> steps;  // the p_pred grade: pooled over all objects only
  for (const nlohmann::json& e : episodes) {
    if (!object.empty() && e["object"] != object) continue;
    const std::string phase = e["phase"], condition = e["condition"], solver = e["solver"];
    auto it = std::find_if(cells.begin(), cells.end(), [&](const AblationCell& c) {
      return c.phase == phase && c.condition == condition && c.solver == solver;
    });
    if (it == cells.end()) {
      cells.push_back({.phase = phase, .condition = condition, .solver = solver});
      it = cells.end() - 1;
    }
    ++it->episodes;
    if (e["success"].get<bool>()) ++it->successes;
    const std::string key = phase + "|" + condition + "|" + solver;
    // After a physics blow-up the dish's box is wherever the integrator threw it (1272 m in
    // one L-BFGS rinse): such an episode counts in every rate (it fails) and in sim_diverged,
    // but not in the box-error means.
    const bool diverged = e["metrics"].value("sim_diverged", 0.0) > 0.5;
    for (const std::string& m : TableMetrics()) {
      if (diverged && (m == "s_obj_error" || m == "box_position_error_m")) continue;
      if (e["metrics"].contains(m)) values[key][m].push_back(e["metrics"][m].get<double>());
    }
    if (object.empty()) AddSteps(e, &steps[key]);
  }
  for (AblationCell& c : cells) {
    const std::string key = c.phase + "|" + c.condition + "|" + c.solver;
    c.success_ci = core::WilsonInterval(c.successes, c.episodes);
    if (object.empty()) GradePredictions(steps[key], &c);
    for (const auto& [m, v] : values[key]) {
      double sum = 0;
      for (double x : v) sum += x;
      c.mean[m] = sum / static_cast<double>(v.size());
      c.ci[m] = core::MeanTInterval(v);
      if (SharesMetric(m)) {  // a share's interval stays inside [0, 1]
        c.ci[m].lower = std::max(0.0, c.ci[m].lower);
        c.ci[m].upper = std::min(1.0, c.ci[m].upper);
      }
    }
  }
  return cells;
}

std::string EpisodeFingerprint(const AblationConfig& config, const SolverSpec& solver,
                               const std::string& model_hash) {
  nlohmann::json j = AblationConfigJson(config);
  for (const char* plan_key : {"phases", "objects", "seeds", "first_seed", "training_seeds",
                               "conditions", "threads", "solver", "more_solvers"})
    j.erase(plan_key);
  j["episode_solver"] = SolverSpecJson(solver);
  j["model"] = model_hash;
  return Fnv1a64Hex(j.dump());
}

std::string SavedEpisodeProblem(const nlohmann::json& r, const WashEpisodeSpec& spec) {
  if (!r.is_object()) return "not a JSON object";
  const std::pair<const char*, nlohmann::json> expected[] = {
      {"key", spec.Key()},
      {"phase", robot::ToString(spec.phase)},
      {"object", spec.object},
      {"seed", spec.seed},
      {"training_seed", spec.training_seed},
      {"condition", robot::washing::ToString(spec.condition)},
      {"solver", spec.solver.Label()}};
  for (const auto& [field, value] : expected)
    if (!r.contains(field) || r[field] != value)
      return std::string(field) + " is " +
             (r.contains(field) ? core::ClipForMessage(r[field].dump(), 40) : "missing") +
             ", this episode's is " + value.dump();
  if (!r.contains("success") || !r["success"].is_boolean()) return "success is not true or false";
  if (!r.contains("metrics") || !r["metrics"].is_object()) return "metrics is not an object";
  for (const auto& [name, v] : r["metrics"].items()) {
    const double hi = AtMostOne(name) ? 1.0 : std::numeric_limits<double>::max();
    if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= hi))
      return "metrics." + core::ClipForMessage(name, 40) + " = " +
             core::ClipForMessage(v.dump(), 40) + " is not a number in [0, " +
             (hi == 1.0 ? "1" : "max") + "]";
  }
  for (const char* needed : {"assistance_share", "mean_p_pred", "aborts", "steps"})
    if (!r["metrics"].contains(needed)) return std::string("metrics.") + needed + " is missing";
  if (!r.contains("p_steps") || !r["p_steps"].is_object()) return "p_steps is not an object";
  const nlohmann::json& ps = r["p_steps"];
  if (!ps.contains("p_pred") || !ps["p_pred"].is_array() || !ps.contains("person") ||
      !ps["person"].is_array() || ps["p_pred"].size() != ps["person"].size())
    return "p_steps does not hold two equally long lists p_pred and person";
  for (const nlohmann::json& p : ps["p_pred"])
    if (!p.is_number() || !(p.get<double>() >= 0 && p.get<double>() <= 1))
      return "p_steps.p_pred holds " + core::ClipForMessage(p.dump(), 40) +
             ", not a number in [0, 1]";
  for (const nlohmann::json& p : ps["person"])
    if (p != 0 && p != 1)
      return "p_steps.person holds " + core::ClipForMessage(p.dump(), 40) + ", not 0 or 1";
  return "";
}

namespace {

// The models learned one scene's dynamics (how far a press moves the dish, how the efforts
// respond): washing them in another grasp or torso height would grade the scene change,
// not the controller. The prepared data's report records its scene.
void CheckTaughtInTheSameScene(const AblationConfig& config, const std::string& prepared) {
  const std::string file = prepared + "/data.json";
  if (!fs::exists(file)) {  // models copied without their report: nothing to compare
    std::cerr << "robot ablation: warning: no " << file
              << ": the scene the models were taught in is not checked against this one\n";
    return;
  }
  nlohmann::json sim;
  try {
    sim = nlohmann::json::parse(core::ReadFile(file)).at("config").at("sim");
  } catch (const std::exception& e) {
    throw std::runtime_error("robot ablation: " + file + ": no readable config.sim (" + e.what() +
                             ")");
  }
  // Runs from before the scene keys existed used the defaults of then: the sponge over the
  // dish by its centre (the default until 2026-12-18), the explicit grasp.
  robot::sim::SimOptions legacy;
  legacy.sponge_over = robot::sim::SpongeOver::kCenter;
  nlohmann::json taught = SceneConfigJson(legacy, config.wash.sim.torso_lift);
  taught.merge_patch(sim);
  const nlohmann::json washing =
      SceneConfigJson(config.wash.sim.sim, config.wash.sim.torso_lift).flatten();
  const nlohmann::json taught_flat = taught.flatten();
  for (const auto& [key, value] : washing.items()) {
    const nlohmann::json was = taught_flat.value(key, nlohmann::json());
    if (was != value) {
      std::string name = key.substr(1);  // "/grasp/integration" -> "grasp.integration"
      std::replace(name.begin(), name.end(), '/', '.');
      throw std::invalid_argument("robot ablation: the models in " + prepared +
                                  " were taught with sim." + name + " = " + was.dump() +
                                  " but washing.sim." + name + " = " + value.dump() +
                                  ": wash in the scene the models were taught in");
    }
  }
}

}  // namespace

nlohmann::json RunAblation(const AblationConfig& config, const std::string& prepared,
                           const std::string& out, const nlohmann::json& run_record,
                           std::ostream* progress) {
  std::string error;
  if (!config.IsValid(&error)) throw std::invalid_argument("robot ablation: " + error);
  CheckTaughtInTheSameScene(config, prepared);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<WashEpisodeSpec> plan = PlanAblation(config);
  fs::create_directories(out + "/episodes");
  fs::create_directories(out + "/traces");
  // Models: one per (phase, training seed), loaded once, shared read-only by the workers.
  std::map<std::string, core::AutoregressiveModel> models;
  std::map<std::string, std::string> model_hashes;  // of each model file's bytes
  for (WashPhase phase : config.phases)
    for (unsigned long long seed : config.training_seeds) {
      const std::string file = prepared + "/" + robot::ToString(phase) + "/models/model_seed" +
                               std::to_string(seed) + ".model";
      if (!fs::exists(file))
        throw std::runtime_error("robot ablation: no model " + file +
                                 " (run `assistopt robot prepare` into " + prepared + " first)");
      core::AutoregressiveModel model = core::LoadModel(file, core::Layout::Washing());
      RequireModelOfPhase(model, phase, file);
      // A model copied over another seed's file would be washed as that seed (hostile input).
      if (const auto it = model.metadata().find("training_seed");
          it != model.metadata().end() && it->second != std::to_string(seed))
        throw std::runtime_error("robot ablation: " + file + " holds the model of training seed " +
                                 core::ClipForMessage(it->second, 20) + " (metadata), not " +
                                 std::to_string(seed));
      const std::string id = std::string(robot::ToString(phase)) + std::to_string(seed);
      models.emplace(id, std::move(model));
      model_hashes.emplace(id, Fnv1a64Hex(core::ReadFile(file)));
    }
  // The figure episodes: the first object and seed of each phase, every condition.
  const std::vector<std::string> objects = ResolveObjects(config.objects);
  auto is_figure = [&](const WashEpisodeSpec& s) {
    return s.object == objects.front() && s.seed == config.first_seed;
  };
  std::vector<nlohmann::json> records(plan.size());
  std::atomic<int> done{0}, resumed{0};
  std::mutex io;
  // An episode that throws stops the hand-out and is rethrown here (core::ParallelFor),
  // instead of terminating the process from a worker thread.
  core::ParallelFor(static_cast<int>(plan.size()), config.threads, [&](int i, int) {
    const WashEpisodeSpec& spec = plan[i];
    const std::string file = out + "/episodes/" + FileKey(spec) + ".json";
    const bool figure = is_figure(spec);
    const std::string model_id =
        std::string(robot::ToString(spec.phase)) + std::to_string(spec.training_seed);
    const std::string fingerprint =
        EpisodeFingerprint(config, spec.solver, model_hashes.at(model_id));
    if (fs::exists(file) && (!figure || fs::exists(out + "/traces/" + FileKey(spec) + ".csv"))) {
      nlohmann::json saved;
      std::string problem;
      try {
        saved = core::ParseStrictJson(core::ReadFile(file));
        problem = SavedEpisodeProblem(saved, spec);
      } catch (const std::exception& e) {
        problem = e.what();  // unreadable (a torn write cannot happen: files are atomic)
      }
      if (problem.empty()) {
        // The same episode under other settings or models is another experiment: its folder
        // is not this run's to resume (as `robot collect` refuses another collection's).
        if (saved.value("fingerprint", std::string()) != fingerprint)
          throw std::runtime_error(
              "robot ablation: " + file + " was run with other settings or models (fingerprint " +
              saved.value("fingerprint", std::string("none: recorded before fingerprints")) +
              ", this run's " + fingerprint +
              "; the washing config, its solver options or the --prepared models differ): use "
              "a new --out");
        records[i] = std::move(saved);
        ++resumed;
        ++done;
        return;
      }
      const std::lock_guard<std::mutex> lock(io);
      std::cerr << "robot ablation: " << file << ": " << problem << ": run again\n";
    }
    const core::AutoregressiveModel& model = models.at(model_id);
    std::vector<int> frames;
    if (figure && spec.condition == Condition::kFullBp && spec.solver.name == config.solver.name &&
        !spec.solver.p_constraint) {
      const int n = spec.phase == WashPhase::kRinse ? config.wash.controller.rinse_steps
                                                    : config.wash.controller.scrub_steps;
      for (int f = 0; f < 5; ++f) frames.push_back(f * (n - 1) / 4);
    }
    const WashEpisodeResult r = RunSimWashEpisode(model, spec, config.wash, frames);
    records[i] = WashEpisodeJson(r);
    records[i]["fingerprint"] = fingerprint;
    // Traces: the figure episodes, and the first object's aborted ones (figure 22).
    if (figure || (spec.object == objects.front() && r.metrics.at("aborts") > 0))
      core::WriteFileAtomically(out + "/traces/" + FileKey(spec) + ".csv", WashTraceCsv(r));
    if (!r.frames.empty())
      robot::washing::WriteFramesPng(
          r.frames, r.frame_steps,
          out + (spec.phase == WashPhase::kRinse ? "/fig20_rinse_frames.png"
                                                 : "/fig21_scrub_frames.png"));
    core::WriteFileAtomically(file, records[i].dump(1));
    const int d = ++done;
    if (progress) {
      const std::lock_guard<std::mutex> lock(io);
      *progress << "[" << d << "/" << plan.size() << "] " << spec.Key() << ": "
                << (r.success ? "ok" : r.failure) << ", person "
                << FixedText(r.metrics.at("assistance_share"), 3) << ", p_pred "
                << FixedText(r.metrics.at("mean_p_pred"), 3) << ", aborts "
                << r.metrics.at("aborts") << ", " << FixedText(r.metrics.at("wall_seconds"), 1)
                << " s" << std::endl;
    }
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const Pooled pooled = PoolAll(records, objects);
  nlohmann::json goals = nlohmann::json::array();
  for (WashPhase phase : config.phases)
    goals.push_back(CheckGoals(pooled, objects, robot::ToString(phase), config.solver.Label()));
  nlohmann::json cells = nlohmann::json::array();
  for (const AblationCell& c : pooled.all) cells.push_back(CellJson(c));
  nlohmann::json per_object = nlohmann::json::object();
  for (const auto& [o, object_cells] : pooled.per_object)
    for (const AblationCell& c : object_cells) per_object[o].push_back(CellJson(c));
  nlohmann::json j = {
      {"run", run_record},    {"episodes", plan.size()}, {"resumed", resumed.load()},
      {"wall_seconds", wall}, {"pooled", cells},         {"per_object", per_object},
      {"goals", goals}};
  core::WriteFileAtomically(out + "/washing.json", j.dump(1));
  core::WriteFileAtomically(out + "/washing.md", Markdown(config, records, pooled, goals, wall));
  DrawPlotScript("washing_figures.py", out);
  return j;
}

}  // namespace assistopt::experiments
