// Running one sweep as N independent processes (issue 13): on a SLURM job array, under GNU
// parallel, or in a plain shell loop, with the output folder (records and the model cache)
// on a folder every process sees.
//
//   assistopt sweep --config C --out O --shard K/N     (K = 0..N-1, any order, at once)
//   assistopt sweep merge --config C --out O [DIR...]  (after every shard has ended)
//
// The plan is the sweep's own (ExpandGrid): its model trainings, in order, and its points.
// Shard K of N takes model job i and point i where i % N == K: it first trains its share of
// the models, then evaluates its share of the points on the validation seeds, training (or
// waiting for) any model of another shard's share it needs first; it appends one record per
// evaluation to O/records.shard-K-of-N.jsonl. Test evaluations need every validation record
// (the selection), so they run in `merge`, which also writes the tables, JSON and figures.
//
// Safety under concurrent shards: a model is trained under an exclusive flock(2) on
// O/models/<model>.lock, re-checked once the lock is held, and written atomically; the
// kernel releases the lock when its holder dies (a killed shard leaves no stale lock and
// no partial model). A shard skips every (point, split) already recorded in any records
// file of O, so a resubmitted shard redoes only what its killed run had not written.
// Every shard record carries the plan hash; merge refuses records of another plan.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace assistopt::experiments {

struct ShardSpec {
  int index = 0;  // K
  int count = 1;  // N; 1 = the whole plan in one process
  bool whole() const { return count == 1; }
  bool Owns(size_t i) const { return static_cast<int>(i % static_cast<size_t>(count)) == index; }
  // "K-of-N", used in file names.
  std::string Name() const;
};

// Parses "K/N" (0 <= K < N <= 10000); throws std::invalid_argument naming the text.
ShardSpec ParseShard(const std::string& text);

// FNV-1a (64 bits) of `text` as 16 hex digits: the sweep's point ids, model keys and plan
// hashes.
std::string Fnv1a64Hex(const std::string& text);

// The hash of a plan: its point ids in order, the training seeds and the episode caps
// (everything that decides which evaluations exist and what each one computes).
std::string PlanHash(const std::vector<std::string>& point_ids,
                     const std::vector<long long>& training_seeds,
                     const std::vector<long long>& episode_caps);

// out/records.shard-K-of-N.jsonl.
std::string ShardRecordsPath(const std::string& out, const ShardSpec& shard);
// Every shard records file in `dir`, sorted by name.
std::vector<std::string> ShardRecordFiles(const std::string& dir);

// An exclusive lock on `path` (created when missing), held until destruction; blocks while
// another process or thread holds it. Throws std::runtime_error naming the file.
class FileLock {
 public:
  explicit FileLock(const std::string& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

// What a caller requires of a record beyond the line's shape: empty when `record` is
// usable, else why not (e.g. the sweep's SweepRecordProblem: a metric that is not a rate).
using RecordCheck = std::function<std::string(const nlohmann::json& record)>;

// The records of a records file with their line numbers (1-based), in order. A line that is
// not a record (a JSON object with a string id), or that `check` (when set) finds a problem
// with, is skipped, like a line cut short by a killed process, and reported on stderr as
// "<who>: <file>:<line>: <why>" (hostile input: appended garbage was dropped without a word,
// and a record without metrics failed later with a bare JSON type error naming no file). A
// file that cannot be opened gives no records.
std::vector<std::pair<int, nlohmann::json>> ReadRecordLines(const std::string& path,
                                                            const std::string& who,
                                                            const RecordCheck& check = {});

// The records of `dirs` merged for `plan`: first out/records.jsonl (records of earlier
// single-process runs; kept as they are), then every dir's shard files in name order,
// in line order; a (point id, split) already seen is dropped. A shard record whose plan
// is not `plan` (or that has none) throws std::runtime_error naming the file and line.
// Cut-short lines (a shard killed mid-write) and records `check` refuses are skipped and
// said (ReadRecordLines). `duplicates`, when set, counts the dropped repeats.
std::vector<nlohmann::json> MergeShardRecords(const std::string& out,
                                              const std::vector<std::string>& dirs,
                                              const std::string& plan, int* duplicates = nullptr,
                                              const RecordCheck& check = {});

// The script `--emit-slurm FILE` writes: run with bash, it submits the shards as one
// sbatch job array (array index = shard) and the merge as a job that starts after every
// shard ended well (afterok); extra arguments go to both sbatch calls (e.g. --partition).
std::string SlurmScript(const std::string& binary, const std::string& config,
                        const std::string& out, int shards, int jobs, bool quick,
                        const std::string& workdir);

}  // namespace assistopt::experiments
