// The washing episode on the simulated PR2 and the ablation around it (small sizes;
// hand-set models, so these tests do not depend on a trained one).
#include "experiments/robot_wash.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>

#include "core/atomic_file.h"
#include "core/model.h"
#include "core/random.h"
#include "experiments/robot_ablation.h"
#include "experiments/robot_p_floor.h"
#include "experiments/robot_prepare.h"
#include "robot/washing/preprocess.h"

namespace assistopt::experiments {
namespace {

namespace fs = std::filesystem;
using robot::WashPhase;
using robot::washing::Condition;

// All weights zero but the p head's bias: p_pred = p always, u_pred = 0 (the normaliser's
// mean); it records the default preprocessing, as a trained model does.
core::AutoregressiveModel ConstantModel(double p) {
  const core::Layout layout = core::Layout::Washing();
  core::LstmWeights w(core::LstmShape{layout.dim(), 4, layout.dim()});
  w.flat().setZero();
  w.d(w.flat())[layout.p_index()] = std::log(p / (1 - p));
  core::AutoregressiveModel m(layout, core::Normalizer(layout.dim()), w);
  robot::washing::StorePreprocessConfig(m, robot::washing::PreprocessConfig{});
  return m;
}

// The same, saved as robot prepare saves a model of `phase` (its phase in the metadata).
void SavePhaseModel(double p, const std::string& phase, const std::string& file) {
  core::AutoregressiveModel m = ConstantModel(p);
  m.metadata()["phase"] = phase;
  core::SaveModel(m, file);
}

SimWashOptions Short(int steps) {
  SimWashOptions o;
  o.controller.rinse_steps = o.controller.scrub_steps = steps;
  return o;
}

WashEpisodeSpec Spec(WashPhase phase, Condition condition) {
  WashEpisodeSpec s;
  s.phase = phase;
  s.object = "test_fork";
  s.seed = 5001;
  s.condition = condition;
  return s;
}

// Hostile input: a scrub model rinsed without a word. The phase in the model's metadata
// (written by robot prepare) must be the episode's; a model without it is refused too.
TEST(RequireModelOfPhase, RefusesAModelTrainedForTheOtherPhaseNamingTheFile) {
  core::AutoregressiveModel m = ConstantModel(0.1);
  try {
    RequireModelOfPhase(m, WashPhase::kRinse, "m.model");
    ADD_FAILURE() << "a model without a phase was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("m.model: the model records no phase"), std::string::npos)
        << e.what();
  }
  m.metadata()["phase"] = "scrub";
  EXPECT_NO_THROW(RequireModelOfPhase(m, WashPhase::kScrub, "m.model"));
  try {
    RequireModelOfPhase(m, WashPhase::kRinse, "dir/m.model");
    FAIL() << "a scrub model was taken for a rinse";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("dir/m.model: the model was trained for the scrub phase"),
              std::string::npos)
        << e.what();
  }
}

TEST(RunSimWashEpisode, SameSeedGivesTheSameEpisode) {
  const core::AutoregressiveModel model = ConstantModel(0.2);
  const WashEpisodeSpec spec = Spec(WashPhase::kRinse, Condition::kFullBp);
  const WashEpisodeResult a = RunSimWashEpisode(model, spec, Short(8));
  const WashEpisodeResult b = RunSimWashEpisode(model, spec, Short(8));
  ASSERT_EQ(a.trace.size(), 8u);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (size_t t = 0; t < a.trace.size(); ++t) {
    EXPECT_EQ(a.trace[t].p_pred, b.trace[t].p_pred) << t;
    EXPECT_EQ(a.trace[t].effort, b.trace[t].effort) << t;
    EXPECT_EQ(a.trace[t].u_error, b.trace[t].u_error) << t;
  }
  for (const auto& [name, value] : a.metrics) {
    if (name == "wall_seconds" || name == "decide_ms") continue;
    EXPECT_EQ(value, b.metrics.at(name)) << name;
  }
  // Another scene seed is another episode.
  WashEpisodeSpec other = spec;
  other.seed = 5002;
  const WashEpisodeResult c = RunSimWashEpisode(model, other, Short(8));
  bool differs = false;
  for (size_t t = 0; t < c.trace.size(); ++t)
    differs = differs || c.trace[t].effort != a.trace[t].effort;
  EXPECT_TRUE(differs);
}

TEST(RunSimWashEpisode, RecordsEveryStepWithFiniteMetricsAndAConsistentVerdict) {
  const core::AutoregressiveModel model = ConstantModel(0.2);
  for (WashPhase phase : {WashPhase::kRinse, WashPhase::kScrub}) {
    const WashEpisodeResult r =
        RunSimWashEpisode(model, Spec(phase, Condition::kNoBp), Short(7), {0, 6});
    EXPECT_EQ(r.trace.size(), 7u);
    EXPECT_EQ(r.status, "completed");
    EXPECT_EQ(r.frames.size(), 2u);
    for (const auto& [name, value] : r.metrics) EXPECT_TRUE(std::isfinite(value)) << name;
    EXPECT_EQ(r.success, r.failure.empty());
    EXPECT_EQ(r.metrics.at("success"), r.success ? 1.0 : 0.0);
    EXPECT_EQ(r.metrics.at("aborts"), 0);
    EXPECT_NEAR(r.metrics.at("mean_p_pred"), 0.2, 1e-9);
    EXPECT_GE(r.metrics.at("assistance_share"), 0.0);
    EXPECT_LE(r.metrics.at("assistance_share"), 1.0);
    // Seven 2 Hz steps are far too short to rinse or scrub a dish: the verdict says so.
    EXPECT_FALSE(r.success);
    if (phase == WashPhase::kScrub) EXPECT_GE(r.metrics.at("detections"), 2);
    // The CSV has a header and one row per step.
    const std::string csv = WashTraceCsv(r);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 8);
    // The record keeps every step's p_pred and the person's help beside it (the ablation's
    // grade of the prediction), matching the trace and its share.
    const nlohmann::json j = WashEpisodeJson(r);
    ASSERT_EQ(j["p_steps"]["p_pred"].size(), 7u);
    ASSERT_EQ(j["p_steps"]["person"].size(), 7u);
    double helped = 0;
    for (size_t t = 0; t < 7; ++t) {
      EXPECT_EQ(j["p_steps"]["p_pred"][t].get<double>(), r.trace[t].p_pred);
      helped += j["p_steps"]["person"][t].get<int>();
    }
    EXPECT_NEAR(helped / 7, r.metrics.at("assistance_share"), 1e-12);
  }
}

