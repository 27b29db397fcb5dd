// Sweeps as N processes (issue 13): the shard split, the lock that keeps two shards from
// training one model, merging records (dedup, refusing another plan), and the end result:
// shards + merge give the same tables as one process.
#include "experiments/sweep_shard.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "core/atomic_file.h"
#include "experiments/sweep.h"
#include "tests/experiments/tiny_sweep.h"

namespace assistopt::experiments {
namespace {

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "assistopt_sweep_shard_test" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

using sweep_testing::TinySweep;

// tradeoff.json without what depends on the clock or the invocation.
nlohmann::json Results(nlohmann::json j) {
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& x) {
    if (x.is_object()) {
      for (const char* k : {"control_ms_per_step", "seconds"}) x.erase(k);
      for (auto& [k, v] : x.items()) strip(v);
    } else if (x.is_array()) {
      for (auto& v : x) strip(v);
    }
  };
  nlohmann::json r = {
      {"methods", j["methods"]}, {"seeds", j["seeds"]}, {"training_seeds", j["training_seeds"]}};
  strip(r);
  return r;
}

TEST(ParseShard, AcceptsKOfNAndNamesTheTextOtherwise) {
  const ShardSpec s = ParseShard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_EQ(s.Name(), "2-of-5");
  EXPECT_TRUE(ParseShard("0/1").whole());
  for (const char* bad : {"5/5", "1", "/3", "2/", "-1/3", "a/3", "1/0", "0/20000", "1/3/4"}) {
    EXPECT_NE(ErrorOf([&] { ParseShard(bad); }).find(std::string("'") + bad + "'"),
              std::string::npos)
        << bad;
  }
}

TEST(ShardSpec, EveryIndexBelongsToExactlyOneShard) {
  for (int n = 1; n <= 6; ++n) {
    for (size_t i = 0; i < 40; ++i) {
      int owners = 0;
      for (int k = 0; k < n; ++k) owners += ShardSpec{k, n}.Owns(i);
      EXPECT_EQ(owners, 1) << i << " of " << n;
    }
  }
}

TEST(FileLock, ExcludesOtherHoldersAndDiesWithItsProcess) {
  const std::string path = TempDir("lock") + "/m.lock";
  // Threads: the critical sections never overlap.
  std::atomic<int> inside{0}, most{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 20; ++i) {
        const FileLock lock(path);
        most = std::max(most.load(), ++inside);
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        --inside;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(most.load(), 1);
  // A process killed while it holds the lock does not leave it held.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const FileLock lock(path);
    ::raise(SIGSTOP);  // hold it until killed
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, WUNTRACED), child);  // stopped: it holds the lock
  ASSERT_TRUE(WIFSTOPPED(status));
  kill(child, SIGKILL);
  waitpid(child, &status, 0);
  const auto t0 = std::chrono::steady_clock::now();
  { const FileLock lock(path); }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
}

TEST(MergeShardRecords, DropsRepeatsSkipsTornLinesAndRefusesAnotherPlan) {
  const std::string dir = TempDir("merge");
  core::WriteFileAtomically(dir + "/records.jsonl", "{\"id\": \"a\", \"split\": \"validation\"}\n");
  core::WriteFileAtomically(dir + "/records.shard-0-of-2.jsonl",
                            "{\"id\": \"a\", \"split\": \"validation\", \"plan\": \"P\"}\n"
                            "{\"id\": \"b\", \"split\": \"validation\", \"plan\": \"P\"}\n");
  core::WriteFileAtomically(
      dir + "/records.shard-1-of-2.jsonl",
      "{\"id\": \"b\", \"split\": \"validation\", \"plan\": \"P\"}\n"
      "{\"id\": \"c\", \"split\": \"validation\", \"plan\": \"P\"}\n{\"id\": \"d\", \"spl");
  int repeats = -1;
  ::testing::internal::CaptureStderr();
  const auto merged = MergeShardRecords(dir, {}, "P", &repeats);
  const std::string said = ::testing::internal::GetCapturedStderr();
  // The torn line is skipped and said (hostile input: merge dropped such lines without a word).
  EXPECT_NE(said.find("records.shard-1-of-2.jsonl:3: not valid JSON"), std::string::npos) << said;
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0]["id"], "a");
  EXPECT_EQ(merged[0].contains("plan"), false);  // the single-process record comes first
  EXPECT_EQ(merged[2]["id"], "c");
  EXPECT_EQ(repeats, 2);
  EXPECT_NE(ErrorOf([&] { MergeShardRecords(dir, {dir + "/nowhere"}, "P"); }).find("nowhere"),
            std::string::npos);
  // A record the caller's check refuses is skipped and said with its file and line.
  const RecordCheck no_b = [](const nlohmann::json& r) {
    return r["id"] == "b" ? std::string("not wanted") : std::string();
  };
  ::testing::internal::CaptureStderr();
  const auto checked = MergeShardRecords(dir, {}, "P", nullptr, no_b);
  const std::string said_checked = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(checked.size(), 2u);
  EXPECT_EQ(checked[1]["id"], "c");
  EXPECT_NE(said_checked.find("records.shard-0-of-2.jsonl:2: record 'b': not wanted"),
            std::string::npos)
      << said_checked;
  // A shard record of another plan names the file and its line.
  core::WriteFileAtomically(dir + "/records.shard-1-of-3.jsonl",
                            "{\"id\": \"e\", \"split\": \"validation\", \"plan\": \"Q\"}\n");
  const std::string e = ErrorOf([&] { MergeShardRecords(dir, {}, "P"); });
  EXPECT_NE(e.find("records.shard-1-of-3.jsonl:1"), std::string::npos) << e;
  EXPECT_NE(e.find("plan 'Q'"), std::string::npos) << e;
}

