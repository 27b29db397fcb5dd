// The path-planning experiment of the paper's section 3 on the Box2D game:
// collect demonstrations with the scripted human, train the autoregressive
// model, evaluate No BP / BP u / BP p / BP u and p, and the solver table.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/controller.h"
#include "core/episode.h"
#include "core/model.h"
#include "core/trainer.h"
#include "experiments/config_keys.h"
#include "toy2d/collect.h"
#include "toy2d/evaluate.h"
#include "toy2d/game.h"
#include "toy2d/metrics.h"
#include "toy2d/runner.h"

namespace assistopt::experiments {

// One evaluated method: the controller it runs (which terms are back-propagated, the
// horizon, the hard p constraint, the budget...) and the solver, by registry name.
struct Condition {
  std::string name;  // "no_bp", "bp_u", "bp_p", "bp_up", or a solver-table row
  // optimize false: No BP; objective.beta_u / beta_p 0: that term off; beta_s is 0 in the
  // toy (s_ref is not set, paper 3.2); budget, start and delta window from the config.
  core::ControllerOptions controller;
  std::string solver = "nsgd";
  std::map<std::string, std::string> solver_options;
};

// An evaluation game unlike the demonstrations (issue 14): the model trained on
// the standard game plays this one.
struct GameShift {
  std::string name;        // e.g. "faster_obstacle"
  toy2d::GameConfig game;  // the config's game with the shift's overrides
};

// Which trained snapshot is kept (issue 14): the lowest validation loss (the paper), or
// the best reach-and-avoid of BP u and p (this config's evaluation settings) on a few
// games of their own seed range, scored every `every` epochs.
struct SnapshotSelection {
  std::string on = "loss";         // "loss" | "reach_and_avoid"
  int every = 10;                  // epochs between scores
  int episodes = 30;               // games per score
  long long first_seed = 4000000;  // their seeds: first_seed .. + episodes - 1

  bool by_control() const { return on == "reach_and_avoid"; }
};

struct Toy2dExperimentConfig {
  toy2d::GameConfig game;              // evaluation games (collection uses the same arena)
  toy2d::CollectionConfig collection;  // demonstrations (paper C_dataset = 150)
  // Independent datasets (collection.datasets): dataset k plays the games from
  // collection.first_seed + k * collection.max_attempts, so the datasets never share
  // a game. Every dataset trains one model per training seed; results are pooled
  // over all of them and reported per dataset with the spread between datasets.
  int datasets = 1;
  core::TrainerOptions training;  // the model and Adam
  // training.checkpoints: every trained model also writes its best-so-far weights to
  // <model file>.checkpoint every training.checkpoint_every epochs (to inspect a long
  // training while it runs; the weights trained are the same either way).
  bool checkpoints = false;
  std::vector<long long> training_seeds = {1, 2, 3};
  SnapshotSelection selection;  // training.select_on, select_every, ...
  // Evaluation (paper: C_epoch^test = 200 steps, C_iter^test = 5).
  int episodes = 200;                   // per condition and training seed
  long long first_eval_seed = 1000000;  // disjoint from collection seeds
  std::string solver = "nsgd";          // the four paper conditions use this solver
  std::map<std::string, std::string> solver_options = {{"epsilon", "4.0"}};
  core::Budget budget;  // iterations per control step (paper: 5)
  double beta_u = 1.0;  // weight of L_u in BP u and BP u and p
  double beta_p = 1.0;  // weight of L_p in BP p and BP u and p
  core::StartPoint start = core::StartPoint::kPredicted;
  bool delta_window = true;
  int horizon = 1;            // H of the four conditions (paper: 1)
  bool p_constraint = false;  // hard p_pred <= p_max (constrained solvers; set beta_p = 0 with it)
  double p_max = 0.5;
  // The assistance-landscape diagnostic: steps whose clearance to the obstacle
  // is below this (arena units) count as "near".
  double diagnostic_clearance = 8.0;
  // evaluation.float_pass: the control objective's forward and backward pass in float
  // (core::ControlObjectiveOptions::float_pass; rows with a horizon above 1 stay double).
  // Faster per control step, not bit-identical: the committed tables use double.
  bool float_pass = false;
  // The solver table: BP u and p with each solver at the same budget, plus the
  // formulations the paper does not have.
  std::vector<std::string> table_solvers = {"nsgd",        "nlopt:lbfgs",  "nlopt:mma",
                                            "nlopt:slsqp", "nlopt:bobyqa", "ipopt",
                                            "ceres:lbfgs", "cem"};
  int table_episodes = 100;
  int table_horizon = 5;      // the receding-horizon row
  double table_p_max = 0.5;   // the hard-constraint row (Ipopt)
  int threads = 2;            // evaluation workers (results do not depend on it)
  int figure_seed_index = 0;  // which evaluation episode the figure shows
  // evaluation.ensemble: each dataset's training-seed models act together as one
  // controller (core::Controller's ensemble: the mean objective), instead of one
  // controller per model.
  bool ensemble = false;
  // Evaluation games unlike the demonstrations; No BP and BP u and p are played
  // on each with the same models.
  std::vector<GameShift> shifts;