TEST(RunSimWashEpisode, AnAbortPlacesTheDishReturnsAndStartsOver) {
  // p_pred = 0.9 >= 0.8 at every step: each attempt aborts at its first step.
  const core::AutoregressiveModel model = ConstantModel(0.9);
  for (WashPhase phase : {WashPhase::kRinse, WashPhase::kScrub}) {
    SimWashOptions o = Short(6);
    o.controller.max_retries = 1;
    const WashEpisodeResult r = RunSimWashEpisode(model, Spec(phase, Condition::kFullBp), o);
    EXPECT_EQ(r.status, "aborted") << ToString(phase);
    EXPECT_EQ(r.metrics.at("aborts"), 2) << ToString(phase);
    EXPECT_EQ(r.metrics.at("recoveries"), 1) << ToString(phase);
    EXPECT_EQ(r.metrics.at("failed_recoveries"), 0) << ToString(phase);
    ASSERT_FALSE(r.recovery_messages.empty());
    EXPECT_EQ(r.recovery_messages.back(), "place and return: placed and returned");
    if (phase == WashPhase::kScrub)
      EXPECT_EQ(r.recovery_messages.front(), "retract sponge: retracted");
    if (phase == WashPhase::kRinse) EXPECT_EQ(r.recovery_messages.front(), "faucet: water off");
    EXPECT_FALSE(r.success);
    EXPECT_NE(r.failure.find("aborted"), std::string::npos) << r.failure;
    EXPECT_EQ(r.metrics.at("dropped"), 0);  // placed, not dropped
    ASSERT_EQ(r.trace.size(), 2u);          // one aborted step per attempt
    EXPECT_TRUE(r.trace[0].aborted && r.trace[1].aborted);
    EXPECT_EQ(r.trace[1].attempt, 1);
  }
}

TEST(PlanAblation, CrossesObjectsSeedsConditionsAndSolversWithTrainingSeedsInTurn) {
  AblationConfig c = DefaultAblationConfig();
  c.objects = "test_fork,flat_bowl";
  c.seeds = 4;
  const std::vector<WashEpisodeSpec> plan = PlanAblation(c);
  // 2 phases x 2 objects x 4 seeds x (5 conditions + 2 solvers).
  ASSERT_EQ(plan.size(), 2u * 2 * 4 * 7);
  std::set<std::string> keys;
  for (const WashEpisodeSpec& s : plan) {
    keys.insert(s.Key());
    EXPECT_EQ(s.training_seed, c.training_seeds[(s.seed - c.first_seed) % 3]) << s.Key();
    if (s.solver.name != "nsgd") EXPECT_EQ(s.condition, Condition::kFullBp);
  }
  EXPECT_EQ(keys.size(), plan.size());
  EXPECT_EQ(plan[5].Key(), "rinse/test_fork/s5001/t1/full_bp/nlopt:lbfgs");
  EXPECT_EQ(plan[6].solver.Label(), "ipopt+p<=0.5");
  EXPECT_TRUE(plan[6].solver.p_constraint);
  // A solver at two settings in one run: the options are in the label, so the keys differ.
  SolverSpec wide{.name = "nsgd", .options = {{"epsilon", "0.04"}, {"iterations", "5"}}};
  EXPECT_EQ(wide.Label(), "nsgd[epsilon=0.04,iterations=5]");
}

nlohmann::json Record(const std::string& object, const std::string& condition, bool success,
                      double share) {
  return {{"phase", "rinse"},       {"object", object},
          {"condition", condition}, {"solver", "nsgd"},
          {"success", success},     {"metrics", {{"assistance_share", share}, {"coverage", 0.9}}}};
}

TEST(PoolAblation, PoolsByPhaseConditionAndSolverWithIntervals) {
  const std::vector<nlohmann::json> records{
      Record("a", "no_bp", false, 0.4), Record("b", "no_bp", true, 0.2),
      Record("a", "full_bp", true, 0.1), Record("b", "full_bp", true, 0.0),
      Record("a", "no_bp", true, 0.3)};
  const std::vector<AblationCell> cells = PoolAblation(records);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].condition, "no_bp");
  EXPECT_EQ(cells[0].episodes, 3);
  EXPECT_EQ(cells[0].successes, 2);
  EXPECT_NEAR(cells[0].mean.at("assistance_share"), 0.3, 1e-12);
  // t interval of {0.4, 0.2, 0.3}: 0.3 +- 4.302653 * 0.1 / sqrt(3).
  EXPECT_NEAR(cells[0].ci.at("assistance_share").upper, 0.3 + 4.302653 * 0.1 / std::sqrt(3.0),
              1e-5);
  EXPECT_NEAR(cells[0].ci.at("assistance_share").lower, 0.3 - 4.302653 * 0.1 / std::sqrt(3.0),
              1e-5);
  // {0.1, 0.0}: 0.05 +- 12.706 * 0.0707 / sqrt(2) reaches below 0: a share's interval is clipped.
  EXPECT_EQ(cells[1].ci.at("assistance_share").lower, 0.0);
  EXPECT_NEAR(cells[1].ci.at("assistance_share").upper, 0.05 + 12.7062 * 0.05, 1e-3);
  EXPECT_NEAR(cells[0].success_ci.lower, core::WilsonInterval(2, 3).lower, 1e-12);
  const std::vector<AblationCell> only_a = PoolAblation(records, "a");
  ASSERT_EQ(only_a.size(), 2u);
  EXPECT_EQ(only_a[0].episodes, 2);
  EXPECT_NEAR(only_a[1].mean.at("assistance_share"), 0.1, 1e-12);
}

TEST(PoolAblation, AnEpisodeWhosePhysicsDivergedCountsInTheRatesButNotInTheBoxErrors) {
  std::vector<nlohmann::json> records;
  for (const double speed : {1.5, 2300.0, 0.8}) {
    nlohmann::json r = Record("a", "full_bp", false, 0.1);
    const bool diverged = speed > 20;
    r["metrics"]["sim_diverged"] = diverged ? 1.0 : 0.0;
    r["metrics"]["s_obj_error"] = diverged ? 84640.0 : 0.5;
    r["metrics"]["box_position_error_m"] = diverged ? 1272.0 : 0.01;
    r["metrics"]["u_error"] = diverged ? 3.0 : 1.0;
    records.push_back(r);
  }
  const std::vector<AblationCell> cells = PoolAblation(records);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0].episodes, 3);
  EXPECT_NEAR(cells[0].mean.at("sim_diverged"), 1.0 / 3, 1e-12);
  EXPECT_NEAR(cells[0].mean.at("s_obj_error"), 0.5, 1e-12);
  EXPECT_NEAR(cells[0].mean.at("box_position_error_m"), 0.01, 1e-12);
  EXPECT_NEAR(cells[0].mean.at("u_error"), 5.0 / 3, 1e-12);  // the commands still count
  EXPECT_NEAR(cells[0].mean.at("assistance_share"), 0.1, 1e-12);
}

