// End-to-end tests of the washing data pipeline on the simulated PR2 (small sizes).
#include "experiments/robot_prepare.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <tuple>
#include <utility>
#include <vector>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "core/model.h"
#include "experiments/robot_ablation.h"
#include "robot/washing/labeller.h"
#include "robot/washing/preprocess.h"
#include "tests/experiments/config_table_check.h"

namespace assistopt::experiments {
namespace {

namespace fs = std::filesystem;
using robot::WashPhase;

SimCollectOptions Short() {
  SimCollectOptions o;
  o.steps = 16;
  return o;
}

TEST(SimTrialRunner, SameSeedGivesTheSameTrialBitForBit) {
  const auto run = MakeSimTrialRunner(Short());
  const auto a = run(WashPhase::kRinse, "round_plate", 0, 7, true);
  const auto b = run(WashPhase::kRinse, "round_plate", 0, 7, true);
  EXPECT_EQ(a.effort, b.effort);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.command, b.command);
  EXPECT_EQ(a.box, b.box);
  EXPECT_EQ(a.p_true, b.p_true);
  const auto c = run(WashPhase::kRinse, "round_plate", 0, 8, true);
  EXPECT_NE(a.position, c.position);  // another seed sways another way
}

TEST(SimTrialRunner, RecordsWhatTheRobotMeasuredAndTheCommandsItSent) {
  const auto r = MakeSimTrialRunner(Short())(WashPhase::kScrub, "rice_bowl", 0, 3, false);
  ASSERT_EQ(r.length(), 16);
  r.Validate();
  EXPECT_EQ(r.p_true.size(), 16u);
  for (double p : r.p_true) EXPECT_EQ(p, 0.0);  // person off: nobody assists
  // The left arm (sponge) is commanded while scrubbing: its targets change.
  EXPECT_GT((r.command.row(10).tail(7) - r.command.row(2).tail(7)).norm(), 1e-3);
  EXPECT_TRUE(r.metrics.count("dirt_left"));
  // The simulator's verdict is kept, reason by reason (it was overwritten before).
  for (const char* why :
       {"fail_splash", "fail_unrinsed", "fail_too_hard", "fail_too_light", "fail_near_drop"})
    EXPECT_TRUE(r.metrics.count(why)) << why;
}

TEST(ResolveObjects, NamesTheSetsAndRefusesUnknownNames) {
  EXPECT_EQ(ResolveObjects("training").size(), 9u);
  EXPECT_EQ(ResolveObjects("test").size(), 7u);
  EXPECT_EQ(ResolveObjects("fork,spoon").size(), 2u);
  try {
    ResolveObjects("fork,teapot");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'teapot'"), std::string::npos) << e.what();
  }
}

TEST(RunPrepare, WritesEveryOutputAndModelsThatCarryTheirPreprocessing) {
  PrepareConfig c;
  c.phases = {WashPhase::kRinse};
  c.objects = "round_plate";
  c.trials = 2;
  c.heldout_trials = 1;
  c.other_person_trials = 1;
  c.sim.steps = 24;  // the labeller's calibration needs >= 2 x its 17 features of steps
  c.training.epochs = 2;
  c.training.hidden = 8;
  c.training_seeds = {1, 2};
  c.dirt.objects = "round_plate";
  c.dirt.dirty_scenes_per_object = 1;
  c.dirt.clean_scenes_per_object = 1;
  c.dirt.figures = 1;
  const std::string out = ::testing::TempDir() + "/robot_prepare_test";
  fs::remove_all(out);
  const nlohmann::json data = RunPrepare(c, out, {{"seed", 1}});
  for (const char* f : {"data.md", "data.json", "labelling.md", "labelling.json", "dirt.md",
                        "dirt.json", "learning_curves.csv", "rinse/labeller.json",
                        "rinse/dataset/manifest.json", "rinse/models/model_seed1.model",
                        "rinse/models/model_seed2.model", "dirt_round_plate.png"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  const core::Dataset ds = core::LoadDataset(out + "/rinse/dataset");
  EXPECT_EQ(ds.episodes.size(), 2u);  // both taught trials (none dropped), labelled
  const core::AutoregressiveModel m = core::LoadModel(out + "/rinse/models/model_seed1.model");
  EXPECT_NO_THROW(robot::washing::RequireMatchingPreprocess(m, c.preprocessing));
  robot::washing::PreprocessConfig other = c.preprocessing;
  other.smoothing_window = 1;
  EXPECT_THROW(robot::washing::RequireMatchingPreprocess(m, other), std::runtime_error);
  EXPECT_EQ(data["rinse"]["episodes_trained"], 1);
  EXPECT_EQ(data["rinse"]["episodes_heldout"], 1);
  // The labelling report says where the errors are, and its counts add up.
  std::ifstream lj(out + "/labelling.json");
  const nlohmann::json robust = nlohmann::json::parse(lj).at("rinse").at("robust");
  EXPECT_EQ(robust.at("fn_first").get<long long>() + robust.at("fn_last").get<long long>() +
                robust.at("fn_inner").get<long long>() + robust.at("fn_single").get<long long>(),
            robust.at("fn").get<long long>());
  EXPECT_EQ(robust.at("fp_after").get<long long>() + robust.at("fp_before").get<long long>() +
                robust.at("fp_apart").get<long long>(),
            robust.at("fp").get<long long>());
  std::ifstream lm(out + "/labelling.md");
  const std::string md((std::istreambuf_iterator<char>(lm)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("Where the labellers' errors are"), std::string::npos);
  EXPECT_NE(md.find("| rinse | robust | other |"), std::string::npos);
  EXPECT_NE(md.find("| rinse | literal | default |"), std::string::npos);
  // Resumable: a second run collects nothing new and gives the same labels.
  const nlohmann::json again = RunPrepare(c, out, {{"seed", 1}});
  EXPECT_EQ(again["rinse"]["objects"], data["rinse"]["objects"]);
}

// Both phases on one dish, two short trials, one tiny model, no dirt report: what the
// labelling tests below need, in seconds (the calibration needs >= 2 x 17 features of steps).
PrepareConfig TinyPrepare(int other_person_trials) {
  PrepareConfig c;
  c.objects = "round_plate";
  c.trials = 2;
  c.heldout_trials = 1;
  c.other_person_trials = other_person_trials;
  c.sim.steps = 24;
  c.training.epochs = 1;
  c.training.hidden = 4;
  c.training_seeds = {1};
  c.evaluate_dirt = false;
  return c;
}

TEST(RunPrepare, TheScrubLabellerTakesItsOwnReleaseSteps) {
  PrepareConfig c = TinyPrepare(0);
  c.robust.release_steps = 1;
  c.scrub_release_steps = 0;
  const std::string out = ::testing::TempDir() + "/robot_prepare_release_test";
  fs::remove_all(out);
  RunPrepare(c, out, {{"seed", 1}});
  auto release = [&](const std::string& phase) {
    std::ifstream in(out + "/" + phase + "/labeller.json");
    return nlohmann::json::parse(in).at("release_steps").get<int>();
  };
  EXPECT_EQ(release("rinse"), 1);
  EXPECT_EQ(release("scrub"), 0);
}

TEST(RunPrepare, TheSampledLabellerKeepsItsSamplesAndIsGradedBesideThe2HzRule) {
  PrepareConfig c = TinyPrepare(1);
  c.sim.effort_samples = 5;
  c.robust.sample_rule = {
      .samples = 5, .min_run = 2, .max_gap = 1, .pad_before = 1, .pad_after = 1, .trim_after = 0};
  c.scrub_pad_before = 2;
  c.scrub_trim_after = 3;
  // The labeller needs the samples the collection keeps.
  PrepareConfig short_of_samples = c;
  short_of_samples.sim.effort_samples = 1;
  std::string error;
  EXPECT_FALSE(short_of_samples.IsValid(&error));
  EXPECT_NE(error.find("sample_rule.samples = 5 needs as many efforts per step"), std::string::npos)
      << error;
  const std::string out = ::testing::TempDir() + "/robot_prepare_sampled_test";
  fs::remove_all(out);
  RunPrepare(c, out, {{"seed", 1}});
  EXPECT_TRUE(fs::exists(out + "/scrub/taught/round_plate_t000/effort_samples.csv"));
  EXPECT_TRUE(fs::exists(out + "/rinse/other_person/round_plate_t000/effort_samples.csv"));
  auto labeller = [&](const std::string& phase) {
    return robot::washing::RobustLabellerFromJson(
        core::ReadFile(out + "/" + phase + "/labeller.json"));
  };
  EXPECT_EQ(labeller("rinse").sample_rule.samples, 5);
  EXPECT_EQ(labeller("rinse").sample_rule.pad_before, 1);
  EXPECT_EQ(labeller("rinse").sample_rule.trim_after, 0);
  EXPECT_EQ(labeller("scrub").sample_rule.pad_before, 2);  // the scrub's own
  EXPECT_EQ(labeller("scrub").sample_rule.trim_after, 3);
  const nlohmann::json l = nlohmann::json::parse(core::ReadFile(out + "/labelling.json"));
  for (const char* phase : {"rinse", "scrub"}) {
    EXPECT_TRUE(l[phase].contains("robust_2hz")) << phase;
    EXPECT_TRUE(l[phase].contains("robust_2hz_other_person")) << phase;
    EXPECT_EQ(l[phase]["sample_rule"]["samples"], 5) << phase;
    EXPECT_EQ(l[phase]["robust_2hz"]["steps"], l[phase]["robust"]["steps"]) << phase;
    // The trials carry the person's wrench, so the report says how much truth was quiet.
    const nlohmann::json& q = l[phase]["quiet_truth"];
    EXPECT_LE(q["quiet_steps"].get<long long>(), q["truth_steps"].get<long long>()) << phase;
    EXPECT_LE(q["robust_missed_quiet"].get<long long>(), q["robust_missed"].get<long long>());
    EXPECT_EQ(q["robust_missed"], l[phase]["robust"]["fn"]) << phase;
    EXPECT_EQ(l[phase]["quiet_truth_2hz"]["robust_missed"], l[phase]["robust_2hz"]["fn"]) << phase;
    EXPECT_EQ(l[phase]["quiet_truth_2hz"]["truth_steps"], q["truth_steps"]) << phase;
  }
  const std::string md = core::ReadFile(out + "/labelling.md");
  EXPECT_NE(md.find("| scrub | robust (2 Hz rule) | default |"), std::string::npos) << md;
  EXPECT_NE(md.find("5 effort samples per step"), std::string::npos) << md;
  EXPECT_NE(md.find("Truth steps the person's hand barely loaded"), std::string::npos) << md;
  // A folder collected with 5 samples per step is not resumed as a 2 Hz collection.
  PrepareConfig plain = c;
  plain.sim.effort_samples = 1;
  plain.robust.sample_rule = {};
  EXPECT_THROW(RunPrepare(plain, out, {{"seed", 1}}), std::runtime_error);
}

// Hostile input (2026-12-24): each of these ran a whole prepare to rc 0.
TEST(LoadPrepareConfig, AbsurdFiniteValuesAreRefused) {
  const std::string path = ::testing::TempDir() + "/prepare_absurd.yaml";
  for (const auto& [yaml, why] : std::vector<std::pair<std::string, std::string>>{
           {"sim:\n  person:\n    stiffness: 1e308\n", "must lie in [0, 1e6]"},
           {"labeller:\n  literal:\n    threshold: 1e308\n", "must lie in (0, 1e6]"},
           {"labeller:\n  robust:\n    max_gap: 2147483647\n", "must lie in [0, 1000]"},
           {"preprocessing:\n  augment_u_std: 1e308\n", "must lie in [0, 10]"}}) {
    std::ofstream(path) << yaml;
    try {
      LoadPrepareConfig(path);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << yaml << e.what();
    }
  }
}

TEST(LoadPrepareConfig, UnknownKeysAndBadValuesAreErrorsNamingFileAndKey) {
  const std::string path = ::testing::TempDir() + "/prepare_bad.yaml";
  std::ofstream(path) << "trials: 10\nlabeller:\n  robust:\n    quantil: 0.9\n";
  try {
    LoadPrepareConfig(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("labeller.robust.quantil"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "preprocessing:\n  live_p: sometimes\n";
  try {
    LoadPrepareConfig(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(
        std::string(e.what()).find("preprocessing.live_p: 'sometimes' is not one of row, zero"),
        std::string::npos)
        << e.what();
  }
  std::ofstream(path) << "labeller:\n  robust:\n    scrub_release_steps: -2\n";
  try {
    LoadPrepareConfig(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scrub_release_steps = -2"), std::string::npos)
        << e.what();
  }
  std::ofstream(path) << "trials: 1\n";
  try {
    LoadPrepareConfig(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trials = 1"), std::string::npos) << e.what();
  }
}

TEST(LoadPrepareConfig, TheShippedPaperConfigLoadsAndRoundTripsThroughJson) {
  const PrepareConfig c = LoadPrepareConfig(ASSISTOPT_SOURCE_DIR "/experiments/robot/paper.yaml");
  EXPECT_EQ(c.trials, 10);
  EXPECT_EQ(c.training.hidden, 39);
  EXPECT_EQ(c.training_seeds.size(), 3u);
  const nlohmann::json j = PrepareConfigJson(c);
  EXPECT_EQ(j["training"]["hidden"], 39);
  EXPECT_EQ(j["phases"], nlohmann::json::array({"rinse", "scrub"}));
  EXPECT_TRUE(j["preprocessing"].contains("smoothing_window"));
  EXPECT_EQ(j["preprocessing"]["live_p"], "row");  // enums by their config spelling
  EXPECT_EQ(j["labeller"]["literal"]["norm"], "l2");
  // The labeller's force channel and settling rule are read and written (the paper config
  // turns both on).
  EXPECT_TRUE(c.robust.force.enabled);
  EXPECT_DOUBLE_EQ(c.robust.settle_error, 0.2);
  EXPECT_EQ(j["labeller"]["robust"]["force"]["enabled"], true);
  EXPECT_EQ(j["labeller"]["robust"]["settle_steps"], 2);
}

// A temporary file of the running test's own: ctest runs the tests of this binary as
// separate processes side by side, and two tests rewriting one shared file read each
// other's config (a perturbed ridge of 7.5e-5 appeared in an unperturbed re-read).
std::string OwnTempFile(const std::string& what) {
  return ::testing::TempDir() + "/" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + what;
}

// The field tables (issue 12 item 2): every key written is read back and listed.
nlohmann::json RereadPrepare(const nlohmann::json& j) {
  const std::string path = OwnTempFile("prepare_reread.yaml");
  std::ofstream(path) << j.dump();  // JSON is YAML
  return PrepareConfigJson(LoadPrepareConfig(path));
}

nlohmann::json RereadAblation(const nlohmann::json& j) {
  const std::string path = OwnTempFile("ablation_reread.yaml");
  std::ofstream(path) << nlohmann::json{{"washing", j}}.dump();
  return AblationConfigJson(LoadAblationConfig(path));
}

TEST(RobotConfig, TheWrittenJsonReadsBackAsTheSameConfig) {
  const std::string paper = ASSISTOPT_SOURCE_DIR "/experiments/robot/paper.yaml";
  const nlohmann::json prepare = PrepareConfigJson(LoadPrepareConfig(paper));
  EXPECT_EQ(RereadPrepare(prepare), prepare);
  const nlohmann::json ablation = AblationConfigJson(LoadAblationConfig(paper));
  EXPECT_EQ(RereadAblation(ablation), ablation);
  config_testing::ExpectListerMatchesWriter(PrepareConfigKeys(), prepare, "");
  config_testing::ExpectListerMatchesWriter(AblationConfigKeys(), ablation, "washing");
}

TEST(RobotConfig, EveryScalarKeyTheWriterWritesIsRead) {
  const std::string paper = ASSISTOPT_SOURCE_DIR "/experiments/robot/paper.yaml";
  const nlohmann::json prepare = PrepareConfigJson(LoadPrepareConfig(paper));
  const config_testing::PerturbResult p =
      config_testing::ExpectEveryScalarKeyIsRead(PrepareConfigKeys(), prepare, "", RereadPrepare);
  const nlohmann::json ablation = AblationConfigJson(LoadAblationConfig(paper));
  const config_testing::PerturbResult a = config_testing::ExpectEveryScalarKeyIsRead(
      AblationConfigKeys(), ablation, "washing", RereadAblation);
  std::string refused;
  for (const std::string& k : p.refused) refused += "\n  " + k;
  for (const std::string& k : a.refused) refused += "\n  washing." + k;
  EXPECT_GE(p.read_back, 60) << refused;
  EXPECT_GE(a.read_back, 25) << refused;
  EXPECT_LE(p.refused.size() + a.refused.size(), 10u) << refused;
}

TEST(RobotConfig, TheKeyReferenceIsCurrent) {
  const std::string path = ASSISTOPT_SOURCE_DIR "/docs/config/robot_keys.md";
  std::string committed;
  ASSERT_NO_THROW(committed = core::ReadFile(path)) << path;
  EXPECT_EQ(committed, RobotKeyReference())
      << path << " is stale: run `assistopt robot keys > docs/config/robot_keys.md`";
}

TEST(LoadPrepareConfig, TheFreshDataChecksLoadAndDifferFromThePaperRange) {
  const PrepareConfig paper =
      LoadPrepareConfig(ASSISTOPT_SOURCE_DIR "/experiments/robot/paper.yaml");
  for (const char* name : {"fresh_data.yaml", "fresh_data_full.yaml"}) {
    const PrepareConfig c =
        LoadPrepareConfig(std::string(ASSISTOPT_SOURCE_DIR "/experiments/robot/checks/") + name);
    // Seeds after every range the paper config uses (its trials and its other person's).
    EXPECT_GT(c.first_seed, paper.first_seed + 500 + paper.other_person_trials) << name;
    EXPECT_NE(c.sim.scene_seed_offset, paper.sim.scene_seed_offset) << name;
    // A third person: the hold itself differs, not only the timings.
    EXPECT_LT(c.other_person.max_force, paper.other_person.max_force) << name;
    EXPECT_LT(c.other_person.stiffness, paper.other_person.stiffness) << name;
    // The labeller is the paper config's.
    EXPECT_EQ(c.robust.force.enabled, paper.robust.force.enabled) << name;
    EXPECT_EQ(c.robust.settle_error, paper.robust.settle_error) << name;
    EXPECT_EQ(c.robust.features.command_lags, paper.robust.features.command_lags) << name;
  }
}

// The sampled labeller's checks differ from the configs they copy only where they say.
TEST(LoadPrepareConfig, TheSampledLabellerChecksAreTheirDatasetsWithSamples) {
  const std::string checks = ASSISTOPT_SOURCE_DIR "/experiments/robot/checks/";
  const PrepareConfig paper =
      LoadPrepareConfig(ASSISTOPT_SOURCE_DIR "/experiments/robot/paper.yaml");
  const PrepareConfig fresh = LoadPrepareConfig(checks + "fresh_data_full.yaml");
  const PrepareConfig wary = LoadPrepareConfig(checks + "wary_data.yaml");
  const PrepareConfig sampled = LoadPrepareConfig(checks + "sampled_labeller.yaml");
  const PrepareConfig sampled_fresh = LoadPrepareConfig(checks + "sampled_labeller_fresh.yaml");
  const PrepareConfig sampled_wary = LoadPrepareConfig(checks + "sampled_labeller_wary.yaml");
  for (const auto& [c, base, name] : {std::tuple{&sampled, &paper, "sampled_labeller"},
                                      std::tuple{&sampled_fresh, &fresh, "sampled_labeller_fresh"},
                                      std::tuple{&sampled_wary, &wary, "sampled_labeller_wary"}}) {
    // The same trials (seeds, scenes, people) and the same 2 Hz rule beside the samples.
    EXPECT_EQ(c->phases, base->phases) << name;
    EXPECT_EQ(c->first_seed, base->first_seed) << name;
    EXPECT_EQ(c->trials, base->trials) << name;
    EXPECT_EQ(c->sim.scene_seed_offset, base->sim.scene_seed_offset) << name;
    EXPECT_EQ(c->sim.sim.person.wary, base->sim.sim.person.wary) << name;
    EXPECT_EQ(c->other_person.max_force, base->other_person.max_force) << name;
    EXPECT_EQ(c->other_person.too_hard_time, base->other_person.too_hard_time) << name;
    EXPECT_EQ(c->robust.release_steps, base->robust.release_steps) << name;
    EXPECT_EQ(c->scrub_release_steps, base->scrub_release_steps) << name;
    EXPECT_GE(c->other_person_trials, base->other_person_trials) << name;
    EXPECT_EQ(c->sim.effort_samples, 10) << name;
    EXPECT_EQ(c->robust.sample_rule.samples, 10) << name;
  }
  EXPECT_GT(sampled.other_person_trials, paper.other_person_trials);
  EXPECT_GT(sampled_fresh.other_person_trials, fresh.other_person_trials);
  EXPECT_EQ(sampled_wary.other_person_trials, wary.other_person_trials);
  // One rule, chosen on the paper data, used unchanged on the others.
  const robot::washing::SampleRule& a = sampled.robust.sample_rule;
  for (const PrepareConfig* c : {&sampled_fresh, &sampled_wary}) {
    const robot::washing::SampleRule& b = c->robust.sample_rule;
    EXPECT_EQ(std::tie(a.min_run, a.max_gap, a.pad_before, a.pad_after, a.trim_after),
              std::tie(b.min_run, b.max_gap, b.pad_before, b.pad_after, b.trim_after));
    EXPECT_EQ(sampled.scrub_pad_before, c->scrub_pad_before);
    EXPECT_EQ(sampled.scrub_trim_after, c->scrub_trim_after);
  }
}

}  // namespace
}  // namespace assistopt::experiments
