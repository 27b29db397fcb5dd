// `robot summary`: rows set against their own run's No BP row on issue 11's goal.
#include "experiments/robot_summary.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_file.h"
#include "experiments/run_record.h"

namespace assistopt::experiments {
namespace {

nlohmann::json Row(const std::string& phase, const std::string& condition, double share, double lo,
                   double hi, double dropped = 0.0, int successes = 7) {
  return {{"phase", phase},
          {"condition", condition},
          {"solver", "nsgd"},
          {"episodes", 70},
          {"successes", successes},
          {"mean", {{"assistance_share", share}, {"dropped", dropped}, {"aborts", 1.5}}},
          {"ci", {{"assistance_share", {lo, hi}}}}};
}

nlohmann::json AblationRun(std::vector<nlohmann::json> rows) {
  return {{"pooled", rows}, {"episodes", 70 * rows.size()}, {"run", {{"git", "0123456789abc"}}}};
}

// The line of the table whose cells start with `prefix`.
std::string Line(const std::string& table, const std::string& prefix) {
  const size_t at = table.find("| " + prefix);
  if (at == std::string::npos) return "";
  return table.substr(at, table.find('\n', at) - at);
}

TEST(AblationSummaryTable, JudgesEachRowAgainstItsOwnRunsNoBp) {
  const std::string table = AblationSummaryTable({
      {"a", AblationRun({Row("rinse", "no_bp", 0.20, 0.16, 0.24),
                         Row("rinse", "full_bp", 0.08, 0.05, 0.11),          // -60%, disjoint: met
                         Row("rinse", "bp_without_p", 0.14, 0.125, 0.155),   // -30%, disjoint
                         Row("rinse", "bp_without_u", 0.09, 0.02, 0.17),     // -55%, overlapping
                         Row("rinse", "bp_without_s", 0.30, 0.26, 0.34)})},  // +50%, disjoint
      // Another run's No BP is its own: 0.04 is not half of run a's 0.20 here.
      {"b", AblationRun({Row("rinse", "no_bp", 0.05, 0.04, 0.06),
                         Row("rinse", "full_bp", 0.02, 0.015, 0.025, 0.9)})},  // met, but drops 90%
      {"c", AblationRun({Row("scrub", "full_bp", 0.1, 0.05, 0.15)})},
  });
  EXPECT_NE(Line(table, "a | full_bp").find("| -60% | **met** |"), std::string::npos) << table;
  EXPECT_NE(Line(table, "a | bp_without_p").find("| less, < 50% |"), std::string::npos);
  EXPECT_NE(Line(table, "a | bp_without_u").find("| overlap |"), std::string::npos);
  EXPECT_NE(Line(table, "a | bp_without_s").find("| +50% | more |"), std::string::npos);
  EXPECT_NE(Line(table, "b | full_bp").find("| **met** | 90% |"), std::string::npos);
  EXPECT_NE(Line(table, "c | full_bp").find("| no No BP row |"), std::string::npos);
  EXPECT_NE(table.find("Rows against a No BP row: 5; meeting the goal: 2 (1 of them dropping "
                       "under 5% of the dishes); less often with disjoint intervals: 3."),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("The largest reduction among rows dropping under 5% of the dishes: a "
                       "full_bp / nsgd (-60%, disjoint)."),
            std::string::npos);
  EXPECT_NE(table.find("| a | 0123456 |"), std::string::npos);  // the runs, with their commits
  EXPECT_EQ(table.find("## scrub\n\n| run | condition | solver | episodes | success | person's "
                       "share [95%] | vs No BP | goal | drops | aborts |\n|---|---|---|---|---|---|"
                       "---|---|---|---|\n| c | full_bp"),
            table.find("## scrub"));
}

TEST(AblationSummaryTable, AMissingFieldIsAnErrorNamingTheRunAndTheField) {
  nlohmann::json broken = AblationRun({Row("rinse", "no_bp", 0.2, 0.1, 0.3)});
  broken["pooled"][0]["ci"].erase("assistance_share");
  try {
    AblationSummaryTable({{"results/x", broken}});
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("results/x: pooled[0].ci: no field 'assistance_share'"),
              std::string::npos)
        << e.what();
  }
  broken = AblationRun({Row("rinse", "no_bp", 0.2, 0.1, 0.3)});
  broken["pooled"][0]["mean"]["assistance_share"] = "lots";
  EXPECT_THROW(AblationSummaryTable({{"x", broken}}), std::runtime_error);
  EXPECT_THROW(AblationSummaryTable({{"x", nlohmann::json::array()}}), std::runtime_error);
  // The run's own fields (hostile input, 2026-12-24: bare JSON type errors naming no file, and
  // 1e308 episodes shown as -2147483648).
  for (const auto& [edit, why] :
       std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>>{
           {[](nlohmann::json& r) { r["run"]["git"] = 7; }, "x.run: field 'git' is not a string"},
           {[](nlohmann::json& r) { r["run"] = "yes"; }, "x: field 'run' is not an object"},
           {[](nlohmann::json& r) { r["episodes"] = 1e308; }, "'episodes' = 1e+308 is not a count"},
           {[](nlohmann::json& r) { r["episodes"] = "many"; }, "'episodes' is not a number"}}) {
    nlohmann::json run = AblationRun({Row("rinse", "no_bp", 0.2, 0.1, 0.3)});
    edit(run);
    try {
      AblationSummaryTable({{"x", run}});
      ADD_FAILURE() << "accepted: " << why;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
  // Figures no ablation writes (hostile input: -5 successes showed as "-7%").
  for (const auto& [edit, why] :
       std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>>{
           {[](nlohmann::json& r) { r["successes"] = -5; }, "successes is not a whole number"},
           {[](nlohmann::json& r) { r["episodes"] = 1e308; }, "episodes is not a whole number"},
           {[](nlohmann::json& r) { r["phase"] = "bogus"; }, "phase 'bogus'"},
           {[](nlohmann::json& r) { r["mean"]["assistance_share"] = 1.5; },
            "the person's share is not in [0, 1]"},
           {[](nlohmann::json& r) { r["mean"]["dropped"] = -1; }, "mean.dropped"}}) {
    nlohmann::json run = AblationRun({Row("rinse", "no_bp", 0.2, 0.1, 0.3)});
    edit(run["pooled"][0]);
    try {
      AblationSummaryTable({{"x", run}});
      ADD_FAILURE() << "accepted: " << why;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("x: pooled[0]: " + why), std::string::npos) << e.what();
    }
  }
  nlohmann::json twice =
      AblationRun({Row("rinse", "no_bp", 0.2, 0.1, 0.3), Row("rinse", "no_bp", 0.2, 0.1, 0.3)});
  EXPECT_THROW(AblationSummaryTable({{"x", twice}}), std::runtime_error);
  EXPECT_THROW(AblationSummaryTable({{"x", AblationRun({})}}), std::runtime_error);
}

// Hostile input (2026-12-24): `--out` naming one of the summarised files replaced it with
// Markdown; a folder given twice counted its rows twice; a repeated key kept the last value.
TEST(ReadResultsOfFolders, RefusesAFolderTwiceARepeatedKeyAndAnOutputAmongTheInputs) {
  const std::string dir = ::testing::TempDir() + "/results_of_folders";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/a");
  core::WriteFileAtomically(dir + "/a/washing.json", "{\"pooled\": []}");
  EXPECT_EQ(ReadResultsOfFolders({dir + "/a"}, "washing.json").size(), 1u);
  EXPECT_THROW(ReadResultsOfFolders({dir + "/a", dir + "/a/."}, "washing.json"),
               std::runtime_error);
  core::WriteFileAtomically(dir + "/a/washing.json", "{\"pooled\": [], \"pooled\": []}");
  try {
    ReadResultsOfFolders({dir + "/a"}, "washing.json");
    ADD_FAILURE() << "a repeated key was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("key 'pooled' appears twice"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(RefuseOutputAmongInputs(dir + "/a/../a/washing.json", {dir + "/a/washing.json"},
                                       "robot summary"),
               std::invalid_argument);
  EXPECT_THROW(RefuseOutputAmongInputs(dir + "/a/model.model", {dir + "/a"}, "toy2d train"),
               std::invalid_argument);  // inside an input folder
  EXPECT_NO_THROW(
      RefuseOutputAmongInputs(dir + "/summary.md", {dir + "/a/washing.json"}, "robot summary"));
  EXPECT_NO_THROW(RefuseOutputAmongInputs(dir + "/ab/x.model", {dir + "/a"}, "toy2d train"));
}

}  // namespace
}  // namespace assistopt::experiments