TEST(PoolAblation, GradesThePredictionAgainstThePersonOnlyWhereEveryEpisodeRecordedItsSteps) {
  auto with_steps = [](const std::string& condition, std::vector<double> p_pred,
                       std::vector<int> person) {
    nlohmann::json r = Record("a", condition, true, 0.5);
    r["p_steps"] = {{"p_pred", p_pred}, {"person", person}};
    return r;
  };
  // no_bp: the flags fall on the person's steps (AUC 1); full_bp: the optimiser found
  // controls where the model says "no help" while the person helps (AUC 0).
  std::vector<nlohmann::json> records{
      with_steps("no_bp", {0.1, 0.9, 0.6}, {0, 1, 1}), with_steps("no_bp", {0.2, 0.7}, {0, 1}),
      with_steps("full_bp", {0.8, 0.1}, {0, 1}), with_steps("full_bp", {0.6, 0.3}, {0, 1})};
  std::vector<AblationCell> cells = PoolAblation(records);
  ASSERT_EQ(cells.size(), 2u);
  ASSERT_TRUE(cells[0].graded);
  EXPECT_DOUBLE_EQ(cells[0].auc.auc, 1.0);
  EXPECT_EQ(cells[0].auc.steps, 5);
  EXPECT_EQ(cells[0].auc.positives, 3);
  EXPECT_EQ(cells[0].flagged, 3);
  EXPECT_DOUBLE_EQ(cells[0].recall(), 1.0);
  EXPECT_DOUBLE_EQ(cells[0].precision(), 1.0);
  ASSERT_TRUE(cells[1].graded);
  EXPECT_DOUBLE_EQ(cells[1].auc.auc, 0.0);
  EXPECT_DOUBLE_EQ(cells[1].recall(), 0.0);
  EXPECT_EQ(cells[1].flagged, 2);
  // Per object: not graded (the bootstrap is for the pooled table).
  EXPECT_FALSE(PoolAblation(records, "a")[0].graded);
  // An episode without steps (an older record): that cell is not graded, the other is.
  records.push_back(Record("b", "full_bp", true, 0.5));
  cells = PoolAblation(records);
  EXPECT_TRUE(cells[0].graded);
  EXPECT_FALSE(cells[1].graded);
  EXPECT_EQ(cells[1].flagged, 0);
  // Mismatched lengths name the episode.
  records.back()["p_steps"] = {{"p_pred", {0.1, 0.2}}, {"person", {0}}};
  records.back()["key"] = "rinse/b/s1/t1/full_bp/nsgd";
  try {
    PoolAblation(records);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rinse/b/s1/t1/full_bp/nsgd"), std::string::npos)
        << e.what();
  }
}

TEST(LoadAblationConfig, TheNoAbortDiagnosticDiffersFromThePaperOnlyWhereItSays) {
  const std::string dir = std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/";
  const AblationConfig paper = LoadAblationConfig(dir + "paper.yaml");
  const AblationConfig c = LoadAblationConfig(dir + "checks/scrub_no_abort.yaml");
  ASSERT_EQ(c.phases.size(), 1u);
  EXPECT_EQ(c.phases[0], robot::WashPhase::kScrub);
  EXPECT_EQ(c.conditions.size(), 2u);
  EXPECT_TRUE(c.more_solvers.empty());
  EXPECT_EQ(c.wash.controller.abort_threshold, 1.0);
  EXPECT_EQ(paper.wash.controller.abort_threshold, 0.8);
  // Everything else is the paper's: the same scenes, models and controller.
  EXPECT_EQ(c.first_seed, paper.first_seed);
  EXPECT_EQ(c.seeds, paper.seeds);
  EXPECT_EQ(c.training_seeds, paper.training_seeds);
  nlohmann::json a = AblationConfigJson(c), b = AblationConfigJson(paper);
  for (nlohmann::json* j : {&a, &b}) {
    j->erase("phases");
    j->erase("conditions");
    j->erase("more_solvers");
    (*j)["controller"].erase("abort_threshold");
  }
  EXPECT_EQ(a, b);
}

TEST(LoadAblationConfig, ThePOnlyChecksOptimisePAloneAndDifferFromThePaperOnlyThere) {
  const std::string dir = std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/";
  const AblationConfig paper = LoadAblationConfig(dir + "paper.yaml");
  const AblationConfig c = LoadAblationConfig(dir + "checks/p_only.yaml");
  const AblationConfig no_abort = LoadAblationConfig(dir + "checks/p_only_no_abort.yaml");
  // Its full_bp row optimises the "need no help" term and nothing else (zero betas are
  // accepted and reach the objective).
  const core::ControllerOptions full =
      robot::washing::ApplyCondition(Condition::kFullBp, c.wash.controller.controller);
  EXPECT_EQ(full.objective.beta_s, 0.0);
  EXPECT_EQ(full.objective.beta_u, 0.0);
  EXPECT_EQ(full.objective.beta_p, 1.0);
  ASSERT_EQ(c.conditions.size(), 2u);
  EXPECT_EQ(c.conditions[0], Condition::kNoBp);
  EXPECT_EQ(c.conditions[1], Condition::kFullBp);
  EXPECT_EQ(no_abort.wash.controller.abort_threshold, 1.0);
  // Everything else is the paper's, and the two checks differ only in the abort.
  nlohmann::json a = AblationConfigJson(c), b = AblationConfigJson(paper),
                 d = AblationConfigJson(no_abort);
  for (nlohmann::json* j : {&a, &b, &d}) {
    j->erase("conditions");
    j->erase("more_solvers");
    for (const char* beta : {"beta_s", "beta_u", "beta_p"}) (*j)["controller"].erase(beta);
  }
  EXPECT_EQ(a, b);
  d["controller"]["abort_threshold"] = a["controller"]["abort_threshold"];
  EXPECT_EQ(a, d);
}

