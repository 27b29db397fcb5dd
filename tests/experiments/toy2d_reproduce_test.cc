// End-to-end: a small collect -> train -> evaluate run of the path-planning
// experiment, its outputs, its determinism, and config errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "experiments/sweep.h"
#include "experiments/toy2d_experiment.h"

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
  for (const char* f : {"path_planning.md", "path_planning.json", "trajectories.png", "assistance.png",
                        "learning_curve.png", "dataset/manifest.json", "models/model_seed1.model"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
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
  const nlohmann::json b = Reproduce(SmokeConfig(), TempDir("b"), 1, "smoke");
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
      TempDir(std::string("config_") + ::testing::UnitTest::GetInstance()->current_test_info()->name()) +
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

TEST(Toy2dConfig, SolverAndBetasAreCheckedBeforeAnyWork) {  // issue 15 D5
  std::string e = ConfigError("evaluation:\n  solver: adam\n");
  EXPECT_NE(e.find("evaluation.solver"), std::string::npos) << e;
  EXPECT_NE(e.find("adam"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  solver: nsgd\n  solver_options: {epsilonn: 1}\n");
  EXPECT_NE(e.find("epsilonn"), std::string::npos) << e;
  e = ConfigError("evaluation:\n  beta_p: .inf\n");
  EXPECT_NE(e.find("must be finite"), std::string::npos) << e;
}

TEST(Toy2dConfig, ABadValueIsNamed) {
  EXPECT_NE(ConfigError("evaluation:\n  episodes: many\n").find("evaluation.episodes: bad value"), std::string::npos);
  EXPECT_NE(ConfigError("evaluation:\n  start: sideways\n").find("must be 'predicted' or 'previous'"),
            std::string::npos);
  EXPECT_NE(ConfigError("solver_table:\n  solvers: [nsgd, adam]\n").find("unknown solver 'adam'"), std::string::npos);
}

TEST(Toy2dConfig, EvaluationSeedsMustNotOverlapCollection) {
  const std::string e = ConfigError("evaluation:\n  first_seed: 5\n");
  EXPECT_NE(e.find("overlap the collection seeds"), std::string::npos) << e;
}

TEST(Toy2dConfig, ThePaperConfigLoadsAndKeepsThePapersValues) {
  const Toy2dExperimentConfig c = LoadToy2dConfig(std::string(ASSISTOPT_SOURCE_DIR) + "/experiments/toy2d/paper.yaml");
  EXPECT_EQ(c.collection.num_episodes, 150);   // C_dataset^train
  EXPECT_EQ(c.training.batch_size, 4);         // C_batch^train
  EXPECT_EQ(c.game.max_steps, 200);            // C_epoch^test
  EXPECT_EQ(c.budget.max_iterations, 5);       // C_iter^test
  EXPECT_EQ(c.training.hidden, 39);
  EXPECT_EQ(c.training_seeds.size(), 3u);
  EXPECT_GE(c.episodes, 200);
  // The choices the results were produced with (docs/method.md).
  EXPECT_EQ(c.training.epochs, 300);
  EXPECT_EQ(c.training.patience, 60);
  EXPECT_EQ(c.solver_options.at("epsilon"), "4.0");
  EXPECT_EQ(c.collection.initial.exploration_std, 0.0);
}

TEST(ShippedConfigs, TheSweepAndTheFreshSeedCheckLoad) {
  const std::string root = ASSISTOPT_SOURCE_DIR;
  const SweepConfig sweep = LoadSweepConfig(root + "/experiments/toy2d/sweeps/tradeoff.yaml");
  EXPECT_EQ(ExpandGrid(sweep).size(), 132u);
  const Toy2dExperimentConfig fresh = LoadToy2dConfig(root + "/experiments/toy2d/checks/fresh_seeds.yaml");
  EXPECT_EQ(fresh.collection.initial.exploration_std, 40.0);
  EXPECT_EQ(fresh.beta_p, 30.0);
  EXPECT_EQ(fresh.first_eval_seed, 3000000);
}

}  // namespace
}  // namespace assistopt::experiments
