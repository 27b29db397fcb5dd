// The sweep runner (issue 7): grid expansion, seed ranges, resumability,
// self-describing records, selection on validation seeds only.
#include "experiments/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "core/atomic_file.h"
#include "experiments/plot_script.h"
#include "tests/experiments/tiny_sweep.h"

namespace assistopt::experiments {
namespace {

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "assistopt_sweep_test" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  core::WriteFileAtomically(dir + "/" + name, text);
  return dir + "/" + name;
}

using sweep_testing::kTinyBase;
using sweep_testing::kTinySweep;
using sweep_testing::TinySweep;

TEST(Sweep, ExpandsTheCartesianProductOfEachMethodsGrid) {
  const std::vector<SweepPoint> points = ExpandGrid(TinySweep(TempDir("expand")));
  ASSERT_EQ(points.size(), 1u + 6u + 2u);
  EXPECT_EQ(points[0].method, "no_bp");
  EXPECT_EQ(points[0].condition.solver, "none");  // No BP is the solver that does not optimise
  // Last axis fastest, values applied to the parsed config.
  EXPECT_EQ(points[1].overrides[0],
            (std::pair<std::string, std::string>{"evaluation.beta_p", "0.1"}));
  EXPECT_EQ(points[2].overrides[1].second, "4.0");
  EXPECT_DOUBLE_EQ(points[4].condition.controller.objective.beta_p, 10.0);
  EXPECT_EQ(points[6].condition.solver_options.at("epsilon"), "8.0");
  // The sweep imposes its seed ranges on every point.
  EXPECT_EQ(points[3].config.collection.first_seed, 1);
  EXPECT_EQ(points[3].config.collection.max_attempts, 1000);
  // Evaluation-only points share one model; a collection key changes it.
  for (int i = 1; i <= 6; ++i) EXPECT_EQ(points[i].model_key, points[0].model_key);
  EXPECT_EQ(points[7].model_key, points[0].model_key);  // exploration_std 0.0 is the base ...
  EXPECT_NE(points[8].model_key, points[0].model_key);  // ... 10.0 is a new dataset
  std::set<std::string> ids;
  for (const auto& p : points) ids.insert(p.id);
  EXPECT_EQ(ids.size(), points.size());
}

TEST(Sweep, RejectsOverlappingSeedRangesAndUnknownKeys) {
  const std::string dir = TempDir("invalid");
  Write(dir, "base.yaml", kTinyBase);
  std::string bad = kTinySweep;
  bad.replace(bad.find("first: 900000"), 13, "first: 500002");
  try {
    LoadSweepConfig(Write(dir, "overlap.yaml", bad));
    FAIL() << "overlap accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(
        std::string(e.what()).find("validation seeds [500000, 500004) overlap the test seeds"),
        std::string::npos)
        << e.what();
  }
  std::string typo = std::string(kTinySweep) +
                     "  - name: t\n    condition: bp_u\n    grid: {evaluation.bta_u: [1]}\n";
  EXPECT_THROW(ExpandGrid(LoadSweepConfig(Write(dir, "typo.yaml", typo))), std::runtime_error);
  std::string seeds = std::string(kTinySweep) +
                      "  - name: s\n    condition: bp_u\n    grid: {evaluation.first_seed: [1]}\n";
  EXPECT_THROW(LoadSweepConfig(Write(dir, "seeds.yaml", seeds)), std::runtime_error);
  // A repeated key, even inside a method of the list, is an error with its line (issue 15 D4).
  std::string twice =
      std::string(kTinySweep) + "  - name: d\n    condition: bp_u\n    condition: bp_p\n";
  try {
    LoadSweepConfig(Write(dir, "twice.yaml", twice));
    FAIL() << "duplicate accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("condition: duplicate key"), std::string::npos)
        << e.what();
  }
}