TEST(LoadAblationConfig, TheShippedConfigLoadsAndBadKeysNameFileAndKey) {
  const AblationConfig c =
      LoadAblationConfig(std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/paper.yaml");
  EXPECT_EQ(c.objects, "test");
  EXPECT_EQ(c.seeds, 10);
  EXPECT_EQ(c.conditions.size(), 5u);
  ASSERT_EQ(c.more_solvers.size(), 2u);
  EXPECT_EQ(c.more_solvers[1].name, "ipopt");
  EXPECT_TRUE(c.more_solvers[1].p_constraint);
  EXPECT_EQ(c.wash.controller.controller.budget.max_iterations, 5);
  EXPECT_EQ(AblationConfigJson(c)["more_solvers"][0]["name"], "nlopt:lbfgs");
  const std::string path = ::testing::TempDir() + "/ablation_bad.yaml";
  auto fails_with = [&](const std::string& yaml, const std::string& what) {
    core::WriteFileAtomically(path, yaml);
    try {
      LoadAblationConfig(path);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails_with("washing:\n  controler: {iterations: 5}\n", "washing.controler");
  fails_with("washing:\n  conditions: [full_bp, half_bp]\n", "half_bp");
  fails_with("washing:\n  more_solvers: [{nam: ipopt}]\n", "washing.more_solvers[0].nam");
  fails_with("washing:\n  seeds: 0\n", "seeds");
  fails_with("washing:\n  seeds: 3\n  seeds: 30\n", ":3: washing.seeds: duplicate key");
  fails_with("washing:\n  more_solvers: [{name: adam}]\n", "solver adam");
  fails_with("washing:\n  solver: {name: nsgd, options: {epsilonn: 1}}\n", "epsilonn");
  fails_with("washing:\n  objects: test_fork,plate9\n", "plate9");
  fails_with("washing:\n  more_solvers: [{name: nsgd, horizon: -1}]\n", "horizon = -1");
  fails_with("washing:\n  more_solvers: [{name: nsgd, horizon: 51}]\n", "horizon = 51");
  fails_with("washing:\n  more_solvers: [{name: nsgd, anchor_radius: -1}]\n", "anchor_radius");
  fails_with(
      "washing:\n  more_solvers: [{name: nsgd, anchor_radius: 0.1}]\n"
      "  controller: {commit_u: measured}\n",
      "commit_u");
}

TEST(LoadAblationConfig, ASolverRowsHorizonReachesItsControllerOnly) {
  const std::string path = ::testing::TempDir() + "/ablation_horizon.yaml";
  core::WriteFileAtomically(path,
                            "washing:\n  conditions: [no_bp, full_bp]\n"
                            "  more_solvers: [{name: nsgd, horizon: 10}]\n"
                            "  controller: {horizon: 2}\n");
  const AblationConfig c = LoadAblationConfig(path);
  ASSERT_EQ(c.more_solvers.size(), 1u);
  EXPECT_EQ(c.more_solvers[0].horizon, 10);
  EXPECT_EQ(c.solver.horizon, 0);
  // The row's label carries the horizon, so H = 1 and H = 10 rows of one run get distinct keys.
  EXPECT_EQ(c.more_solvers[0].Label(), "nsgd+H=10");
  const std::vector<WashEpisodeSpec> plan = PlanAblation(c);
  std::set<std::string> keys;
  for (const WashEpisodeSpec& s : plan) {
    keys.insert(s.Key());
    const int h = EpisodeControllerOptions(c.wash.controller, s).controller.objective.horizon;
    // A row's horizon wins; 0 keeps washing.controller's.
    EXPECT_EQ(h, s.solver.horizon > 0 ? 10 : 2) << s.Key();
  }
  EXPECT_EQ(keys.size(), plan.size());
  // No BP is never given a row's horizon: it executes the model's prediction.
  WashEpisodeSpec no_bp{.condition = Condition::kNoBp, .solver = c.more_solvers[0]};
  EXPECT_EQ(EpisodeControllerOptions(c.wash.controller, no_bp).controller.objective.horizon, 2);
  // The anchor radius likewise.
  SolverSpec anchored{.name = "nsgd", .anchor_radius = 0.05};
  EXPECT_EQ(anchored.Label(), "nsgd+anchor=0.05");
  WashEpisodeSpec full{.condition = Condition::kFullBp, .solver = anchored};
  EXPECT_EQ(EpisodeControllerOptions(c.wash.controller, full).anchor_radius, 0.05);
  no_bp.solver = anchored;
  EXPECT_EQ(EpisodeControllerOptions(c.wash.controller, no_bp).anchor_radius, 0.0);
}

TEST(RunAblation, WritesEveryOutputAndResumes) {
  const std::string dir = ::testing::TempDir() + "/robot_ablation_test";
  fs::remove_all(dir);
  for (const char* phase : {"rinse", "scrub"}) {
    fs::create_directories(dir + "/prepared/" + phase + "/models");
    SavePhaseModel(0.2, phase, dir + "/prepared/" + phase + "/models/model_seed1.model");
  }
  AblationConfig c = DefaultAblationConfig();
  MakeQuickAblation(&c);
  c.objects = "test_fork";
  c.wash.controller.rinse_steps = c.wash.controller.scrub_steps = 5;
  const nlohmann::json j = RunAblation(c, dir + "/prepared", dir + "/out", {{"seed", 1}}, nullptr);
  EXPECT_EQ(j["episodes"], 4);  // 2 phases x 1 object x 1 seed x (no BP, full BP)
  EXPECT_EQ(j["resumed"], 0);
  for (const char* f : {"washing.md", "washing.json", "fig20_rinse_frames.png",
                        "fig21_scrub_frames.png", "traces/rinse_test_fork_s5001_t1_no_bp_nsgd.csv",
                        "traces/scrub_test_fork_s5001_t1_full_bp_nsgd.csv",
                        "episodes/scrub_test_fork_s5001_t1_full_bp_nsgd.json"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  EXPECT_EQ(j["pooled"].size(), 4u);
  const std::string md = core::ReadFile(dir + "/out/washing.md");
  EXPECT_NE(md.find("| full_bp | nsgd |"), std::string::npos) << md;
  const nlohmann::json again =
      RunAblation(c, dir + "/prepared", dir + "/out", {{"seed", 1}}, nullptr);
  EXPECT_EQ(again["resumed"], 4);
  EXPECT_EQ(again["pooled"], j["pooled"]);
  // Hostile input (2026-12-24): an episode was resumed whenever its key matched, so other
  // settings or models reported the old numbers under the new config. Now refused, naming
  // the file; a new solver row resumes the others.
  const auto refused = [&](const AblationConfig& other, const std::string& prepared) {
    try {
      RunAblation(other, prepared, dir + "/out", {}, nullptr);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  AblationConfig longer = c;
  longer.wash.controller.scrub_steps = 6;
  EXPECT_NE(refused(longer, dir + "/prepared").find("was run with other settings or models"),
            std::string::npos);
  AblationConfig stricter = c;
  stricter.wash.success.min_dirt_removed = 0.1;
  EXPECT_NE(refused(stricter, dir + "/prepared").find("use a new --out"), std::string::npos);
  fs::copy(dir + "/prepared", dir + "/other_models", fs::copy_options::recursive);
  SavePhaseModel(0.3, "scrub", dir + "/other_models/scrub/models/model_seed1.model");
  EXPECT_NE(refused(c, dir + "/other_models").find("scrub_test_fork"), std::string::npos)
      << refused(c, dir + "/other_models");
  AblationConfig more = c;
  more.more_solvers.push_back(SolverSpec{.name = "nsgd", .options = {{"epsilon", "0.02"}}});
  EXPECT_EQ(RunAblation(more, dir + "/prepared", dir + "/out", {}, nullptr)["resumed"], 4);
  // A saved episode whose numbers cannot be true is run again, not pooled.
  const std::string saved = dir + "/out/episodes/scrub_test_fork_s5001_t1_full_bp_nsgd.json";
  nlohmann::json record = nlohmann::json::parse(core::ReadFile(saved));
  record["metrics"]["assistance_share"] = 1e308;
  core::WriteFileAtomically(saved, record.dump());
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunAblation(c, dir + "/prepared", dir + "/out", {}, nullptr)["resumed"], 3);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find(
                "metrics.assistance_share = 1e+308 is not a number in [0, 1]: run again"),
            std::string::npos);
  // A model copied over another seed's file is named (its metadata's training seed).
  core::AutoregressiveModel seed2 = ConstantModel(0.2);
  seed2.metadata()["phase"] = "rinse";
  seed2.metadata()["training_seed"] = "2";
  fs::copy(dir + "/prepared", dir + "/swapped", fs::copy_options::recursive);
  core::SaveModel(seed2, dir + "/swapped/rinse/models/model_seed1.model");
  try {
    RunAblation(c, dir + "/swapped", dir + "/out_swapped", {}, nullptr);
    ADD_FAILURE() << "a seed-2 model was washed as seed 1";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds the model of training seed 2 (metadata), not 1"),
              std::string::npos)
        << e.what();
  }
  // A missing model is named before anything runs.
  c.training_seeds = {7};
  try {
    RunAblation(c, dir + "/prepared", dir + "/out2", {}, nullptr);
    ADD_FAILURE() << "ran without a model";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("model_seed7.model"), std::string::npos) << e.what();
  }
}

// Hostile input (2026-12-24): a row listed twice counted one episode twice; lengths of 1e308 m,
// an unbounded IK budget and a success criterion switched off by .inf were accepted.
TEST(AblationConfig, RepeatedRowsAndAbsurdLengthsAreRefusedByName) {
  std::string error;
  AblationConfig c = DefaultAblationConfig();
  ASSERT_TRUE(c.IsValid(&error)) << error;
  c.conditions.push_back(Condition::kFullBp);
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("conditions: full_bp is listed twice"), std::string::npos) << error;
  c = DefaultAblationConfig();
  c.more_solvers.push_back(SolverSpec{});  // nsgd, the conditions' own solver
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("is the conditions' solver"), std::string::npos) << error;
  c = DefaultAblationConfig();
  c.more_solvers.push_back(c.more_solvers.front());
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("repeats more_solvers[0]"), std::string::npos) << error;
  c = DefaultAblationConfig();
  c.objects = "round_plate,round_plate";
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("'round_plate' is listed twice"), std::string::npos) << error;
  const std::vector<std::pair<std::function<void(AblationConfig&)>, std::string>> cases = {
      {[](AblationConfig& a) { a.wash.references.below_spout = 1e308; }, "below_spout"},
      {[](AblationConfig& a) { a.wash.references.sponge_face = 2147483647; }, "sponge_face"},
      {[](AblationConfig& a) { a.wash.references.redetect_every = 2147483647; }, "redetect_every"},
      {[](AblationConfig& a) { a.wash.recovery.max_ik_solves = 2147483647; }, "max_ik_solves"},
      {[](AblationConfig& a) {
         a.wash.success.outcome.max_hard_time = std::numeric_limits<double>::infinity();
       },
       "max_hard_time = inf s"},
      {[](AblationConfig& a) { a.wash.controller.max_retries = 2147483647; }, "max_retries"},
  };
  for (const auto& [mutate, expected] : cases) {
    AblationConfig bad = DefaultAblationConfig();
    mutate(bad);
    EXPECT_FALSE(bad.IsValid(&error)) << expected;
    EXPECT_NE(error.find(expected), std::string::npos) << error;
  }
}