  // The demonstrations of dataset k (0 <= k < datasets).
  toy2d::CollectionConfig CollectionFor(int k) const;
  // The trainer's options for one training seed, with the snapshot score when
  // selection.on is a control metric (it plays games, so it needs this config).
  core::TrainerOptions TrainingFor(long long training_seed) const;

  bool IsValid(std::string* error) const;
  // The controller every condition starts from: this config's budget, start point and
  // delta window, beta_s = 0, the objective's defaults otherwise.
  core::ControllerOptions ControllerBase() const;
  // The four paper conditions with this config's solver and betas.
  std::vector<Condition> PaperConditions() const;
  // One of them by name; throws std::invalid_argument naming the four.
  Condition PaperCondition(const std::string& name) const;
  std::vector<Condition> SolverConditions() const;
};

// Reads a YAML config. Unknown keys and bad values throw std::runtime_error
// naming the file and the key (e.g. "paper.yaml: training.epochs: ...").
Toy2dExperimentConfig LoadToy2dConfig(const std::string& path);
// The same from YAML text; `name` stands for the file in error messages.
Toy2dExperimentConfig ParseToy2dConfig(const std::string& yaml, const std::string& name);
// The config as JSON with the YAML's keys and nesting (the same field table as the reader,
// experiments/config_binding.h). result_only: without the fields that cannot change a
// result (threads, progress lines, the figure's episode): what the sweep hashes.
nlohmann::json ToJson(const Toy2dExperimentConfig& config, bool result_only = false);
// Every key the YAML may set, with its type, struct default and role.
std::vector<ConfigKey> Toy2dConfigKeys();
// docs/config/toy2d_keys.md: those keys as a Markdown page (`assistopt toy2d keys`).
std::string Toy2dKeyReference();
// --quick: a CI smoke run (tiny data, short training, few episodes).
void MakeQuick(Toy2dExperimentConfig* config);

// The diagnostic and the evaluation live with the game (toy2d/evaluate.h); a condition's
// result is that evaluation with the condition it ran.
using toy2d::ComputeGradientDiagnostic;
using toy2d::GradientDiagnostic;
nlohmann::json ToJson(const GradientDiagnostic& d);

struct ConditionResult : toy2d::EvaluationResult {
  Condition condition;
};

// Plays `config.episodes` evaluation games with the model under `condition`.
ConditionResult Evaluate(const core::AutoregressiveModel& model,
                         const Toy2dExperimentConfig& config, const Condition& condition,
                         int episodes);

// Evaluates on seeds first_seed .. first_seed + episodes - 1 instead of the config's.
ConditionResult Evaluate(const core::AutoregressiveModel& model,
                         const Toy2dExperimentConfig& config, const Condition& condition,
                         int episodes, long long first_seed);

// The same with an ensemble of models acting as one controller (one model: as above).
ConditionResult Evaluate(const std::vector<const core::AutoregressiveModel*>& models,
                         const Toy2dExperimentConfig& config, const Condition& condition,
                         int episodes, long long first_seed);

// The controllers one dataset's models make (config.ensemble): all of them as one
// ensemble, or each alone (in the models' order).
std::vector<std::vector<const core::AutoregressiveModel*>> DatasetControllers(
    const std::vector<const core::AutoregressiveModel*>& models, bool ensemble);

// Pools per-model results (episodes concatenated, per-step averages weighted by episodes).
ConditionResult Pool(const std::vector<ConditionResult>& parts);
// reach/avoid/reach-and-avoid with intervals, steps, p_pred, ms per step, the diagnostic.
nlohmann::json MetricsJson(const ConditionResult& r);

// One table of several reproductions side by side (the literal reading and a variant,
// say): a row per run and condition with reach, avoid, reach-and-avoid (and its range
// over datasets), steps, and the config each came from. `runs` are path_planning.json
// contents with the folder they were read from.
std::string SummaryTable(const std::vector<std::pair<std::string, nlohmann::json>>& runs);

// core::LoadDataset, and the layout must be the toy game's: another one (the PR2 washing data,
// swapped columns) trained a model `toy2d evaluate` then refused (hostile input, 2026-12-24).
// Throws std::runtime_error naming the manifest.
core::Dataset LoadToy2dDataset(const std::string& directory);

// The whole reproduction; writes into `out` and returns the path_planning.json content.
nlohmann::json Reproduce(const Toy2dExperimentConfig& config, const std::string& out,
                         long long seed, const std::string& config_path);

}  // namespace assistopt::experiments