TEST(SlurmScript, SubmitsAnArrayOfShardsAndAMergeAfterIt) {
  const std::string s =
      SlurmScript("/opt/a b/assistopt", "/w/sweep.yaml", "/shared/out", 4, 2, true, "/w");
  EXPECT_NE(s.find("--array=0-3"), std::string::npos);
  EXPECT_NE(s.find("--shard ${SLURM_ARRAY_TASK_ID}/4"), std::string::npos);
  EXPECT_NE(s.find("--dependency=afterok:${shard_job}"), std::string::npos);
  EXPECT_NE(s.find("sweep merge --config"), std::string::npos);
  EXPECT_NE(s.find("--quick"), std::string::npos);
  EXPECT_NE(s.find("--cpus-per-task=2"), std::string::npos);
  EXPECT_NE(s.find("'\\''/opt/a b/assistopt'\\''"), std::string::npos)
      << "a path with a space stays one word";
  EXPECT_THROW(SlurmScript("a", "b", "c", 0, 1, false, "/"), std::invalid_argument);
}

TEST(SweepShards, ShardsAndMergeGiveTheSingleProcessTablesAndRecoverAKilledShard) {
  const std::string dir = TempDir("e2e");
  const SweepConfig c = TinySweep(dir);
  SweepOptions single;
  single.out = dir + "/single";
  const nlohmann::json one = RunSweep(c, single);

  // Three shards, the first one interrupted after one record and run again.
  SweepOptions o;
  o.out = dir + "/sharded";
  int evaluated = 0;
  for (int k = 0; k < 3; ++k) {
    o.shard = ShardSpec{k, 3};
    const nlohmann::json s = RunSweep(c, o);
    EXPECT_EQ(s["plan"], SweepPlanHash(c, ExpandGrid(c)));
    evaluated += s["validation_evaluated"].get<int>();
  }
  EXPECT_EQ(evaluated, 9);  // every validation point once
  const std::string first = ShardRecordsPath(o.out, ShardSpec{0, 3});
  std::vector<std::string> lines;
  {
    std::ifstream in(first);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_GE(lines.size(), 2u);
  core::WriteFileAtomically(
      first, lines[0] + "\n" + lines[1].substr(0, lines[1].size() / 2));  // killed mid-line
  o.shard = ShardSpec{0, 3};
  EXPECT_EQ(RunSweep(c, o)["validation_evaluated"].get<int>(), static_cast<int>(lines.size()) - 1);

  // No model was trained twice: each has one training record, and the merge trains none.
  std::set<std::string> models;
  for (const auto& e : std::filesystem::directory_iterator(o.out + "/models"))
    if (e.path().extension() == ".model") models.insert(e.path().filename().string());
  EXPECT_EQ(models.size(), 2u);
  o.shard = ShardSpec{};
  const nlohmann::json merged = MergeSweep(c, o, {});
  EXPECT_EQ(merged["run"]["validation_evaluated"].get<int>(), 0);
  EXPECT_EQ(merged["run"]["models_trained"].get<int>(), 0);
  EXPECT_EQ(merged["run"]["test_evaluated"].get<int>(), 3);
  EXPECT_EQ(Results(merged), Results(one));
  EXPECT_EQ(ReadRecords(o.out + "/records.jsonl").size(), 12u);  // nothing lost, nothing twice

  // Shards of another config are refused by the merge.
  core::WriteFileAtomically(
      o.out + "/records.shard-9-of-10.jsonl",
      "{\"id\": \"x\", \"split\": \"validation\", \"plan\": \"0000000000000000\"}\n");
  EXPECT_NE(ErrorOf([&] { MergeSweep(c, o, {}); }).find("records.shard-9-of-10.jsonl:1"),
            std::string::npos);
}

}  // namespace
}  // namespace assistopt::experiments