TEST(SavedEpisodeProblem, ARecordMustBeItsEpisodesWithNumbersThatCanBeTrue) {
  WashEpisodeSpec spec;
  spec.phase = WashPhase::kScrub;
  spec.object = "fork";
  spec.seed = 5001;
  spec.training_seed = 1;
  spec.condition = Condition::kFullBp;
  const nlohmann::json good = {{"key", spec.Key()},
                               {"phase", "scrub"},
                               {"object", "fork"},
                               {"seed", 5001},
                               {"training_seed", 1},
                               {"condition", "full_bp"},
                               {"solver", "nsgd"},
                               {"success", false},
                               {"metrics",
                                {{"assistance_share", 0.1},
                                 {"mean_p_pred", 0.2},
                                 {"aborts", 1},
                                 {"steps", 150},
                                 {"peak_force_n", 12.5}}},
                               {"p_steps", {{"p_pred", {0.1, 0.9}}, {"person", {0, 1}}}}};
  EXPECT_EQ(SavedEpisodeProblem(good, spec), "");
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& r) { r["metrics"]["assistance_share"] = -5; },
       "metrics.assistance_share = -5 is not a number in [0, 1]"},
      {[](nlohmann::json& r) { r["metrics"]["assistance_share"] = "str"; },
       "metrics.assistance_share = \"str\""},
      {[](nlohmann::json& r) { r["metrics"]["steps"] = -3; }, "metrics.steps = -3"},
      {[](nlohmann::json& r) { r.erase("metrics"); }, "metrics is not an object"},
      {[](nlohmann::json& r) { r["metrics"].erase("aborts"); }, "metrics.aborts is missing"},
      {[](nlohmann::json& r) { r["success"] = "yes"; }, "success is not true or false"},
      {[](nlohmann::json& r) { r["condition"] = "bogus"; }, "condition is \"bogus\""},
      {[](nlohmann::json& r) { r["object"] = "cup"; }, "object is \"cup\""},
      {[](nlohmann::json& r) { r["phase"] = "rinse"; }, "phase is \"rinse\""},
      {[](nlohmann::json& r) { r.erase("p_steps"); }, "p_steps is not an object"},
      {[](nlohmann::json& r) {
         r["p_steps"]["p_pred"] = {"x", 0.1};
       },
       "p_steps.p_pred holds"},
      {[](nlohmann::json& r) { r["p_steps"]["person"] = {0}; }, "two equally long lists"},
  };
  for (const auto& [mutate, expected] : cases) {
    nlohmann::json r = good;
    mutate(r);
    EXPECT_NE(SavedEpisodeProblem(r, spec).find(expected), std::string::npos)
        << SavedEpisodeProblem(r, spec);
  }
  // The fingerprint: the plan's keys and the other solver rows do not enter it; the episode's
  // own solver settings, a washing setting and the model do.
  const AblationConfig c = DefaultAblationConfig();
  const std::string base = EpisodeFingerprint(c, spec.solver, "m1");
  AblationConfig plan = c;
  plan.objects = "fork";
  plan.seeds = 3;
  plan.threads = 1;
  plan.more_solvers.clear();
  EXPECT_EQ(EpisodeFingerprint(plan, spec.solver, "m1"), base);
  AblationConfig steps = c;
  steps.wash.controller.scrub_steps += 1;
  EXPECT_NE(EpisodeFingerprint(steps, spec.solver, "m1"), base);
  EXPECT_NE(EpisodeFingerprint(c, spec.solver, "m2"), base);
  SolverSpec anchored;
  anchored.anchor_radius = 0.05;
  EXPECT_NE(EpisodeFingerprint(c, anchored, "m1"), base);
}