nlohmann::json Record(const std::string& id, const std::string& split, double ra, int index = 0) {
  return {{"id", id},
          {"split", split},
          {"method", "bp_up"},
          {"point_index", index},
          {"metrics",
           {{"reach_and_avoid", ra},
            {"avoid_obstacle", ra},
            {"reach_goal", 1.0},
            {"avg_steps", 45.0}}}};
}

TEST(Sweep, SelectionUsesValidationRecordsOnly) {
  const std::vector<SweepPoint> points = ExpandGrid(TinySweep(TempDir("select")));
  const std::string a = points[1].id, b = points[2].id;
  // b is far better on test, a on validation: a is chosen.
  const std::vector<nlohmann::json> records = {
      Record(a, "validation", 0.7, 0), Record(b, "validation", 0.6, 1), Record(b, "test", 1.0, 1),
      Record(a, "test", 0.1, 0), Record("gone", "validation", 0.99, 9)};
  const auto selected = SelectOnValidation(points, records);
  ASSERT_EQ(selected.size(), 1u);
  EXPECT_EQ(selected[0], (std::pair<std::string, std::string>{"bp_up", a}));
}

TEST(Sweep, RunsSelectsReportsAndSkipsFinishedPointsOnRerun) {
  const std::string dir = TempDir("run");
  const SweepConfig c = TinySweep(dir);
  SweepOptions o;
  o.out = dir + "/out";
  const nlohmann::json first = RunSweep(c, o);
  EXPECT_EQ(first["run"]["validation_evaluated"].get<int>(), 9);
  EXPECT_EQ(first["run"]["test_evaluated"].get<int>(), 3);
  EXPECT_EQ(first["run"]["models_trained"].get<int>(), 2);
  for (const char* f : {"tradeoff.md", "tradeoff.json", "records.jsonl"}) {
    EXPECT_TRUE(std::filesystem::exists(o.out + "/" + f)) << f;
  }
  if (PlotScriptsCanRun()) {  // plots/tradeoff.py draws them from tradeoff.json
    for (const char* f : {"tradeoff.png", "tradeoff_grid.png"})
      EXPECT_TRUE(std::filesystem::exists(o.out + "/" + f)) << f;
  }
  // Records describe themselves.
  const auto records = ReadRecords(o.out + "/records.jsonl");
  ASSERT_EQ(records.size(), 12u);
  for (const auto& r : records) {
    for (const char* k : {"id", "split", "method", "overrides", "seeds", "models", "metrics", "git",
                          "host", "resolved_config", "training_seeds"}) {
      EXPECT_TRUE(r.contains(k)) << k;
    }
    const long long first_seed = r["seeds"]["first"].get<long long>();
    EXPECT_EQ(first_seed, r["split"] == "test" ? 900000 : 500000);
    EXPECT_EQ(r["metrics"]["episodes"].get<int>(), r["split"] == "test" ? 3 : 4);
    EXPECT_TRUE(r["metrics"].contains("reach_and_avoid"));
    EXPECT_TRUE(r["metrics"]["grad_p_away"].contains("mean_cosine"));
  }
  // The selected point of each method is its best validation point.
  for (const auto& m : first["methods"]) {
    double best = -1;
    for (const auto& p : m["points"])
      best = std::max(best, p["validation"]["reach_and_avoid"].get<double>());
    EXPECT_DOUBLE_EQ(m["selected"]["validation"]["reach_and_avoid"].get<double>(), best);
    EXPECT_TRUE(m["selected"]["test"].is_object());
  }
  // A rerun evaluates nothing, trains nothing, and appends nothing.
  const nlohmann::json second = RunSweep(c, o);
  EXPECT_EQ(second["run"]["validation_evaluated"].get<int>(), 0);
  EXPECT_EQ(second["run"]["validation_skipped"].get<int>(), 9);
  EXPECT_EQ(second["run"]["test_evaluated"].get<int>(), 0);
  EXPECT_EQ(second["run"]["models_trained"].get<int>(), 0);
  EXPECT_EQ(ReadRecords(o.out + "/records.jsonl").size(), 12u);
  // Removing one record reruns exactly that point; a torn last line is ignored.
  std::vector<std::string> lines;
  {
    std::ifstream in(o.out + "/records.jsonl");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  std::string kept;
  for (size_t i = 1; i < lines.size(); ++i) kept += lines[i] + "\n";
  core::WriteFileAtomically(o.out + "/records.jsonl", kept + "{\"id\": \"torn");
  const nlohmann::json third = RunSweep(c, o);
  EXPECT_EQ(
      third["run"]["validation_evaluated"].get<int>() + third["run"]["test_evaluated"].get<int>(),
      1);
  // Hostile input: two cached models swapped were used without a word. Each model file is the
  // model its name says (its metadata: key and training seed), or the run stops naming it.
  std::vector<std::string> cached;
  for (const auto& e : std::filesystem::directory_iterator(o.out + "/models"))
    if (e.path().extension() == ".model") cached.push_back(e.path().string());
  ASSERT_EQ(cached.size(), 2u);
  const std::string a = core::ReadFile(cached[0]), b = core::ReadFile(cached[1]);
  core::WriteFileAtomically(cached[0], b);
  core::WriteFileAtomically(cached[1], a);
  try {
    RunSweep(c, o);
    FAIL() << "swapped models were used";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(": the cached model was trained for key"),
              std::string::npos)
        << e.what();
  }
}

