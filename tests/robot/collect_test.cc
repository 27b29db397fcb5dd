#include "robot/washing/collect.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/layout.h"
#include "core/random.h"
#include "tests/robot/mutation_util.h"

namespace assistopt::robot::washing {
namespace {

namespace fs = std::filesystem;

TrialRecord Synthetic(const std::string& object, int trial, unsigned long long seed, int T = 6) {
  core::Rng rng(seed);
  TrialRecord r;
  r.object = object;
  r.trial = trial;
  r.seed = seed;
  r.outcome = "ok";
  r.effort.resize(T, kArmJoints);
  r.box.resize(T, kBoxNumbers);
  r.position.resize(T, kArmJoints);
  r.command.resize(T, kArmJoints);
  for (int t = 0; t < T; ++t) {
    r.time.push_back(0.5 * t);
    for (int j = 0; j < kArmJoints; ++j) {
      r.effort(t, j) = rng.Normal(0, 5);
      r.position(t, j) = rng.Uniform(-1, 1);
      r.command(t, j) = r.position(t, j) + rng.Normal(0, 0.01);
    }
    for (int j = 0; j < kBoxNumbers; ++j) r.box(t, j) = rng.Uniform(-1, 1);
    r.p_true.push_back(t % 3 == 0 ? 1.0 : 0.0);
  }
  r.metrics["splash"] = rng.Uniform();
  r.start_position = Eigen::VectorXd::LinSpaced(kArmJoints, -1, 1);
  r.start_effort = Eigen::VectorXd::LinSpaced(kArmJoints, -3, 3);
  r.start_box = Eigen::VectorXd::LinSpaced(kBoxNumbers, 0.1, 1);
  return r;
}

std::string TempDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/collect_test_" + name;
  fs::remove_all(d);
  return d;
}

TEST(TrialRecord, RoundTripsBitForBit) {
  const std::string dir = TempDir("roundtrip");
  TrialRecord r = Synthetic("round_plate", 3, 42);
  r.phase = WashPhase::kScrub;
  r.effort(2, 5) = 1.0 / 3.0;
  SaveTrial(r, dir);
  const TrialRecord back = LoadTrial(dir);
  EXPECT_EQ(back.phase, WashPhase::kScrub);
  EXPECT_EQ(back.object, "round_plate");
  EXPECT_EQ(back.trial, 3);
  EXPECT_EQ(back.seed, 42u);
  EXPECT_EQ(back.effort, r.effort);
  EXPECT_EQ(back.box, r.box);
  EXPECT_EQ(back.position, r.position);
  EXPECT_EQ(back.command, r.command);
  EXPECT_EQ(back.p_true, r.p_true);
  EXPECT_EQ(back.time, r.time);
  EXPECT_EQ(back.metrics, r.metrics);
  EXPECT_EQ(back.start_position, r.start_position);
  EXPECT_EQ(back.start_effort, r.start_effort);
  EXPECT_EQ(back.start_box, r.start_box);
}

// K efforts per step whose last is the step's own (as the recorder keeps them).
void AddSamples(TrialRecord* r, int samples) {
  core::Rng rng(99);
  r->sampled_effort.resize(r->length(), kArmJoints * samples);
  for (int t = 0; t < r->length(); ++t) {
    for (int c = 0; c < kArmJoints * (samples - 1); ++c) r->sampled_effort(t, c) = rng.Normal(0, 5);
    r->sampled_effort.row(t).tail(kArmJoints) = r->effort.row(t);
  }
}

TEST(TrialRecord, EffortSamplesRoundTripInTheirOwnFile) {
  const std::string dir = TempDir("samples");
  TrialRecord r = Synthetic("cup", 2, 7);
  AddSamples(&r, 4);
  r.sampled_effort(1, 3) = 1.0 / 7.0;
  SaveTrial(r, dir);
  ASSERT_TRUE(fs::is_regular_file(dir + "/effort_samples.csv"));
  const TrialRecord back = LoadTrial(dir);
  EXPECT_EQ(back.effort_samples(), 4);
  EXPECT_EQ(back.sampled_effort, r.sampled_effort);
  // A trial without samples writes no such file and reads back with one per step.
  const std::string plain = TempDir("no_samples");
  SaveTrial(Synthetic("cup", 2, 7), plain);
  EXPECT_FALSE(fs::exists(plain + "/effort_samples.csv"));
  EXPECT_EQ(LoadTrial(plain).effort_samples(), 1);
}

TEST(TrialRecord, ThePersonsWrenchRoundTripsBesideTheTruth) {
  const std::string dir = TempDir("wrench");
  TrialRecord r = Synthetic("cup", 1, 5);
  r.p_wrench.resize(r.length(), 2);
  for (int t = 0; t < r.length(); ++t) r.p_wrench.row(t) << 10.0 * r.p_true[t] + t, 0.5 * t;
  SaveTrial(r, dir);
  EXPECT_EQ(LoadTrial(dir).p_wrench, r.p_wrench);
  // Older trials (p_true, no wrench) still load, with none.
  const std::string older = TempDir("no_wrench");
  SaveTrial(Synthetic("cup", 1, 5), older);
  EXPECT_EQ(LoadTrial(older).p_wrench.size(), 0);
  TrialRecord negative = r;
  negative.p_wrench(2, 1) = -1;
  EXPECT_THROW(negative.Validate(), std::invalid_argument);
  TrialRecord without_truth = r;
  without_truth.p_true.clear();
  EXPECT_THROW(without_truth.Validate(), std::invalid_argument);
}

TEST(TrialRecord, BadEffortSamplesAreErrorsNamingTheFile) {
  TrialRecord r = Synthetic("cup", 0, 3);
  AddSamples(&r, 3);
  auto error_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // The last sample must be the step's own effort: samples of another trial are refused.
  TrialRecord other = r;
  other.sampled_effort(2, 2 * kArmJoints + 5) += 0.5;
  EXPECT_NE(error_of([&] { other.Validate(); }).find("not the step's effort"), std::string::npos);
  TrialRecord ragged = r;
  ragged.sampled_effort.conservativeResize(Eigen::NoChange, 20);
  EXPECT_NE(error_of([&] { ragged.Validate(); }).find("sampled_effort has 20 columns"),
            std::string::npos);

  const std::string dir = TempDir("bad_samples");
  SaveTrial(r, dir);
  const std::string path = dir + "/effort_samples.csv";
  std::string text;
  {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  fs::remove(path);  // trial.json says 3 samples: the file must be there
  EXPECT_NE(error_of([&] { LoadTrial(dir); }).find("effort_samples.csv: not a regular file"),
            std::string::npos);
  std::ofstream(path) << text.substr(0, text.rfind('\n', text.size() - 2) + 1);  // a row short
  EXPECT_NE(error_of([&] { LoadTrial(dir); }).find("effort_samples.csv: 5 rows, trial.csv has 6"),
            std::string::npos);
  std::string renamed = text;
  renamed.replace(0, 4, "x1_0");
  std::ofstream(path) << renamed;
  EXPECT_NE(error_of([&] { LoadTrial(dir); }).find("header is not e1_0 .. e3_13"),
            std::string::npos);
  // trial.json's count out of range.
  std::ofstream(path) << text;
  std::string json;
  {
    std::ifstream in(dir + "/trial.json");
    std::stringstream s;
    s << in.rdbuf();
    json = s.str();
  }
  const size_t at = json.find("\"effort_samples\": 3");
  ASSERT_NE(at, std::string::npos) << json;
  std::string big = json;
  big.replace(at, 19, "\"effort_samples\": 99");
  std::ofstream(dir + "/trial.json") << big;
  EXPECT_NE(error_of([&] { LoadTrial(dir); }).find("'effort_samples' = 99 is outside [2, 50]"),
            std::string::npos);
}

TEST(TrialRecord, ACorruptCellIsAnErrorNamingFileLineAndColumn) {
  const std::string dir = TempDir("corrupt");
  SaveTrial(Synthetic("cup", 0, 1), dir);
  std::ifstream in(dir + "/trial.csv");
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  in.close();
  row.replace(row.find(','), 1, ",nan,");  // row now has one cell too many and a nan
  std::ofstream(dir + "/trial.csv") << header << "\n" << row << "\n";
  try {
    LoadTrial(dir);
    FAIL() << "loaded a corrupt trial";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("trial.csv:2:2"), std::string::npos) << m;
    EXPECT_NE(m.find("not a finite number"), std::string::npos) << m;
  }
}

TEST(TrialRecord, TwoThousandMutatedTrialsLoadOrFailCleanly) {  // issue 15: every loader
  const std::string dir = TempDir("mutants"), bad = TempDir("mutant");
  SaveTrial(Synthetic("cup", 0, 1, 4), dir);
  const std::string csv = core::ReadFile(dir + "/trial.csv"),
                    json = core::ReadFile(dir + "/trial.json");
  std::mt19937_64 rng(15);
  int loaded = 0, refused = 0;
  for (int i = 0; i < 2000; ++i) {
    const bool in_csv = i % 2 == 0;
    fs::create_directories(bad);
    core::WriteFileAtomically(bad + "/trial.csv", in_csv ? testing::Mutate(csv, &rng) : csv);
    core::WriteFileAtomically(bad + "/trial.json", in_csv ? json : testing::Mutate(json, &rng));
    try {
      LoadTrial(bad);
      ++loaded;
    } catch (const std::exception& e) {
      ++refused;
      EXPECT_LT(std::string(e.what()).size(), 2000u) << "an unbounded message";
    }
  }
  EXPECT_EQ(loaded + refused, 2000);
  EXPECT_GT(refused, 1000);  // most mutants are broken, and they are caught
}

TEST(TrialRecord, AThousandMutatedEffortSampleFilesLoadOrFailCleanly) {
  const std::string dir = TempDir("sample_mutants");
  TrialRecord r = Synthetic("cup", 0, 1, 4);
  AddSamples(&r, 3);
  SaveTrial(r, dir);
  const std::string samples = core::ReadFile(dir + "/effort_samples.csv");
  std::mt19937_64 rng(16);
  int refused = 0;
  for (int i = 0; i < 1000; ++i) {
    core::WriteFileAtomically(dir + "/effort_samples.csv", testing::Mutate(samples, &rng));
    try {
      const TrialRecord back = LoadTrial(dir);
      EXPECT_EQ(back.sampled_effort.rows(), 4);  // what loads is whole
      EXPECT_EQ(back.sampled_effort.cols(), 3 * kArmJoints);
    } catch (const std::exception& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("effort_samples.csv"), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(refused, 500);
}

TEST(TrialRecord, AMismatchedStepCountIsRejectedNamingTheFile) {
  const std::string dir = TempDir("steps");
  SaveTrial(Synthetic("cup", 0, 1, 5), dir);
  std::ifstream in(dir + "/trial.csv");
  std::string all, line;
  std::getline(in, line);
  all = line + "\n";
  std::getline(in, line);
  all += line + "\n";  // keep only the first row
  in.close();
  std::ofstream(dir + "/trial.csv") << all;
  try {
    LoadTrial(dir);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("1 rows, trial.json says 5"), std::string::npos)
        << e.what();
  }
}

// Hostile input (2026-12-24): each of these loaded, or failed naming no file.
TEST(TrialRecord, BadFieldsTimesMagnitudesAndFolderNamesAreErrorsNamingTheFile) {
  auto error_of = [](const std::string& dir) -> std::string {
    try {
      LoadTrial(dir);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  auto edit_json = [](const std::string& dir, const std::function<void(nlohmann::json&)>& f) {
    std::ifstream in(dir + "/trial.json");
    nlohmann::json j = nlohmann::json::parse(in);
    in.close();
    f(j);
    std::ofstream(dir + "/trial.json") << j.dump();
  };
  const std::string root = TempDir("hostile");
  const std::string dir = root + "/" + TrialFolder("cup", 0);
  auto fresh = [&](TrialRecord r) {
    fs::remove_all(dir);
    SaveTrial(r, dir);
  };
  fresh(Synthetic("cup", 0, 1));
  EXPECT_EQ(error_of(dir), "");
  edit_json(dir, [](nlohmann::json& j) { j.erase("steps"); });
  EXPECT_NE(error_of(dir).find(dir + "/trial.json: "), std::string::npos) << error_of(dir);
  fresh(Synthetic("cup", 0, 1));
  edit_json(dir, [](nlohmann::json& j) { j["seed"] = 1.5; });
  EXPECT_NE(error_of(dir).find("field 'seed' is not a whole number"), std::string::npos);
  fresh(Synthetic("cup", 0, 1));
  edit_json(dir, [](nlohmann::json& j) { j["trial"] = 7; });
  EXPECT_NE(error_of(dir).find("trial 7 in a folder named cup_t000"), std::string::npos)
      << error_of(dir);
  // The CSV edited as a hostile writer would (SaveTrial itself refuses such a record).
  auto edit_cell = [&](int row, int column, const std::string& value) {
    std::ifstream in(dir + "/trial.csv");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    in.close();
    std::vector<std::string> cells;
    std::stringstream ls(lines[row + 1]);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    cells[column] = value;
    std::string joined;
    for (size_t k = 0; k < cells.size(); ++k) joined += (k ? "," : "") + cells[k];
    lines[row + 1] = joined;
    std::ofstream out(dir + "/trial.csv");
    for (const std::string& line : lines) out << line << "\n";
  };
  fresh(Synthetic("cup", 0, 1));
  edit_cell(3, 0, "0");  // time
  EXPECT_NE(error_of(dir).find(dir + ": trial cup: time[3] = 0 does not increase"),
            std::string::npos)
      << error_of(dir);
  fresh(Synthetic("cup", 0, 1));
  edit_cell(2, 5, "1e308");  // effort_4
  EXPECT_NE(error_of(dir).find("effort has a value beyond 1e6"), std::string::npos);
  // Hostile input (2026-12-24): an unknown outcome loaded, and the trial was then neither
  // trained on nor counted as any failure; a repeated key kept its last value silently.
  fresh(Synthetic("cup", 0, 1));
  edit_json(dir, [](nlohmann::json& j) { j["outcome"] = "bogus"; });
  EXPECT_NE(error_of(dir).find(dir + ": trial cup #0: outcome 'bogus' is not one of ok, failed, "
                                     "dropped, faucet_failed, commands_refused, sim_diverged"),
            std::string::npos)
      << error_of(dir);
  fresh(Synthetic("cup", 0, 1));
  {
    std::ifstream in(dir + "/trial.json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    text.insert(text.find('{') + 1, "\"trial\": 0, ");
    std::ofstream(dir + "/trial.json") << text;
  }
  EXPECT_NE(error_of(dir).find(dir + "/trial.json: key 'trial' appears twice in (top level)"),
            std::string::npos)
      << error_of(dir);
  TrialRecord unknown = Synthetic("cup", 0, 1);
  unknown.outcome = "completed";  // a driver's word, not a trial outcome: refused on save
  EXPECT_THROW(SaveTrial(unknown, root + "/other"), std::invalid_argument);
}

TEST(Collect, ResumesWithoutRedoingFinishedTrials) {
  const std::string dir = TempDir("resume");
  CollectOptions o;
  o.objects = {"cup", "fork"};
  o.trials = 3;
  o.first_seed = 10;
  int calls = 0;
  TrialRunner runner = [&](WashPhase, const std::string& object, int trial, unsigned long long seed,
                           bool) {
    ++calls;
    return Synthetic(object, trial, seed);
  };
  const CollectSummary first = Collect(runner, o, dir);
  EXPECT_EQ(first.trials_run, 6);
  EXPECT_EQ(calls, 6);
  fs::remove(dir + "/" + TrialFolder("fork", 1) + "/trial.json");  // as if killed mid-trial
  const CollectSummary second = Collect(runner, o, dir);
  EXPECT_EQ(second.trials_run, 1);
  EXPECT_EQ(second.trials_resumed, 5);
  EXPECT_EQ(calls, 7);
  const std::vector<TrialRecord> all = LoadTrials(dir);
  ASSERT_EQ(all.size(), 6u);
  EXPECT_EQ(all[0].object, "cup");
  EXPECT_EQ(all[5].object, "fork");
  EXPECT_EQ(all[5].seed, TrialSeed(10, 2));
}

TEST(Collect, RefusesAFolderHoldingAnotherCollection) {
  const std::string dir = TempDir("other");
  CollectOptions o;
  o.objects = {"cup"};
  o.trials = 1;
  TrialRunner runner = [&](WashPhase, const std::string& object, int trial, unsigned long long seed,
                           bool) { return Synthetic(object, trial, seed); };
  Collect(runner, o, dir);
  o.person = false;
  EXPECT_THROW(Collect(runner, o, dir), std::runtime_error);
  // Trials of one effort sample per step are another collection than those of ten.
  o.person = true;
  o.effort_samples = 10;
  try {
    Collect(runner, o, dir);
    FAIL() << "resumed trials with another effort sample count";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("1 effort samples per step"), std::string::npos)
        << e.what();
  }
}

TEST(Collect, SameObjectIndexGetsTheSameTrajectorySeedOnEveryObject) {
  EXPECT_EQ(TrialSeed(5, 2), 7u);
  CollectOptions o;
  o.objects = {"a", "b"};
  o.trials = 2;
  std::vector<std::pair<std::string, unsigned long long>> seen;
  TrialRunner runner = [&](WashPhase, const std::string& object, int trial, unsigned long long seed,
                           bool) {
    seen.emplace_back(object, seed);
    return Synthetic(object, trial, seed);
  };
  Collect(runner, o, TempDir("seeds"));
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0].second, seen[2].second);
  EXPECT_EQ(seen[1].second, seen[3].second);
  EXPECT_NE(seen[0].second, seen[1].second);
}

TEST(Collect, BadOptionsAreErrorsNamingThem) {
  CollectOptions o;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("objects"), std::string::npos);
  o.objects = {"cup"};
  o.trials = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("trials = 0"), std::string::npos) << error;
  o.trials = 1;
  o.objects = {"../etc"};
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(ToEpisode, PairsTheStateObservedBeforeEachCommandWithThatCommand) {
  const TrialRecord r = Synthetic("cup", 1, 3, 4);
  const core::Episode e = ToEpisode(r, {0, 1, 1, 0});
  const core::Layout l = core::Layout::Washing();
  ASSERT_EQ(e.x.cols(), l.dim());
  ASSERT_EQ(e.x.rows(), 4);
  // x_t = (state before command t, command t, p_t): row t - 1's state, the start at t = 0.
  EXPECT_EQ(e.x(0, l.s_robot().begin + 3), r.start_effort[3]);
  EXPECT_EQ(e.x(0, l.s_obj().begin + 9), r.start_box[9]);
  EXPECT_EQ(e.x(2, l.s_robot().begin + 3), r.effort(1, 3));
  EXPECT_EQ(e.x(1, l.s_obj().begin + 9), r.box(0, 9));
  EXPECT_EQ(e.x(3, l.u().begin + 13), r.command(3, 13));
  EXPECT_EQ(e.x(0, l.u().begin), r.command(0, 0));
  EXPECT_EQ(e.x(1, l.p_index()), 1.0);
  EXPECT_EQ(e.x(3, l.p_index()), 0.0);
  EXPECT_THROW(ToEpisode(r, {0, 1}), std::invalid_argument);
  EXPECT_THROW(ToEpisode(r, {0, 2, 0, 0}), std::invalid_argument);
  TrialRecord old = r;  // recorded before the start state was
  old.start_effort.resize(0);
  EXPECT_THROW(ToEpisode(old, {0, 1, 1, 0}), std::invalid_argument);
}