TEST(RunAblation, RefusesToWashInAnotherGraspThanTheModelsWereTaughtIn) {
  const std::string dir = ::testing::TempDir() + "/robot_ablation_scene_test";
  fs::remove_all(dir);
  fs::create_directories(dir + "/prepared/scrub/models");
  SavePhaseModel(0.2, "scrub", dir + "/prepared/scrub/models/model_seed1.model");
  AblationConfig c = DefaultAblationConfig();
  MakeQuickAblation(&c);
  c.phases = {robot::WashPhase::kScrub};
  c.objects = "test_fork";
  c.conditions = {robot::washing::Condition::kNoBp};
  c.wash.controller.scrub_steps = 2;
  // The data report of a run from before the grasp keys: the explicit default grasp.
  core::WriteFileAtomically(dir + "/prepared/data.json",
                            R"({"config": {"sim": {"torso_lift": 0.2}}})");
  c.wash.sim.sim.grasp.integration = robot::sim::GraspIntegration::kImplicit;
  try {
    RunAblation(c, dir + "/prepared", dir + "/out", {}, nullptr);
    ADD_FAILURE() << "washed with another grasp";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("grasp.integration"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("explicit"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir + "/out/washing.md"));
  // Taught with the same grasp: it runs.
  core::WriteFileAtomically(
      dir + "/prepared/data.json",
      R"({"config": {"sim": {"torso_lift": 0.2, "grasp": {"integration": "implicit"},)"
      R"( "sponge_over": "footprint"}}})");
  EXPECT_EQ(RunAblation(c, dir + "/prepared", dir + "/out", {}, nullptr)["episodes"], 1);
  // A stiffness that differs is named too.
  c.wash.sim.sim.grasp.min_stiffness = 3000;
  try {
    RunAblation(c, dir + "/prepared", dir + "/out3", {}, nullptr);
    ADD_FAILURE() << "washed with another stiffness";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("grasp.min_stiffness"), std::string::npos) << e.what();
  }
  // And so is the sponge's footprint rule.
  c.wash.sim.sim.grasp.min_stiffness = 0;
  c.wash.sim.sim.sponge_over = robot::sim::SpongeOver::kCenter;
  try {
    RunAblation(c, dir + "/prepared", dir + "/out4", {}, nullptr);
    ADD_FAILURE() << "washed with another footprint rule";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sim.sponge_over = \"footprint\""), std::string::npos)
        << e.what();
  }
  // A report from before the sponge key was taught with the centre rule (the default of
  // then), whatever the default is now.
  core::WriteFileAtomically(
      dir + "/prepared/data.json",
      R"({"config": {"sim": {"torso_lift": 0.2, "grasp": {"integration": "implicit"}}}})");
  c.wash.sim.sim.sponge_over = robot::sim::SpongeOver::kFootprint;
  try {
    RunAblation(c, dir + "/prepared", dir + "/out5", {}, nullptr);
    ADD_FAILURE() << "washed a pre-footprint report with the footprint rule";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sim.sponge_over = \"center\""), std::string::npos)
        << e.what();
  }
}

TEST(LoadAblationConfig, ThePaperAndPressSettleConfigsWatchWithTheirTeachersRules) {
  // The settled press judgement and the sponge footprint are the defaults since 2026-12-18;
  // the paper config and the checks that introduced them spell them out, for the teacher,
  // the labeller check's person and the watcher alike.
  const std::string dir = std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/";
  for (const char* washing :
       {"paper.yaml", "checks/press_settle.yaml", "checks/press_settle_no_abort.yaml"}) {
    const AblationConfig a = LoadAblationConfig(dir + washing);
    EXPECT_EQ(a.wash.sim.sim.person.press_settle, 0.5) << washing;
    for (const char* data : {"paper.yaml", "checks/fresh_data_full.yaml",
                             "checks/press_settle.yaml", "checks/press_settle_fresh.yaml"}) {
      const PrepareConfig p = LoadPrepareConfig(dir + data);
      EXPECT_EQ(p.sim.sim.person.press_settle, a.wash.sim.sim.person.press_settle) << data;
      EXPECT_EQ(p.other_person.press_settle, p.sim.sim.person.press_settle) << data;
      EXPECT_EQ(p.sim.sim.sponge_over, robot::sim::SpongeOver::kFootprint) << data;
      EXPECT_EQ(a.wash.sim.sim.sponge_over, p.sim.sim.sponge_over) << washing;
    }
  }
}

// The keys (flattened JSON pointers) whose values differ between two configs' records.
std::set<std::string> DifferingKeys(const nlohmann::json& a, const nlohmann::json& b) {
  const nlohmann::json fa = a.flatten(), fb = b.flatten();
  std::set<std::string> keys;
  for (const auto& [key, value] : fa.items())
    if (!fb.contains(key) || fb.at(key) != value) keys.insert(key);
  for (const auto& [key, value] : fb.items())
    if (!fa.contains(key)) keys.insert(key);
  return keys;
}

