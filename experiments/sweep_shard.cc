#include "experiments/sweep_shard.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace assistopt::experiments {
namespace {

// Single quotes for bash (a ' inside becomes '\'').
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string Fnv1a64Hex(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char b[17];
  std::snprintf(b, sizeof(b), "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::string ShardSpec::Name() const {
  return std::to_string(index) + "-of-" + std::to_string(count);
}

ShardSpec ParseShard(const std::string& text) {
  const size_t slash = text.find('/');
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument("--shard '" + text + "': " + why +
                                " (expected K/N with 0 <= K < N)");
  };
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) fail("no K/N");
  const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 5 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(k) || !digits(n)) fail("K and N must be whole numbers");
  ShardSpec s{std::stoi(k), std::stoi(n)};
  if (s.count < 1 || s.count > 10000) fail("N must be in [1, 10000]");
  if (s.index >= s.count) fail("K must be below N");
  return s;
}

std::string PlanHash(const std::vector<std::string>& point_ids,
                     const std::vector<long long>& training_seeds,
                     const std::vector<long long>& episode_caps) {
  std::string text = "points";
  for (const std::string& id : point_ids) text += "|" + id;
  text += "|training_seeds";
  for (long long s : training_seeds) text += "|" + std::to_string(s);
  text += "|caps";
  for (long long c : episode_caps) text += "|" + std::to_string(c);
  return Fnv1a64Hex(text);
}

std::string ShardRecordsPath(const std::string& out, const ShardSpec& shard) {
  return out + "/records.shard-" + shard.Name() + ".jsonl";
}

std::vector<std::string> ShardRecordFiles(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("records.shard-", 0) == 0 && name.size() > 6 &&
        name.compare(name.size() - 6, 6, ".jsonl") == 0) {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

FileLock::FileLock(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(path + ": cannot open the lock file: " + std::strerror(errno));
  while (::flock(fd_, LOCK_EX) != 0) {
    if (errno == EINTR) continue;
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error(path + ": cannot lock: " + why);
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

namespace {

void SayRecordSkipped(const std::string& who, const std::string& path, int line,
                      const std::string& why) {
  std::fprintf(stderr, "%s: %s:%d: %s: skipped (its point runs again)\n", who.c_str(), path.c_str(),
               line, why.c_str());
}

std::string RecordProblemText(const nlohmann::json& record, const std::string& why) {
  return "record '" + record["id"].get<std::string>() + "': " + why;
}

}  // namespace

std::vector<std::pair<int, nlohmann::json>> ReadRecordLines(const std::string& path,
                                                            const std::string& who,
                                                            const RecordCheck& check) {
  std::vector<std::pair<int, nlohmann::json>> records;
  std::ifstream in(path);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    auto skip = [&](const std::string& why) { SayRecordSkipped(who, path, number, why); };
    nlohmann::json r;
    try {
      r = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {
      skip("not valid JSON (a line cut short by an interrupted run?)");
      continue;
    }
    if (!r.is_object()) {
      skip("not a record (not a JSON object)");
    } else if (!r.contains("id") || !r["id"].is_string()) {
      skip("not a record (no string id)");
    } else if (const std::string why = check ? check(r) : std::string(); !why.empty()) {
      skip(RecordProblemText(r, why));
    } else {
      records.emplace_back(number, std::move(r));
    }
  }
  return records;
}

std::vector<nlohmann::json> MergeShardRecords(const std::string& out,
                                              const std::vector<std::string>& dirs,
                                              const std::string& plan, int* duplicates,
                                              const RecordCheck& check) {
  std::vector<nlohmann::json> merged;
  std::set<std::string> seen;
  int dropped = 0;
  auto read = [&](const std::string& file, bool shard) {
    if (!std::ifstream(file)) {
      if (shard) throw std::runtime_error(file + ": cannot read");
      return;
    }
    for (auto& [number, r] : ReadRecordLines(file, "sweep merge")) {
      if (shard && r.value("plan", "") != plan) {
        throw std::runtime_error(file + ":" + std::to_string(number) + ": a record of plan '" +
                                 r.value("plan", "(none)") + "', this sweep's plan is '" + plan +
                                 "' (another config or version of the sweep): not merged");
      }
      // After the plan test: a shard of another plan is refused whatever its records hold.
      if (const std::string why = check ? check(r) : std::string(); !why.empty()) {
        SayRecordSkipped("sweep merge", file, number, RecordProblemText(r, why));
        continue;
      }
      const std::string key = r.value("id", "") + "/" + r.value("split", "");
      if (!seen.insert(key).second) {
        ++dropped;
        continue;
      }
      merged.push_back(std::move(r));
    }
  };
  read(out + "/records.jsonl", false);
  std::vector<std::string> all_dirs = {out};
  for (const std::string& d : dirs)
    if (std::filesystem::weakly_canonical(d) != std::filesystem::weakly_canonical(out))
      all_dirs.push_back(d);
  for (const std::string& d : all_dirs) {
    if (!std::filesystem::is_directory(d))
      throw std::runtime_error(d + ": not a folder of shard records");
    for (const std::string& f : ShardRecordFiles(d)) read(f, true);
  }
  if (duplicates) *duplicates = dropped;
  return merged;
}

std::string SlurmScript(const std::string& binary, const std::string& config,
                        const std::string& out, int shards, int jobs, bool quick,
                        const std::string& workdir) {
  if (shards < 1 || shards > 10000) throw std::invalid_argument("--shards must be in [1, 10000]");
  const std::string common = Quote(binary) + " sweep --config " + Quote(config) + " --out " +
                             Quote(out) + " --jobs " + std::to_string(jobs) +
                             (quick ? " --quick" : "");
  std::ostringstream s;
  s << "#!/usr/bin/env bash\n"
    << "# Written by `assistopt sweep --emit-slurm`: submits the sweep as a SLURM job array of "
    << shards << " shards\n"
    << "# (array index = shard) and a merge job that starts once every shard ended well.\n"
    << "# Usage: bash THIS_FILE [extra sbatch options, e.g. --partition=cpu --time=2:00:00]\n"
    << "# The output folder must be on a file system every node sees (records, model cache).\n"
    << "set -euo pipefail\n"
    << "cd " << Quote(workdir) << "\n"
    << "mkdir -p " << Quote(out) << "\n"
    << "shard_job=$(sbatch --parsable \"$@\" --job-name=assistopt-sweep --array=0-" << shards - 1
    << " --ntasks=1 --cpus-per-task=" << jobs << " --output=" << Quote(out + "/slurm-shard-%a.log")
    << " --wrap="
    << Quote("exec " + common + " --shard ${SLURM_ARRAY_TASK_ID}/" + std::to_string(shards))
    << ")\n"
    << "shard_job=${shard_job%%;*}\n"
    << "merge_job=$(sbatch --parsable \"$@\" --job-name=assistopt-sweep-merge "
       "--dependency=afterok:${shard_job}"
    << " --ntasks=1 --cpus-per-task=" << jobs << " --output=" << Quote(out + "/slurm-merge.log")
    << " --wrap="
    << Quote("exec " + Quote(binary) + " sweep merge --config " + Quote(config) + " --out " +
             Quote(out) + " --jobs " + std::to_string(jobs) + (quick ? " --quick" : ""))
    << ")\n"
    << "merge_job=${merge_job%%;*}\n"
    << "echo \"shards: job ${shard_job} (array 0-" << shards - 1
    << "), merge: job ${merge_job}\"\n";
  return s.str();
}

}  // namespace assistopt::experiments