// Hostile input (2026-12-24): garbage appended to records.jsonl was skipped without a word.
// A torn or foreign line is still skipped (an interrupted run leaves one), and said so.
TEST(ReadRecords, SkipsLinesThatAreNotRecordsAndSaysWhich) {
  const std::string dir = TempDir("records_garbage");
  const std::string path = dir + "/records.jsonl";
  core::WriteFileAtomically(
      path,
      "{\"id\": \"a\", \"split\": \"test\", \"metrics\": {}}\n"
      "\xff\xfe garbage\n[1, 2]\n{\"id\": 3}\n{\"id\": \"b\", \"metrics\": {}}\n"
      "{\"id\": \"c\"}\n{\"id\": \"to");
  ::testing::internal::CaptureStderr();
  const std::vector<nlohmann::json> records = ReadRecords(path);
  const std::string said = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[1]["id"], "b");
  EXPECT_EQ(records[2]["id"], "c");
  for (const std::string& line :
       {":2: not valid JSON", ":3: not a record", ":4: not a record", ":7: not valid JSON"})
    EXPECT_NE(said.find(path + line), std::string::npos) << said;
}

// A record as the sweep writes it (the fields the selection and the tables read).
nlohmann::json FullRecord(const std::string& id, const std::string& method, int index) {
  nlohmann::json r = Record(id, "validation", 0.5, index);
  r["method"] = method;
  auto& m = r["metrics"];
  for (const char* k : {"reach_goal_ci95", "avoid_obstacle_ci95", "reach_and_avoid_ci95"})
    m[k] = {0.4, 0.6};
  m["avg_steps_ci95"] = {44.0, 46.0};
  m["mean_p_pred"] = 0.1;
  m["control_ms_per_step"] = 0.05;
  m["grad_p_away"] = {{"mean_cosine", -0.2}, {"share_away", 0.3}};
  m["between_datasets"] = {{"reach_and_avoid_min", 0.4}, {"reach_and_avoid_max", 0.6}};
  return r;
}