// The exploration checks (issue 11) say what they vary and that nothing else differs: hold them
// to it, so that an edit to one of them cannot silently change another setting.
TEST(LoadPrepareConfig, TheExplorationChecksDifferFromTheirBaseOnlyInTheNoise) {
  const std::string dir = std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/checks/";
  const std::pair<const char*, const char*> pairs[] = {
      {"explore_data.yaml", "explore_data_002.yaml"},
      {"explore_data.yaml", "explore_data_010.yaml"},
      {"fresh_data_full.yaml", "explore_data_002_fresh.yaml"}};
  for (const auto& [base, check] : pairs) {
    const PrepareConfig b = LoadPrepareConfig(dir + base), c = LoadPrepareConfig(dir + check);
    EXPECT_EQ(DifferingKeys(PrepareConfigJson(b), PrepareConfigJson(c)),
              std::set<std::string>{"/sim/explore_std"})
        << base << " vs " << check;
  }
  EXPECT_EQ(LoadPrepareConfig(dir + "explore_data_002.yaml").sim.explore_std, 0.02);
  EXPECT_EQ(LoadPrepareConfig(dir + "explore_data_002_fresh.yaml").sim.explore_std, 0.02);
}

TEST(LoadAblationConfig, TheExplorationWashChecksDifferOnlyInWhatTheyVary) {
  const std::string dir = std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/checks/";
  auto keys = [&](const char* base, const char* check) {
    return DifferingKeys(AblationConfigJson(LoadAblationConfig(dir + base)),
                         AblationConfigJson(LoadAblationConfig(dir + check)));
  };
  const std::set<std::string> beta_and_conditions =
      keys("explore_validation.yaml", "explore_beta_validation_10.yaml");
  EXPECT_TRUE(beta_and_conditions.count("/controller/beta_p"));
  for (const std::string& key : beta_and_conditions)
    EXPECT_TRUE(key == "/controller/beta_p" || key.rfind("/conditions", 0) == 0) << key;
  for (const char* value : {"explore_beta_validation_3.yaml", "explore_beta_validation_30.yaml"})
    EXPECT_EQ(keys("explore_beta_validation_10.yaml", value),
              std::set<std::string>{"/controller/beta_p"})
        << value;
  for (const std::string& key : keys("explore_data_002.yaml", "explore_beta10.yaml"))
    EXPECT_TRUE(key == "/controller/beta_p" || key.rfind("/conditions", 0) == 0) << key;
  EXPECT_EQ(keys("explore_data_002.yaml", "explore_no_abort.yaml"),
            std::set<std::string>{"/controller/abort_threshold"});
  EXPECT_EQ(keys("explore_data_002.yaml", "explore_data_002_fresh.yaml"), std::set<std::string>{});
}

TEST(LoadAblationConfig, ThePadGraspChecksWashInTheGraspTheirDataIsTaughtIn) {
  const std::string dir = std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/checks/";
  for (const char* washing : {"pad_grasp.yaml", "pad_grasp_no_abort.yaml"}) {
    const AblationConfig a = LoadAblationConfig(dir + washing);
    for (const char* data : {"pad_grasp.yaml", "pad_grasp_fresh.yaml"}) {
      const PrepareConfig p = LoadPrepareConfig(dir + data);
      EXPECT_EQ(p.sim.sim.grasp.integration, robot::sim::GraspIntegration::kImplicit) << data;
      EXPECT_EQ(SceneConfigJson(p.sim.sim, p.sim.torso_lift),
                SceneConfigJson(a.wash.sim.sim, a.wash.sim.torso_lift))
          << washing << " vs " << data;
    }
  }
}

TEST(LoadAblationConfig, TheWaryChecksTeachLabelAndWatchWithTheWaryPersonAndThePaperDoesNot) {
  const std::string dir = std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/robot/";
  EXPECT_FALSE(LoadPrepareConfig(dir + "paper.yaml").sim.sim.person.wary);
  EXPECT_FALSE(LoadAblationConfig(dir + "paper.yaml").wash.sim.sim.person.wary);
  const AblationConfig a = LoadAblationConfig(dir + "checks/wary_data.yaml");
  EXPECT_TRUE(a.wash.sim.sim.person.wary);
  EXPECT_EQ(a.phases, std::vector<WashPhase>{WashPhase::kScrub});
  for (const char* data : {"checks/wary_data.yaml", "checks/wary_data_fresh.yaml"}) {
    const PrepareConfig p = LoadPrepareConfig(dir + data);
    EXPECT_TRUE(p.sim.sim.person.wary) << data;
    EXPECT_TRUE(p.other_person.wary) << data;
    EXPECT_EQ(SceneConfigJson(p.sim.sim, p.sim.torso_lift),
              SceneConfigJson(a.wash.sim.sim, a.wash.sim.torso_lift))
        << data;
  }
  // The live_p diagnostics are the wary data with the run-time filter fed 0, nothing else.
  for (const auto& [data, live_zero] : std::vector<std::pair<std::string, std::string>>{
           {"checks/wary_data.yaml", "checks/wary_live_zero.yaml"},
           {"checks/wary_data_fresh.yaml", "checks/wary_live_zero_fresh.yaml"}}) {
    const PrepareConfig row = LoadPrepareConfig(dir + data);
    const PrepareConfig zero = LoadPrepareConfig(dir + live_zero);
    EXPECT_EQ(row.preprocessing.live_p, robot::washing::LiveP::kRow) << data;
    EXPECT_EQ(zero.preprocessing.live_p, robot::washing::LiveP::kZero) << live_zero;
    nlohmann::json x = PrepareConfigJson(row), y = PrepareConfigJson(zero);
    for (nlohmann::json* j : {&x, &y}) (*j)["preprocessing"].erase("live_p");
    EXPECT_EQ(x, y) << live_zero;
  }
  // The no-abort diagnostic is wary_data.yaml's ablation with the abort off, nothing else.
  const AblationConfig n = LoadAblationConfig(dir + "checks/wary_no_abort.yaml");
  EXPECT_EQ(n.wash.controller.abort_threshold, 1.0);
  EXPECT_TRUE(n.wash.sim.sim.person.wary);
  EXPECT_EQ(a.wash.controller.abort_threshold, 0.8);
  nlohmann::json x = AblationConfigJson(n), y = AblationConfigJson(a);
  for (nlohmann::json* j : {&x, &y}) (*j)["controller"].erase("abort_threshold");
  EXPECT_EQ(x, y);
}

