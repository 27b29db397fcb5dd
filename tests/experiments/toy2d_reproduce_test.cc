// End-to-end: a small collect -> train -> evaluate run of the path-planning
// experiment, its outputs, its determinism, and config errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "experiments/plot_script.h"
#include "experiments/sweep.h"
#include "experiments/toy2d_experiment.h"
#include "tests/experiments/config_table_check.h"

namespace assistopt::experiments {
namespace {

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "assistopt_toy2d_reproduce_test" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

Toy2dExperimentConfig SmokeConfig() {
  Toy2dExperimentConfig c;
  MakeQuick(&c);
  c.table_solvers = {"nsgd", "nlopt:lbfgs"};
  return c;
}

TEST(Toy2dReproduce, SmokeRunWritesTheTableJsonAndFigures) {
  const std::string out = TempDir("smoke");
  const nlohmann::json j = Reproduce(SmokeConfig(), out, 1, "smoke");
  for (const char* f :
       {"path_planning.md", "path_planning.json", "figure_episodes.csv", "learning_curve.csv",
        "dataset/manifest.json", "models/model_seed1.model"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  if (PlotScriptsCanRun()) {  // plots/toy2d_figures.py draws them from the CSV
    for (const char* f : {"trajectories.png", "assistance.png", "learning_curve.png"})
      EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  // The figure data: the four conditions' episode on the figure seed, every model's curve.
  const std::string episodes = core::ReadFile(out + "/figure_episodes.csv");
  for (const char* c : {"\nno_bp,No BP,", "\nbp_u,BP u,", "\nbp_p,BP p,", "\nbp_up,BP u and p,"})
    EXPECT_NE(episodes.find(c), std::string::npos) << c;
  EXPECT_EQ(
      core::ReadFile(out + "/learning_curve.csv")
          .rfind("collection_first_seed,training_seed,epoch,train_loss,validation_loss\n1,1,1,", 0),
      0u);
  for (const char* c : {"no_bp", "bp_u", "bp_p", "bp_up"}) {
    const auto& m = j["conditions"][c];
    EXPECT_EQ(m["episodes"].get<int>(), 6) << c;
    for (const char* k : {"reach_goal", "avoid_obstacle"}) {
      const double r = m[k].get<double>();
      EXPECT_GE(r, 0.0);
      EXPECT_LE(r, 1.0);
      EXPECT_LE(m[std::string(k) + "_ci95"][0].get<double>(), r);
      EXPECT_GE(m[std::string(k) + "_ci95"][1].get<double>(), r);
    }
  }
  // The solver table: the two solvers, the constrained and horizon rows, the oracle.
  EXPECT_EQ(j["solvers"].size(), 5u);
  EXPECT_TRUE(j["solvers"].contains("oracle"));
  EXPECT_TRUE(j["solvers"].contains("ipopt+p<=0.50"));
  EXPECT_EQ(j["collection"]["kept"].get<int>(), 12);
  EXPECT_FALSE(j["git"].get<std::string>().empty());
  const std::string md = core::ReadFile(out + "/path_planning.md");
  EXPECT_NE(md.find("| Avoid obstacle | 55% |"), std::string::npos) << md;
}

TEST(Toy2dReproduce, SameSeedGivesTheSameTable) {
  const nlohmann::json a = Reproduce(SmokeConfig(), TempDir("a"), 1, "smoke");
  // The second run also writes training checkpoints: a run-only setting, the same table.
  Toy2dExperimentConfig with_checkpoints = SmokeConfig();
  with_checkpoints.checkpoints = true;
  with_checkpoints.training.checkpoint_every = 2;
  const std::string b_dir = TempDir("b");
  const nlohmann::json b = Reproduce(with_checkpoints, b_dir, 1, "smoke");
  EXPECT_TRUE(std::filesystem::exists(b_dir + "/models/model_seed1.model.checkpoint"));
  EXPECT_EQ(ToJson(SmokeConfig(), true), ToJson(with_checkpoints, true));
  for (const char* c : {"no_bp", "bp_u", "bp_p", "bp_up"}) {
    for (const char* k : {"reach_goal", "avoid_obstacle", "avg_steps", "mean_p_pred"}) {
      EXPECT_EQ(a["conditions"][c][k], b["conditions"][c][k]) << c << " " << k;
    }
  }
  EXPECT_EQ(a["training"][0]["best_validation_loss"], b["training"][0]["best_validation_loss"]);
}

std::string ConfigError(const std::string& yaml) {
  // One folder per test case: ctest runs the cases as parallel processes, and TempDir
  // empties its folder (a shared one raced).
  const std::string path =
      TempDir(std::string("config_") +
              ::testing::UnitTest::GetInstance()->current_test_info()->name()) +
      "/bad.yaml";
  core::WriteFileAtomically(path, yaml);
  try {
    LoadToy2dConfig(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Toy2dConfig, AnUnknownKeyIsNamedWithItsSection) {
  const std::string e = ConfigError("training:\n  epohcs: 5\n");
  EXPECT_NE(e.find("bad.yaml: training.epohcs: unknown key"), std::string::npos) << e;
}

TEST(Toy2dConfig, ADuplicateKeyIsAnErrorWithItsLine) {
  // issue 15 D4: yaml-cpp would keep the first of the two values silently.
  std::string e = ConfigError("game:\n  dt: 0.1\n  dt: 0\n");
  EXPECT_NE(e.find("bad.yaml:3: game.dt: duplicate key"), std::string::npos) << e;
  e = ConfigError("training:\n  epochs: 5\ntraining:\n  epochs: 6\n");
  EXPECT_NE(e.find("bad.yaml:3: training: duplicate key"), std::string::npos) << e;
}

// Hostile input (2026-12-24): each of these ran on with rc 0 or failed naming no file.
TEST(Toy2dConfig, SecondDocumentsOctalNumbersListKeysAndFoldersAreErrorsNamingTheFile) {
  std::string e = ConfigError("game:\n  dt: 0.1\n---\ngame:\n  dt: 0\n");
  EXPECT_NE(e.find("bad.yaml: 2 YAML documents"), std::string::npos) << e;
  e = ConfigError(std::string("game:\n  dt: 0.1\n\0training:\n", 27));  // a NUL byte
  EXPECT_NE(e.find("bad.yaml: a NUL byte at offset 16"), std::string::npos) << e;
  e = ConfigError("game:\n  max_steps: 010\n");
  EXPECT_NE(e.find("bad.yaml: game.max_steps: '010' has a leading 0"), std::string::npos) << e;
  e = ConfigError("? [a, b]\n: 1\n");
  EXPECT_NE(e.find("bad.yaml:1: (top level): a key must be a plain name"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  solver_options: {epsilon: 4.0, epsilon: 5.0}\n");
  EXPECT_NE(e.find("evaluation.solver_options.epsilon: duplicate key"), std::string::npos) << e;
  e = ConfigError("training:\n  epochs: 0\n");
  EXPECT_NE(e.find("training.epochs must be >= 1"), std::string::npos) << e;
  EXPECT_TRUE(ConfigError("game:\n  max_steps: 10\n  dt: 0.05\n").empty());  // still fine
  const std::string folder = TempDir("config_folder");
  try {
    LoadToy2dConfig(folder);
    FAIL() << "a folder was read as a config";
  } catch (const std::runtime_error& x) {
    EXPECT_NE(std::string(x.what()).find(folder + ": cannot open the config file"),
              std::string::npos)
        << x.what();
  }
}

TEST(Toy2dConfig, SolverAndBetasAreCheckedBeforeAnyWork) {  // issue 15 D5
  std::string e = ConfigError("evaluation:\n  solver: adam\n");
  EXPECT_NE(e.find("evaluation.solver"), std::string::npos) << e;
  EXPECT_NE(e.find("adam"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  solver: nsgd\n  solver_options: {epsilonn: 1}\n");
  EXPECT_NE(e.find("epsilonn"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  beta_p: .inf\n");
  EXPECT_NE(e.find("must lie in [0, 1e6]"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  beta_u: 1e308\n");  // hostile input: finite but absurd
  EXPECT_NE(e.find("must lie in [0, 1e6]"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  diagnostic_clearance: .inf\n");
  EXPECT_NE(e.find("diagnostic_clearance must be finite"), std::string::npos) << e;
}

TEST(Toy2dConfig, ValuesPastTheirDocumentedRangeAreRefusedWithTheirDottedKey) {  // issue 15 D5, D6
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"evaluation:\n  iterations: 1000000000\n", "evaluation.iterations must be <= 1e5"},
      {"evaluation:\n  horizon: 1000000\n",
       "evaluation.horizon and solver_table.horizon must be <= 100"},
      {"collection:\n  human:\n    lookahead_steps: 1000000000\n",
       "collection.human.lookahead_steps must lie in [1, 1000]"},
      {"game:\n  goal_radius: .inf\n", "game.goal_radius = inf: must lie in (0, arena_size]"},
      {"game:\n  max_steps: 100000000\n", "game.max_steps = 1e+08: must lie in [1, 100000]"},
      {"game:\n  u_max: .inf\n", "game.u_max = inf"},
      {"game:\n  nominal_speed: .inf\n", "game.nominal_speed = inf"},
      {"game:\n  arena_size: 1e308\n", "game.arena_size = 1e+308"},
      {"collection:\n  first_seed: 9223372036854775807\n",
       "collection.first_seed and evaluation.first_seed must be in [0, 2^52]"},
      {"training:\n  hidden: 100000\n", "training: hidden must lie in [1, 4096]"},
      {"training:\n  learning_rate: 1e308\n", "training: adam.learning_rate must lie in (0, 10]"},
      {"evaluation:\n  episodes: 10\n  figure_seed_index: 10\n", "evaluation.figure_seed_index"},
      {"collection:\n  initial:\n    exploration_std: .inf\n",
       "collection.initial.exploration_std must lie in [0, 1e4]"},
  };
  for (const auto& [yaml, expected] : cases) {
    const std::string e = ConfigError(yaml);
    EXPECT_NE(e.find(expected), std::string::npos) << yaml << " -> " << e;
  }
}

TEST(Toy2dConfig, ABadValueIsNamed) {
  EXPECT_NE(ConfigError("evaluation:\n  episodes: many\n").find("evaluation.episodes: bad value"),
            std::string::npos);
  EXPECT_NE(ConfigError("evaluation:\n  start: sideways\n")
                .find("evaluation.start: 'sideways' is not one of predicted, previous"),
            std::string::npos);
  EXPECT_NE(ConfigError("solver_table:\n  solvers: [nsgd, adam]\n").find("unknown solver 'adam'"),
            std::string::npos);
}

// The field table (issue 12 item 2): one declaration per key serves the reader, the writer
// and the lister, so they cannot disagree; these tests would catch a key read under one
// name and written under another (as collection.initial.exploration_std once was).
Toy2dExperimentConfig PaperConfigWithAShift() {
  Toy2dExperimentConfig c = LoadToy2dConfig(ASSISTOPT_SOURCE_DIR "/experiments/toy2d/paper.yaml");
  GameShift g{"faster", c.game};
  g.game.obstacle_max_speed *= 1.5;
  c.shifts.push_back(g);
  return c;
}

TEST(Toy2dConfig, TheWrittenJsonReadsBackAsTheSameConfig) {
  const Toy2dExperimentConfig c = PaperConfigWithAShift();
  const nlohmann::json j = ToJson(c);
  // JSON is YAML: the written form is itself a config file.
  EXPECT_EQ(ToJson(ParseToy2dConfig(j.dump(), "written.json")), j);
  EXPECT_EQ(j["collection"]["initial"]["exploration_std"],
            c.collection.initial.exploration_std);  // the YAML's nesting and names
  EXPECT_EQ(j["evaluation"]["start"], "predicted");
  EXPECT_EQ(j["shifts"][0]["game"]["obstacle_max_speed"], c.shifts[0].game.obstacle_max_speed);
}

TEST(Toy2dConfig, TheListerNamesExactlyTheWrittenKeys) {
  config_testing::ExpectListerMatchesWriter(Toy2dConfigKeys(), ToJson(PaperConfigWithAShift()), "");
}

TEST(Toy2dConfig, EveryScalarKeyTheWriterWritesIsRead) {
  const nlohmann::json written = ToJson(PaperConfigWithAShift());
  const config_testing::PerturbResult r = config_testing::ExpectEveryScalarKeyIsRead(
      Toy2dConfigKeys(), written, "",
      [](const nlohmann::json& j) { return ToJson(ParseToy2dConfig(j.dump(), "perturbed.json")); });
  std::string refused;
  for (const std::string& k : r.refused) refused += "\n  " + k;
  // Most keys accept the nudge; the few refused are checked by the range test above.
  EXPECT_GE(r.read_back, 60) << "refused:" << refused;
  EXPECT_LE(r.refused.size(), 8u) << refused;
}

TEST(Toy2dConfig, RunOnlyKeysAreWrittenButNotHashed) {
  Toy2dExperimentConfig a = PaperConfigWithAShift(), b = a;
  b.threads = a.threads + 3;
  b.figure_seed_index = a.figure_seed_index + 1;
  b.training.progress_every = 7;
  EXPECT_NE(ToJson(a), ToJson(b));
  EXPECT_EQ(ToJson(a, true), ToJson(b, true));
  EXPECT_FALSE(ToJson(a, true)["evaluation"].contains("threads"));
  // A result key that used to be unsettable (Adam's beta2, the training precision) is hashed.
  b = a;
  b.training.adam.beta2 = 0.99;
  EXPECT_NE(ToJson(a, true), ToJson(b, true));
  b = a;
  b.training.precision = core::Precision::kDouble;
  EXPECT_NE(ToJson(a, true), ToJson(b, true));
  EXPECT_EQ(ToJson(b)["training"]["precision"], "double");
}

TEST(Toy2dConfig, TheKeyReferenceIsCurrent) {
  const std::string path = ASSISTOPT_SOURCE_DIR "/docs/config/toy2d_keys.md";
  std::string committed;
  ASSERT_NO_THROW(committed = core::ReadFile(path)) << path;
  EXPECT_EQ(committed, Toy2dKeyReference())
      << path << " is stale: run `assistopt toy2d keys > docs/config/toy2d_keys.md`";
}

TEST(Toy2dConfig, EvaluationSeedsMustNotOverlapCollection) {
  const std::string e = ConfigError("evaluation:\n  first_seed: 5\n");
  EXPECT_NE(e.find("overlap the collection seeds"), std::string::npos) << e;
}

TEST(Toy2dConfig, ThePaperConfigLoadsAndKeepsThePapersValues) {
  const Toy2dExperimentConfig c =
      LoadToy2dConfig(std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/toy2d/paper.yaml");
  EXPECT_EQ(c.collection.num_episodes, 150);  // C_dataset^train
  EXPECT_EQ(c.training.batch_size, 4);        // C_batch^train
  EXPECT_EQ(c.game.max_steps, 200);           // C_epoch^test
  EXPECT_EQ(c.budget.max_iterations, 5);      // C_iter^test
  EXPECT_EQ(c.training.hidden, 39);
  EXPECT_EQ(c.training_seeds.size(), 3u);
  EXPECT_GE(c.episodes, 200);
  // The choices the results were produced with (docs/method.md).
  EXPECT_EQ(c.training.epochs, 300);
  EXPECT_EQ(c.training.patience, 60);
  EXPECT_EQ(c.solver_options.at("epsilon"), "4.0");
  EXPECT_EQ(c.collection.initial.exploration_std, 0.0);
  EXPECT_EQ(c.datasets, 5);  // the table is pooled over independent datasets (issue 14)
}

TEST(ShippedConfigs, TheSweepAndTheFreshSeedCheckLoad) {
  const std::string root = ASSISTOPT_SOURCE_DIR;
  const SweepConfig sweep = LoadSweepConfig(root + "/experiments/toy2d/sweeps/tradeoff.yaml");
  EXPECT_EQ(ExpandGrid(sweep).size(), 132u);
  const SweepConfig datasets = LoadSweepConfig(root + "/experiments/toy2d/sweeps/datasets.yaml");
  EXPECT_EQ(datasets.datasets, 5);
  EXPECT_EQ(ExpandGrid(datasets).size(), 56u);
  // The new-data check: the selected point, on datasets and seeds the sweep never used.
  const Toy2dExperimentConfig check =
      LoadToy2dConfig(root + "/experiments/toy2d/checks/new_data.yaml");
  EXPECT_EQ(check.datasets, 5);
  EXPECT_EQ(check.horizon, 5);
  EXPECT_EQ(check.beta_p, 30.0);
  EXPECT_EQ(check.shifts.size(), 4u);
  EXPECT_GE(check.collection.first_seed,
            datasets.collection.first + datasets.datasets * datasets.collection.count);
  for (const SeedRange& r : {datasets.validation, datasets.test}) {
    EXPECT_TRUE(check.first_eval_seed >= r.end() ||
                check.first_eval_seed + check.episodes <= r.first);
  }
  const Toy2dExperimentConfig fresh =
      LoadToy2dConfig(root + "/experiments/toy2d/checks/fresh_seeds.yaml");
  EXPECT_EQ(fresh.collection.initial.exploration_std, 40.0);
  EXPECT_EQ(fresh.beta_p, 30.0);
  EXPECT_EQ(fresh.first_eval_seed, 3000000);
}

TEST(Toy2dDatasets, EachDatasetPlaysItsOwnGamesAndTheyNeverOverlap) {
  Toy2dExperimentConfig c;
  c.collection.first_seed = 7;
  c.collection.max_attempts = 1000;
  c.datasets = 4;
  for (int k = 0; k < 4; ++k) {
    const toy2d::CollectionConfig ck = c.CollectionFor(k);
    EXPECT_EQ(ck.first_seed, 7 + 1000 * k);
    EXPECT_EQ(ck.max_attempts, 1000);  // every game of dataset k stays below dataset k + 1's first
    EXPECT_EQ(ck.num_episodes, c.collection.num_episodes);
  }
  EXPECT_THROW(c.CollectionFor(4), std::out_of_range);
  std::string why;
  c.first_eval_seed = 3500;  // inside dataset 3's games
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("overlap the collection seeds [7, 4007)"), std::string::npos) << why;
  c.datasets = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("collection.datasets"), std::string::npos) << why;
}

TEST(Toy2dDatasets, ShiftsAndEnsembleAreReadStrictly) {
  const std::string root = ASSISTOPT_SOURCE_DIR;
  std::string e = ConfigError("shifts:\n  - {name: fast, game: {obstacle_max_sped: 30}}\n");
  EXPECT_NE(e.find("shifts[0].game.obstacle_max_sped: unknown key"), std::string::npos) << e;
  e = ConfigError("shifts:\n  - {name: a, game: {obstacle_radius: 9}}\n  - {name: a, game: {}}\n");
  EXPECT_NE(e.find("'a' is used twice"), std::string::npos) << e;
  e = ConfigError("shifts:\n  - {name: big, game: {obstacle_radius: -1}}\n");
  EXPECT_NE(e.find("shifts.big: game.obstacle_radius"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  ensemble: maybe\n");
  EXPECT_NE(e.find("evaluation.ensemble: bad value"), std::string::npos) << e;
  const Toy2dExperimentConfig c = ParseToy2dConfig(
      "game: {obstacle_radius: 8.0}\nshifts:\n  - {name: big, game: {obstacle_radius: 12.0}}\n",
      "inline");
  ASSERT_EQ(c.shifts.size(), 1u);
  EXPECT_EQ(c.shifts[0].game.obstacle_radius, 12.0);
  EXPECT_EQ(c.shifts[0].game.u_max, c.game.u_max);  // everything else is the config's game
  // Written back: the sweep hashes and records exactly what runs.
  const nlohmann::json j = ToJson(c);
  EXPECT_EQ(j["shifts"][0]["game"]["obstacle_radius"], 12.0);
  EXPECT_EQ(j["collection"]["datasets"], 1);
  EXPECT_EQ(j["evaluation"]["ensemble"], false);
}

TEST(Toy2dDatasets, TwoDatasetsAnEnsembleAndAShiftAreReportedPerDatasetAndPooled) {
  Toy2dExperimentConfig c = SmokeConfig();
  c.datasets = 2;
  c.training_seeds = {1, 2};
  c.ensemble = true;
  c.table_episodes = 0;
  GameShift shift;
  shift.name = "larger_obstacle";
  shift.game = c.game;
  shift.game.obstacle_radius = 12.0;
  c.shifts = {shift};
  const std::string out = TempDir("datasets");
  const nlohmann::json j = Reproduce(c, out, 1, "smoke");
  for (const char* f : {"datasets/1/manifest.json", "datasets/10001/manifest.json",
                        "models/data1_seed1.model", "models/data1_seed2.model",
                        "models/data10001_seed1.model", "models/data10001_seed2.model"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  ASSERT_EQ(j["collections"].size(), 2u);
  EXPECT_EQ(j["collections"][1]["first_seed"], 10001);
  // Independent collections: no game is in both datasets.
  std::set<long long> first_games, second_games;
  for (const auto& e : core::LoadDataset(out + "/datasets/1").episodes) first_games.insert(e.seed);
  for (const auto& e : core::LoadDataset(out + "/datasets/10001").episodes)
    second_games.insert(e.seed);
  EXPECT_EQ(first_games.size(), static_cast<size_t>(c.collection.num_episodes));
  for (long long g : second_games) EXPECT_EQ(first_games.count(g), 0u) << g;
  EXPECT_EQ(j["training"].size(), 4u);
  // One ensemble controller per dataset.
  ASSERT_EQ(j["conditions_per_model"].size(), 2u);
  EXPECT_EQ(j["conditions_per_model"][1]["unit"], "data 10001 / ensemble");
  ASSERT_EQ(j["conditions_per_dataset"].size(), 2u);
  for (const char* cond : {"no_bp", "bp_up"}) {
    const auto& b = j["between_datasets"][cond];
    const double r0 = j["conditions_per_dataset"][0][cond]["reach_and_avoid"].get<double>();
    const double r1 = j["conditions_per_dataset"][1][cond]["reach_and_avoid"].get<double>();
    EXPECT_DOUBLE_EQ(b["mean"].get<double>(), 0.5 * (r0 + r1)) << cond;
    EXPECT_EQ(b["min"].get<double>(), std::min(r0, r1)) << cond;
    EXPECT_EQ(b["max"].get<double>(), std::max(r0, r1)) << cond;
    // Equal episodes per dataset: the pooled rate is the datasets' mean.
    EXPECT_DOUBLE_EQ(j["conditions"][cond]["reach_and_avoid"].get<double>(), 0.5 * (r0 + r1))
        << cond;
    EXPECT_EQ(j["conditions"][cond]["episodes"], 2 * c.episodes) << cond;
  }
  EXPECT_EQ(j["goal"]["met"].get<bool>(), j["goal"]["pooled"].get<double>() >= 0.95 &&
                                              j["goal"]["worst_dataset"].get<double>() >= 0.90);
  ASSERT_EQ(j["shifts"].size(), 1u);
  EXPECT_EQ(j["shifts"][0]["change"], "obstacle_radius 8.0 → 12.0");
  EXPECT_EQ(j["shifts"][0]["bp_up"]["episodes"], 2 * c.episodes);
  EXPECT_TRUE(j["shifts"][0].contains("no_bp"));
  const std::string md = core::ReadFile(out + "/path_planning.md");
  EXPECT_NE(md.find("## Between datasets"), std::string::npos);
  EXPECT_NE(md.find("## Shifted games"), std::string::npos);
  EXPECT_NE(md.find("| 10001 |"), std::string::npos) << md;
}

TEST(Toy2dSelection, AControlScoreKeepsTheSnapshotThatPlaysBestOnItsOwnSeeds) {
  Toy2dExperimentConfig c = SmokeConfig();
  c.selection.on = "reach_and_avoid";
  c.selection.every = 5;
  c.selection.episodes = 6;
  std::string why;
  ASSERT_TRUE(c.IsValid(&why)) << why;
  const core::TrainerOptions options = c.TrainingFor(1);
  ASSERT_TRUE(static_cast<bool>(options.snapshot_score));
  EXPECT_EQ(options.seed, 1u);
  EXPECT_EQ(options.score_every, 5);
  const core::Dataset data = toy2d::Collect(c.game, c.collection, nullptr);
  const core::TrainingResult r = core::Trainer(options).Train(data);
  ASSERT_FALSE(r.scores.empty());
  double best = -1;
  for (const auto& [epoch, score] : r.scores) best = std::max(best, score);
  EXPECT_EQ(r.best_score, best);
  // The score is the kept model's BP u and p reach-and-avoid on the selection seeds.
  const Condition bp_up = c.PaperConditions()[3];
  EXPECT_EQ(Evaluate(r.model, c, bp_up, 6, c.selection.first_seed).metrics.reach_and_avoid_rate,
            r.best_score);
  // The loss-selected default has no score.
  EXPECT_FALSE(static_cast<bool>(SmokeConfig().TrainingFor(1).snapshot_score));
  // The selection games must not be evaluation or collection games, and the key is strict.
  c.selection.first_seed = c.first_eval_seed + 2;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("overlap the evaluation seeds"), std::string::npos) << why;
  const std::string e = ConfigError("training:\n  select_on: luck\n");
  EXPECT_NE(e.find("training.select_on must be 'loss' or 'reach_and_avoid'"), std::string::npos)
      << e;
}

TEST(Toy2dSummary, PutsRunsSideBySideWithTheirConfigsAndDatasetRanges) {
  auto metrics = [](double ra) {
    return nlohmann::json{{"reach_goal", 1.0},     {"reach_goal_ci95", {0.99, 1.0}},
                          {"avoid_obstacle", ra},  {"avoid_obstacle_ci95", {ra - 0.01, ra + 0.01}},
                          {"reach_and_avoid", ra}, {"reach_and_avoid_ci95", {ra - 0.01, ra + 0.01}},
                          {"avg_steps", 50.0}};
  };
  nlohmann::json literal = {{"config_file", "paper.yaml"}},
                 variant = {{"config_file", "new_data.yaml"}};
  for (const char* c : {"no_bp", "bp_u", "bp_p", "bp_up"}) {
    literal["conditions"][c] = metrics(0.52);
    variant["conditions"][c] = metrics(0.97);
    variant["between_datasets"][c] = {{"datasets", 5}, {"min", 0.943}, {"max", 0.987}};
  }
  const std::string md = SummaryTable({{"lit", literal}, {"var", variant}});
  EXPECT_NE(md.find("| lit (`paper.yaml`) | BP u and p | 100% [99, 100] | 52% [51, 53] | 52% [51, "
                    "53] | – | 50.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| var (`new_data.yaml`) | BP u and p | 100% [99, 100] | 97% [96, 98] | 97% "
                    "[96, 98] | 94–99% |"),
            std::string::npos)
      << md;
  EXPECT_LT(md.find("| lit"), md.find("| var"));  // rows in the order given
  nlohmann::json broken = literal;
  broken["conditions"].erase("bp_p");
  try {
    SummaryTable({{"old", broken}});
    FAIL() << "a result without BP p was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("old/path_planning.json: not a path-planning result"),
              std::string::npos)
        << e.what();
  }
  // Hostile input (2026-12-24): a rate of 1e308 printed "inf%" with rc 0. Values that cannot
  // be true are refused with the file and the field.
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& j) { j["conditions"]["bp_u"]["reach_and_avoid"] = 1e308; },
       "conditions.bp_u.reach_and_avoid = 1e+308 is not a rate in [0, 1]"},
      {[](nlohmann::json& j) {
         j["conditions"]["no_bp"]["avoid_obstacle_ci95"] = {-0.5, 0.5};
       },
       "conditions.no_bp.avoid_obstacle_ci95[0] = -0.5 is not a rate"},
      {[](nlohmann::json& j) { j["conditions"]["bp_p"]["avg_steps"] = -2; },
       "conditions.bp_p.avg_steps = -2 is not a step count"},
      {[](nlohmann::json& j) { j["between_datasets"]["bp_up"]["max"] = 98.7; },
       "between_datasets.bp_up.max = 98.7 is not a rate"},
  };
  for (const auto& [mutate, expected] : cases) {
    nlohmann::json bad = variant;
    mutate(bad);
    try {
      SummaryTable({{"bad", bad}});
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("bad/path_planning.json: not a path-planning result: " +
                                           expected),
                std::string::npos)
          << e.what();
    }
  }
  nlohmann::json unreached = variant;  // no episode reached the goal: a dash, not an error
  unreached["conditions"]["bp_p"]["avg_steps"] = nullptr;
  EXPECT_NE(SummaryTable({{"u", unreached}}).find("| u (`new_data.yaml`) | BP p |"),
            std::string::npos);
}

// Hostile input (2026-12-24): `toy2d train` trained on the PR2 washing data (another layout).
TEST(LoadToy2dDataset, RefusesADatasetOfAnotherLayoutNamingTheManifest) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / "assistopt_toy2d_layout").string();
  std::filesystem::remove_all(dir);
  core::Dataset washing;
  washing.layout = core::Layout::Washing();
  core::Episode e;
  e.x = core::StepMatrix::Zero(2, core::Layout::Washing().dim());
  washing.episodes.push_back(e);
  core::SaveDataset(washing, dir);
  try {
    LoadToy2dDataset(dir);
    ADD_FAILURE() << "a washing dataset was taken for the toy game's";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/manifest.json: the layout is not the toy game's"),
              std::string::npos)
        << e.what();
  }
}

TEST(Toy2dDatasets, ShiftedGamesAreReallyHarder) {
  // The shift reaches the evaluation: a far larger obstacle is touched more often by the same No BP
  // model.
  Toy2dExperimentConfig c = SmokeConfig();
  c.episodes = 40;
  c.table_episodes = 0;
  core::TrainerOptions t = c.training;
  const core::Dataset data = toy2d::Collect(c.game, c.collection, nullptr);
  t.seed = 1;
  const core::AutoregressiveModel model = core::Trainer(t).Train(data).model;
  const Condition no_bp = c.PaperConditions()[0];
  const double standard = Evaluate(model, c, no_bp, c.episodes).metrics.avoid_rate;
  Toy2dExperimentConfig shifted = c;
  shifted.game.obstacle_radius = 24.0;
  const double larger = Evaluate(model, shifted, no_bp, c.episodes).metrics.avoid_rate;
  EXPECT_LT(larger, standard);
}

}  // namespace
}  // namespace assistopt::experiments