TEST(ToEpisode, WithMeasuredUTheAnglesAfterEachCommandAreU) {
  const TrialRecord r = Synthetic("cup", 1, 3, 4);
  ASSERT_NE(r.position(2, 5), r.command(2, 5));  // the synthetic trial tracks imperfectly
  const core::Layout l = core::Layout::Washing();
  const core::Episode c = ToEpisode(r, {0, 1, 1, 0});
  const core::Episode m = ToEpisode(r, {0, 1, 1, 0}, EpisodeU::kMeasured);
  for (int t = 0; t < 4; ++t) {
    for (int j = 0; j < 14; ++j) EXPECT_EQ(m.x(t, l.u().begin + j), r.position(t, j)) << t;
    // s and p are paired as with the command.
    EXPECT_EQ(m.x.row(t).head(l.s_dim()), c.x.row(t).head(l.s_dim())) << t;
    EXPECT_EQ(m.x(t, l.p_index()), c.x(t, l.p_index())) << t;
  }
}

TEST(KeepForTraining, DiscardsDroppedTrials) {
  TrialRecord r = Synthetic("cup", 0, 1);
  EXPECT_TRUE(KeepForTraining(r));
  r.outcome = "failed";
  EXPECT_TRUE(KeepForTraining(r));
  for (const char* bad : {"dropped", "faucet_failed", "commands_refused"}) {
    r.outcome = bad;
    EXPECT_FALSE(KeepForTraining(r)) << bad;
  }
}

}  // namespace
}  // namespace assistopt::robot::washing