// `robot p-floor` on traces the washing loop wrote: the replay gives the traced p_pred, the
// floors are nested (each box contains the one before) and below p at the decided control;
// a model whose p ignores u has no avoidable alarm; bad input names the file and column.
TEST(PFloor, ReplaysTracesAndFindsTheLowestPInNestedBoxes) {
  const std::string dir = ::testing::TempDir() + "/p_floor_test";
  fs::remove_all(dir);
  fs::create_directories(dir + "/traces");
  const core::Layout layout = core::Layout::Washing();
  core::Rng rng(3);
  core::LstmWeights w(core::LstmShape{layout.dim(), 8, layout.dim()});
  w.InitializeUniform(rng);
  core::AutoregressiveModel random(layout, core::Normalizer(layout.dim()), w);
  robot::washing::StorePreprocessConfig(random, robot::washing::PreprocessConfig{});
  SimWashOptions o = Short(6);
  o.controller.abort_threshold = 1.0;  // every step sends: the replay is exact
  for (const auto& [name, model] : std::vector<std::pair<std::string, core::AutoregressiveModel>>{
           {"random", random}, {"constant", ConstantModel(0.9)}}) {
    const std::string prepared = dir + "/" + name;
    fs::create_directories(prepared + "/rinse/models");
    core::SaveModel(model, prepared + "/rinse/models/model_seed1.model");
    if (name == "random") {  // a second seed's model: the peers' check
      core::LstmWeights w2(core::LstmShape{layout.dim(), 8, layout.dim()});
      w2.InitializeUniform(rng);
      core::AutoregressiveModel peer(layout, core::Normalizer(layout.dim()), w2);
      robot::washing::StorePreprocessConfig(peer, robot::washing::PreprocessConfig{});
      core::SaveModel(peer, prepared + "/rinse/models/model_seed2.model");
    }
    const std::string traces = prepared + "/traces";
    fs::create_directories(traces);
    const WashEpisodeResult r =
        RunSimWashEpisode(model, Spec(WashPhase::kRinse, Condition::kNoBp), o);
    core::WriteFileAtomically(traces + "/rinse_test_fork_s5001_t1_no_bp_nsgd.csv", WashTraceCsv(r));
    PFloorOptions po;
    po.prepared = prepared;
    po.traces = traces;
    po.threshold = name == "random" ? 0.0 : 0.8;  // random: every step counts as an alarm
    po.iterations = 30;
    const nlohmann::json summary = PFloor(po, dir + "/" + name + "_floor");
    const nlohmann::json& rinse = summary.at("rinse");
    EXPECT_EQ(rinse.at("steps").get<int>(), 6) << name;
    EXPECT_EQ(rinse.at("alarms").get<int>(), 6) << name;
    EXPECT_LT(rinse.at("worst_replay_error").get<double>(), 1e-4) << name;
    std::ifstream in(dir + "/" + name + "_floor.json");
    const nlohmann::json all = nlohmann::json::parse(in);
    for (const nlohmann::json& step : all.at("steps")) {
      double previous = step.at("p_replayed").get<double>() + 1e-12;
      for (const nlohmann::json& f : step.at("floors")) {
        EXPECT_LE(f.get<double>(), previous) << name << " step " << step.at("step");
        previous = f.get<double>();
      }
      if (name == "constant") EXPECT_NEAR(previous, 0.9, 1e-9);  // p ignores u
    }
    const nlohmann::json& peers = rinse.at("peers");
    EXPECT_EQ(peers.at("alarms").get<int>(), name == "random" ? 6 : 0) << name;
    for (const nlohmann::json& step : all.at("steps")) {
      ASSERT_EQ(step.at("peers_at_floor").size(), name == "random" ? 4u : 0u);
      for (const nlohmann::json& q : step.at("peers_at_floor")) {
        EXPECT_GE(q.get<double>(), 0.0);
        EXPECT_LE(q.get<double>(), 1.0);
      }
    }
    if (name == "random") {
      // A model whose p depends on u: the joint range reaches below the decided control's p.
      const double at_decided = all.at("steps")[0].at("p_replayed").get<double>();
      EXPECT_LT(all.at("steps")[0].at("floors").back().get<double>(), at_decided - 1e-3);
    } else {
      for (const nlohmann::json& b : rinse.at("boxes"))
        EXPECT_EQ(b.at("alarms_avoidable").get<int>(), 0) << b.at("box");
    }
  }
  // Bad input: a trace without x columns; a folder without traces of the condition.
  const std::string bad = dir + "/bad";
  fs::create_directories(bad + "/traces");
  fs::create_directories(bad + "/rinse/models");
  core::SaveModel(ConstantModel(0.5), bad + "/rinse/models/model_seed1.model");
  core::WriteFileAtomically(bad + "/traces/rinse_a_s1_t1_no_bp_nsgd.csv",
                            "attempt,step,p_pred,aborted,refused\n0,0,0.5,0,0\n");
  PFloorOptions po;
  po.prepared = bad;
  po.traces = bad + "/traces";
  try {
    PFloor(po, dir + "/bad_floor");
    ADD_FAILURE() << "a trace without x columns was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rinse_a_s1_t1_no_bp_nsgd.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("u_decided0"), std::string::npos) << e.what();
  }
  po.condition = "full_bp";
  EXPECT_THROW(PFloor(po, dir + "/bad_floor"), std::invalid_argument);
  // Hostile input (2026-12-24): a cell that is not a number became NaN and its row was dropped
  // without a word; an attempt of 1e308 went through static_cast<int>. Both name the cell now.
  const std::string good_trace = dir + "/random/traces/rinse_test_fork_s5001_t1_no_bp_nsgd.csv";
  std::string text = core::ReadFile(good_trace);
  const size_t row2 = text.find('\n') + 1;
  for (const auto& [cell, expected] :
       std::vector<std::pair<std::string, std::string>>{{"abc", "attempt: 'abc' is not a number"},
                                                        {"1e308", "attempt: 1e+308 is not a whole"},
                                                        {"0.5", "attempt: 0.5 is not a whole"}}) {
    std::string bad_text = text;
    bad_text.replace(row2, bad_text.find(',', row2) - row2, cell);  // the first cell: attempt
    fs::create_directories(dir + "/corrupt/traces");
    core::WriteFileAtomically(dir + "/corrupt/traces/rinse_test_fork_s5001_t1_no_bp_nsgd.csv",
                              bad_text);
    PFloorOptions co;
    co.prepared = dir + "/random";
    co.traces = dir + "/corrupt/traces";
    try {
      PFloor(co, dir + "/corrupt_floor");
      ADD_FAILURE() << "accepted a trace with attempt " << cell;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(
          std::string(e.what()).find("rinse_test_fork_s5001_t1_no_bp_nsgd.csv:2: " + expected),
          std::string::npos)
          << e.what();
    }
  }
  // An output prefix inside an input folder would overwrite it (data.json of the prepared one).
  PFloorOptions into = po;
  into.prepared = dir + "/random";
  into.traces = dir + "/random/traces";
  EXPECT_THROW(PFloor(into, dir + "/random/data"), std::invalid_argument);
}

}  // namespace
}  // namespace assistopt::experiments
