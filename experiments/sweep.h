// The reach/avoid trade-off (issue 7): a sweep runner over any option of the
// toy2d experiment config (objective, solver, game, collection, training).
//
// A sweep file names a base toy2d config, three disjoint seed ranges
// (collection, validation, test), optionally a number of independent datasets,
// the training seeds and a list of methods;
// each method is one of the paper's conditions with fixed overrides ("set")
// and a grid (dotted config key -> list of values) whose cartesian product
// gives its points:
//
//   base: ../paper.yaml
//   seeds:
//     collection: {first: 1, count: 10000}
//     datasets: 5                # optional; dataset k: games from first + k * count
//     validation: {first: 2000000, episodes: 100}
//     test: {first: 1000000, episodes: 200}
//   training_seeds: [1, 2, 3]
//   methods:
//     - name: bp_up
//       condition: bp_up          # no_bp | bp_u | bp_p | bp_up
//       set: {evaluation.solver: nsgd}
//       grid: {evaluation.beta_p: [0.1, 1, 10]}
//
// Every point is evaluated on the validation seeds with one model per training
// seed (pooled); each method's best point on validation (reach-and-avoid, then
// avoid, then reach) is then evaluated on the test seeds. Test results never
// enter the selection. Points that change the data or the model (game,
// collection or training keys) train their own models, cached under
// out/models by a hash of those settings, so evaluation-only points reuse
// them. Every evaluation appends one self-describing JSON line to
// out/records.jsonl; a rerun skips the (point, split) pairs already there.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "experiments/sweep_shard.h"
#include "experiments/toy2d_experiment.h"

namespace assistopt::experiments {

struct SeedRange {
  long long first = 0;
  long long count = 0;  // collection: attempts; validation/test: episodes
  long long end() const { return first + count; }
};

struct SweepMethod {
  std::string name;                                      // unique; e.g. "bp_up_nsgd"
  std::string label;                                     // for tables and the figure; default: name
  std::string condition;                                 // no_bp | bp_u | bp_p | bp_up
  std::vector<std::pair<std::string, std::string>> set;  // fixed overrides (key, YAML value)
  // Grid axes in file order: key -> values (YAML scalars as written).
  std::vector<std::pair<std::string, std::vector<std::string>>> grid;
  // Fewer episodes per model for slow solvers (0: the sweep's); the first seeds
  // of each range, so the seeds stay held out (wider intervals, same seeds).
  long long validation_episodes = 0;
  long long test_episodes = 0;
};

struct SweepConfig {
  std::string file;       // the sweep file (for records)
  std::string base_yaml;  // the base toy2d config text
  std::string base_file;
  SeedRange collection{1, 10000};
  // seeds.datasets: independent datasets per model setting; dataset k collects from
  // collection.first + k * collection.count (collection.datasets of the toy2d config).
  // Every point is pooled over datasets x training seeds.
  int datasets = 1;
  SeedRange validation{2000000, 100};
  SeedRange test{1000000, 200};
  std::vector<long long> training_seeds = {1, 2, 3};
  int jobs = 2;  // points (or trainings) run at once, each on one thread
  std::vector<SweepMethod> methods;
  // Applied to every point after the method's overrides (e.g. by --quick).
  std::vector<std::pair<std::string, std::string>> global_set;

  // Every dataset's games together: [collection.first, collection.first + datasets * count).
  SeedRange collection_seeds() const { return {collection.first, collection.count * datasets}; }

