// `assistopt robot ablation` (and the second half of `robot reproduce`): the paper's
// washing ablation (section 4.3, figures 16-22) on the test dishes with the models that
// `robot prepare` trained. Plan (which episodes), compute (one episode each, in parallel,
// every episode's record written atomically so a run resumes), report (pooled and per
// object, 95% intervals, washing.{md,json}; traces for the figures) are separate steps.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/intervals.h"
#include "experiments/config_keys.h"
#include "experiments/robot_wash.h"
#include "robot/washing/assist_metrics.h"

namespace assistopt::experiments {

struct AblationConfig {
  std::vector<robot::WashPhase> phases{robot::WashPhase::kRinse, robot::WashPhase::kScrub};
  std::string objects = "test";  // the paper's 7 test objects
  int seeds = 10;                // per object (issue 11: >= 10)
  // A range no trial of the data ever used (collection: first_seed 1, 10 trials; dirt
  // evaluation: its own first_seed), so every scene is new to the models.
  unsigned long long first_seed = 5001;
  // Episode k of an object runs with the model of training_seeds[k % size] (each seed's
  // model washes every object; all conditions see the same model for the same episode).
  std::vector<unsigned long long> training_seeds{1, 2, 3};
  std::vector<robot::washing::Condition> conditions{
      robot::washing::Condition::kNoBp, robot::washing::Condition::kBpWithoutP,
      robot::washing::Condition::kBpWithoutU, robot::washing::Condition::kBpWithoutS,
      robot::washing::Condition::kFullBp};
  SolverSpec solver;                     // the conditions' solver (paper: nsgd)
  std::vector<SolverSpec> more_solvers;  // full BP again with each, at the same budget
  SimWashOptions wash;
  int threads = 2;
  bool IsValid(std::string* error) const;
};

// The default: the paper's settings, nlopt:lbfgs and ipopt with p_pred <= 0.5 beside nsgd.
AblationConfig DefaultAblationConfig();
// --quick: one phase's worth of a few episodes per phase (CI and smoke runs).
void MakeQuickAblation(AblationConfig* config);

// Strict YAML: the `washing:` section of the robot config (experiments/robot/paper.yaml);
// unknown keys are errors naming file and key, missing keys keep DefaultAblationConfig().
AblationConfig LoadAblationConfig(const std::string& path);
nlohmann::json AblationConfigJson(const AblationConfig& config);
// Every key the YAML may set, with its type, default and role (docs/config_keys.md).
std::vector<ConfigKey> AblationConfigKeys();

// Every episode of the plan, in a fixed order (phase, object, seed, condition, solver).
std::vector<WashEpisodeSpec> PlanAblation(const AblationConfig& config);

// One solver row with every setting it has (what BindSolver reads and writes).
nlohmann::json SolverSpecJson(const SolverSpec& solver);

// What decides an episode's numbers beyond its key (phase, object, seed, training seed,
// condition, solver label), as 16 hex digits: every washing setting but the plan's (phases,
// objects, seeds, first_seed, training_seeds, conditions, threads) and the other solver rows,
// the episode's own solver with all its settings, and `model_hash`, the hash of the model
// file's bytes. A resumed episode must carry the fingerprint of the run resuming it: before
// (hostile input, 2026-12-24) a record was reused whenever its key matched, so a run with
// other steps, thresholds or `--prepared` models reported the old numbers under the new
// config. Adding an object, a seed, a condition or a solver row keeps the other episodes.
std::string EpisodeFingerprint(const AblationConfig& config, const SolverSpec& solver,
                               const std::string& model_hash);

// Why a saved episode record cannot stand for `spec` (empty when it can): its key, phase,
// object, seed, training seed, condition and solver must be the spec's; success a boolean;
// every metric a finite number >= 0, the shares (SharesMetric, max_p_pred, contact_share,
// success) at most 1; p_steps two equally long lists, p_pred in [0, 1] and person 0/1. The
// fingerprint is checked by the caller (a different one is an error, not a re-run).
std::string SavedEpisodeProblem(const nlohmann::json& record, const WashEpisodeSpec& spec);

// One row of the table: the episodes of one (phase, condition, solver), pooled.
struct AblationCell {
  std::string phase, condition, solver;
  int episodes = 0, successes = 0;
  core::Interval success_ci;  // Wilson 95%
  // metric -> mean and Student t 95% interval over the episodes.
  std::map<std::string, double> mean;
  std::map<std::string, core::Interval> ci;
  // How the model's p_pred foretold the person's help, over the steps of every episode
  // (the records' "p_steps"; present only when every episode of the cell has them, and only
  // in the pool of all objects): per-step AUC with an episode-bootstrap 95% interval, the
  // person's steps the model flagged (p_pred >= 0.5) and the flags the person bore out.
  // Under back-propagation a falling AUC means the optimiser found controls where the model
  // is wrong, not states that need no help.
  bool graded = false;
  robot::washing::PooledAuc auc;
  long long flagged = 0, flagged_with_person = 0;
  double recall() const {
    return auc.positives ? static_cast<double>(flagged_with_person) / auc.positives : 0.0;
  }
  double precision() const {
    return flagged ? static_cast<double>(flagged_with_person) / flagged : 0.0;
  }
};
// Pools episode records (WashEpisodeJson) by (phase, condition, solver); `object` empty:
// all objects (and the p_pred grade), else only that object's episodes.
std::vector<AblationCell> PoolAblation(const std::vector<nlohmann::json>& episodes,
                                       const std::string& object = "");

// Runs the plan with the models in `prepared` (<phase>/models/model_seed<k>.model), writing
// out/episodes/<key>.json (skipped when present: the run resumes), the figure traces and
// frames, washing.md and washing.json; returns washing.json. `progress` gets one line per
// episode (may be null).
nlohmann::json RunAblation(const AblationConfig& config, const std::string& prepared,
                           const std::string& out, const nlohmann::json& run_record,
                           std::ostream* progress);

}  // namespace assistopt::experiments