// Hostile input (2026-12-24): a record without metrics, or with a string metric, failed in
// the report with a bare JSON type error naming no file; a rate of 1e308 printed "inf%".
TEST(SweepRecordProblem, NamesTheFieldOfARecordTheTablesCannotUse) {
  const nlohmann::json good = FullRecord("a", "bp_up", 0);
  EXPECT_EQ(SweepRecordProblem(good), "");
  nlohmann::json none_reached = good;
  none_reached["metrics"]["avg_steps"] = nullptr;  // no episode reached the goal
  none_reached["metrics"]["avg_steps_ci95"] = {nullptr, nullptr};
  EXPECT_EQ(SweepRecordProblem(none_reached), "");
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& r) { r.erase("metrics"); }, "metrics is not an object"},
      {[](nlohmann::json& r) { r["metrics"]["reach_goal"] = "high"; },
       "metrics.reach_goal = \"high\" is not a number in [0, 1]"},
      {[](nlohmann::json& r) { r["metrics"]["reach_and_avoid"] = 1e308; },
       "metrics.reach_and_avoid = 1e+308 is not a number in [0, 1]"},
      {[](nlohmann::json& r) { r["metrics"]["avoid_obstacle"] = -3; }, "metrics.avoid_obstacle"},
      {[](nlohmann::json& r) {
         r["metrics"]["reach_goal_ci95"] = {0.9, 0.1};
       },
       "metrics.reach_goal_ci95 = [0.9,0.1] is not a [lower, upper] pair"},
      {[](nlohmann::json& r) { r["metrics"].erase("avoid_obstacle_ci95"); },
       "metrics.avoid_obstacle_ci95 is missing"},
      {[](nlohmann::json& r) { r["metrics"]["avg_steps"] = -1; }, "metrics.avg_steps"},
      {[](nlohmann::json& r) { r["metrics"]["grad_p_away"]["mean_cosine"] = 2; },
       "metrics.grad_p_away.mean_cosine"},
      {[](nlohmann::json& r) { r["metrics"]["between_datasets"]["reach_and_avoid_max"] = 7; },
       "metrics.between_datasets.reach_and_avoid_max"},
      {[](nlohmann::json& r) { r["split"] = "train"; }, "split"},
      {[](nlohmann::json& r) { r["point_index"] = 1.5; }, "point_index"},
      {[](nlohmann::json& r) { r["method"] = 3; }, "method is not a string"},
  };
  for (const auto& [mutate, expected] : cases) {
    nlohmann::json r = good;
    mutate(r);
    const std::string why = SweepRecordProblem(r);
    EXPECT_NE(why.find(expected), std::string::npos) << "got: " << why;
  }
}

// Hostile input (2026-12-24): a record whose method is not its point's was merged, and left
// the tables without a selected point; a forged id of this plan was merged as a point.
TEST(PlanRecordCheck, RefusesARecordThatDoesNotMatchItsPointAndSaysWhere) {
  const std::string dir = TempDir("plan_check");
  const std::vector<SweepPoint> points = ExpandGrid(TinySweep(dir));
  const RecordCheck check = PlanRecordCheck(points, "P");
  const SweepPoint& p = points[1];
  EXPECT_EQ(check(FullRecord(p.id, p.method, p.index)), "");
  EXPECT_NE(check(FullRecord(p.id, "no_bp", p.index)).find("method 'no_bp'"), std::string::npos);
  EXPECT_NE(check(FullRecord(p.id, p.method, p.index + 1)).find("point_index"), std::string::npos);
  nlohmann::json forged = FullRecord("0123456789abcdef", p.method, 0);
  EXPECT_EQ(check(forged), "");  // a record of an earlier grid: history, kept
  forged["plan"] = "P";
  EXPECT_NE(check(forged).find("names no point"), std::string::npos);
  // Through the reader: the line is skipped and said, with the file, the line and the field.
  nlohmann::json string_metric = FullRecord(p.id, p.method, p.index);
  string_metric["metrics"]["reach_goal"] = "x";
  const std::string path = Write(dir, "records.jsonl",
                                 FullRecord(p.id, p.method, p.index).dump() + "\n" +
                                     string_metric.dump() + "\n" + forged.dump() + "\n");
  ::testing::internal::CaptureStderr();
  const std::vector<nlohmann::json> kept = ReadRecords(path, check);
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(kept.size(), 1u);
  EXPECT_NE(said.find(path + ":2: record '" + p.id + "': metrics.reach_goal"), std::string::npos)
      << said;
  EXPECT_NE(said.find(path + ":3: record '0123456789abcdef': names no point"), std::string::npos)
      << said;
}