  // Seed ranges disjoint and non-empty, methods named uniquely, conditions known,
  // no grid or set key that moves the seed ranges.
  bool IsValid(std::string* error) const;
};

// Reads a sweep file; the base path is relative to the sweep file. Throws
// std::runtime_error naming the file and key on unknown keys or bad values.
SweepConfig LoadSweepConfig(const std::string& path);
// --quick: tiny data and training, few episodes, at most 3 values per axis.
void MakeQuick(SweepConfig* config);

// One grid point of one method.
struct SweepPoint {
  std::string method;
  int index = 0;                                               // in the method's grid order
  std::vector<std::pair<std::string, std::string>> overrides;  // the grid values of this point
  nlohmann::json resolved;       // the whole toy2d config of this point (canonical)
  Toy2dExperimentConfig config;  // parsed (and validated) from `resolved`
  Condition condition;
  std::string id;         // hash of method, condition and resolved config
  std::string model_key;  // hash of the game, collection and training sections (dataset 0)
  std::vector<std::string> dataset_model_keys;  // the same for each dataset (front() == model_key)
};

// Expands every method's grid (cartesian product, last axis fastest). Each
// point's config is the base with set, global_set and grid overrides applied
// and the seed ranges imposed, parsed by the strict toy2d loader.
std::vector<SweepPoint> ExpandGrid(const SweepConfig& config);

// Per method, the point with the best validation record (reach-and-avoid, then
// avoid, then reach, then fewer steps, then the earlier point). Records of
// other splits and of points not in `points` are ignored. Returns (method,
// point id) in method order; methods without validation records are left out.
std::vector<std::pair<std::string, std::string>> SelectOnValidation(
    const std::vector<SweepPoint>& points, const std::vector<nlohmann::json>& records);

struct SweepOptions {
  std::string out;  // records.jsonl, models/, tradeoff.{md,json,png}
  bool write_report = true;
  long long seed = 1;  // recorded
  // One shard of the plan (sweep_shard.h): its models, then its validation points, into
  // out/records.shard-K-of-N.jsonl; no test evaluations and no report (see MergeSweep).
  ShardSpec shard;
};

// The plan's hash (sweep_shard.h PlanHash) for these points.
std::string SweepPlanHash(const SweepConfig& config, const std::vector<SweepPoint>& points);

// Runs (or resumes) the sweep and writes the report; returns tradeoff.json's content.
// With options.shard not whole: runs that shard and returns a summary (no report).
nlohmann::json RunSweep(const SweepConfig& config, const SweepOptions& options);

// After the shards: merges their records into out/records.jsonl (MergeShardRecords over
// out and `shard_dirs`; models those folders trained are copied into out/models when
// missing), then runs the rest of the plan as RunSweep does (every evaluation no shard
// recorded, the test evaluations of the selected points) and writes the report.
nlohmann::json MergeSweep(const SweepConfig& config, const SweepOptions& options,
                          const std::vector<std::string>& shard_dirs);

// Why a sweep record cannot be used (empty when it can): what the selection and the tables
// read must be there with a value that can be true. split is "validation" or "test", method a
// string, point_index a whole number >= 0, metrics an object with the rates reach_goal,
// avoid_obstacle, reach_and_avoid (each with its _ci95 pair), mean_p_pred and
// grad_p_away.share_away in [0, 1], grad_p_away.mean_cosine in [-1, 1], control_ms_per_step
// finite and >= 0, avg_steps null (no episode reached) or >= 0 with its _ci95 pair, and,
// when present, between_datasets' reach_and_avoid_min / _max in [0, 1]. Hostile input: a
// record without metrics failed later with a bare JSON type error naming no file, and a rate
// of 1e308 printed as "inf%".
std::string SweepRecordProblem(const nlohmann::json& record);

// SweepRecordProblem, and: a record that names a point of `points` carries that point's
// method and index (a forged method was merged and left the tables without a selection), and
// a record of `plan` names one of its points (a forged id was merged as if it were one).
RecordCheck PlanRecordCheck(const std::vector<SweepPoint>& points, const std::string& plan);

// The records in out/records.jsonl (empty when there is none); those `check` refuses are
// skipped and said (ReadRecordLines).
std::vector<nlohmann::json> ReadRecords(const std::string& path, const RecordCheck& check = {});

}  // namespace assistopt::experiments