TEST(Sweep, DatasetsAreAnAxisOfIndependentModelsPooledWithTheirSpread) {
  const std::string dir = TempDir("datasets");
  Write(dir, "base.yaml", kTinyBase);
  const std::string text =
      "base: base.yaml\n"
      "seeds:\n  collection: {first: 1, count: 1000}\n  datasets: 2\n"
      "  validation: {first: 500000, episodes: 4}\n  test: {first: 900000, episodes: 3}\n"
      "training_seeds: [1]\njobs: 2\n"
      "methods:\n  - name: bp_up\n    condition: bp_up\n    grid: {evaluation.ensemble: [false, "
      "true]}\n";
  const SweepConfig c = LoadSweepConfig(Write(dir, "sweep.yaml", text));
  EXPECT_EQ(c.datasets, 2);
  const std::vector<SweepPoint> points = ExpandGrid(c);
  ASSERT_EQ(points.size(), 2u);
  // One model key per dataset, the first equal to a one-dataset sweep's (its cached models stay
  // valid).
  ASSERT_EQ(points[0].dataset_model_keys.size(), 2u);
  EXPECT_NE(points[0].dataset_model_keys[0], points[0].dataset_model_keys[1]);
  EXPECT_EQ(points[0].dataset_model_keys,
            points[1].dataset_model_keys);  // ensemble: evaluation only
  const std::vector<SweepPoint> one = ExpandGrid(TinySweep(TempDir("datasets_one")));
  EXPECT_EQ(points[0].dataset_model_keys[0], one[0].model_key);
  EXPECT_EQ(points[0].config.CollectionFor(1).first_seed, 1001);
  // The second dataset's games must not reach the validation seeds.
  std::string overlap = text;
  overlap.replace(overlap.find("first: 500000"), 13, "first: 1500");
  try {
    LoadSweepConfig(Write(dir, "overlap.yaml", overlap));
    FAIL() << "overlap accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("collection seeds [1, 2001) overlap"), std::string::npos)
        << e.what();
  }
  std::string reserved =
      text + "  - name: d\n    condition: bp_u\n    grid: {collection.datasets: [3]}\n";
  EXPECT_THROW(LoadSweepConfig(Write(dir, "reserved.yaml", reserved)), std::runtime_error);

  SweepOptions o;
  o.out = dir + "/out";
  const nlohmann::json run = RunSweep(c, o);
  EXPECT_EQ(run["run"]["models_trained"].get<int>(),
            2);  // 2 datasets x 1 training seed, shared by both points
  for (const auto& r : ReadRecords(o.out + "/records.jsonl")) {
    ASSERT_EQ(r["per_dataset"].size(), 2u);
    const double a = r["per_dataset"][0]["reach_and_avoid"].get<double>();
    const double b = r["per_dataset"][1]["reach_and_avoid"].get<double>();
    const auto& spread = r["metrics"]["between_datasets"];
    EXPECT_DOUBLE_EQ(spread["reach_and_avoid_min"].get<double>(), std::min(a, b));
    EXPECT_DOUBLE_EQ(spread["reach_and_avoid_mean"].get<double>(), 0.5 * (a + b));
    EXPECT_EQ(r["metrics"]["episodes"].get<int>(), 2 * r["seeds"]["episodes"].get<int>());
    EXPECT_EQ(r["models"].size(), 2u);
  }
  EXPECT_NE(core::ReadFile(o.out + "/tradeoff.md").find("datasets min–max"), std::string::npos);
}

}  // namespace
}  // namespace assistopt::experiments
