#include "experiments/robot_prepare.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "core/atomic_file.h"
#include "core/dataset_io.h"
#include "core/elapsed.h"
#include "core/intervals.h"
#include "core/model.h"
#include "experiments/config_section.h"
#include "experiments/plot_script.h"
#include "experiments/robot_prepare_report.h"
#include "experiments/train_model.h"
#include "robot/washing/assist_metrics.h"

namespace assistopt::experiments {
namespace {

namespace fs = std::filesystem;
namespace washing = robot::washing;
using robot::WashPhase;

washing::EffortTrace TraceOf(const washing::TrialRecord& r) {
  washing::EffortTrace t;
  t.time = r.time;
  t.effort = r.effort;
  t.position = r.position;
  t.command = r.command;
  t.start_position = r.start_position;
  t.sampled_effort = r.sampled_effort;
  return t;
}

std::vector<int> TruthOf(const washing::TrialRecord& r) {
  // Graded trials need their ground truth: a trial.csv without p_true (a valid header for a
  // real robot's trials) failed later as "GradeLabels: ... 0 truth", naming no trial.
  if (r.p_true.empty() && r.length() > 0)
    throw std::runtime_error("trial " + washing::TrialFolder(r.object, r.trial) +
                             " has no p_true column: the labels cannot be graded");
  std::vector<int> p;
  for (double v : r.p_true) p.push_back(v >= 0.5 ? 1 : 0);
  return p;
}

std::vector<double> AsDouble(const std::vector<int>& p) { return {p.begin(), p.end()}; }

bool HeldOut(const washing::TrialRecord& r, const PrepareConfig& c) {
  return r.trial >= c.trials - c.heldout_trials;
}

// ------------------------------------------------------------------ labelling
// A ground-truth step the person's hand barely loaded: its largest force below this and its
// largest moment below kQuietMoment over the whole step (grading only: no torque labeller can
// be asked to see it).
constexpr double kQuietForce = 2.0;   // N
constexpr double kQuietMoment = 0.2;  // N m

// How much of the truth the hand barely touched (trials with the person's wrench only).
struct QuietTruth {
  long long truth_steps = 0, quiet_steps = 0;  // p_true = 1, and of those quiet
  long long missed = 0, missed_quiet = 0;      // the robust labeller's misses, and quiet ones
  washing::LabelScores loaded;                 // graded with the quiet truth steps left out
  // Median of the hand's largest force (N) over the truth steps the labeller missed / found.
  double missed_force_median = 0, found_force_median = 0;
};

// Empty when a graded trial has no recorded wrench (trials before 2026-12-24).
std::optional<QuietTruth> GradeQuietTruth(const std::vector<const washing::TrialRecord*>& trials,
                                          const std::vector<std::vector<int>>& robust) {
  QuietTruth q;
  std::vector<std::vector<int>> predicted, truth;
  std::vector<double> missed_force, found_force;
  for (size_t i = 0; i < trials.size(); ++i) {
    const washing::TrialRecord& r = *trials[i];
    if (r.p_wrench.rows() != r.length()) return std::nullopt;
    predicted.emplace_back();
    truth.emplace_back();
    for (int t = 0; t < r.length(); ++t) {
      const bool y = r.p_true[t] >= 0.5, p = robust[i][t] != 0;
      const bool quiet = y && r.p_wrench(t, 0) < kQuietForce && r.p_wrench(t, 1) < kQuietMoment;
      q.truth_steps += y;
      q.quiet_steps += quiet;
      q.missed += y && !p;
      q.missed_quiet += quiet && !p;
      if (y) (p ? found_force : missed_force).push_back(r.p_wrench(t, 0));
      if (quiet) continue;
      predicted.back().push_back(p);
      truth.back().push_back(y);
    }
  }
  q.loaded = washing::GradeLabels(predicted, truth);
  if (!missed_force.empty()) q.missed_force_median = core::SampleQuantile(missed_force, 0.5);
  if (!found_force.empty()) q.found_force_median = core::SampleQuantile(found_force, 0.5);
  return q;
}

struct Labelling {
  washing::RobustLabellerModel model;
  washing::LabelScores literal, robust, literal_other, robust_other;
  // With a sampled rule: the same labeller on the step samples only (the 2 Hz rule).
  std::optional<washing::LabelScores> step_rate, step_rate_other;
  std::optional<QuietTruth> quiet, quiet_other;          // of the robust labels (GradeQuietTruth)
  std::optional<QuietTruth> quiet_2hz, quiet_2hz_other;  // of the 2 Hz rule's, beside a sampled
  std::vector<std::vector<int>> taught_labels;           // robust labels of every taught trial
};

Labelling LabelPhase(const PrepareConfig& c, robot::WashPhase phase, const robot::Pr2Model& model,
                     const std::vector<washing::TrialRecord>& uncorrected,
                     const std::vector<washing::TrialRecord>& taught,
                     const std::vector<washing::TrialRecord>& other) {
  Labelling l;
  std::vector<washing::EffortTrace> calibration;
  for (const auto& r : uncorrected)
    if (washing::KeepForTraining(r)) calibration.push_back(TraceOf(r));
  washing::RobustLabellerOptions options = c.robust;
  if (phase == robot::WashPhase::kScrub && c.scrub_release_steps >= 0)
    options.release_steps = c.scrub_release_steps;
  if (phase == robot::WashPhase::kScrub && c.scrub_trim_after >= 0)
    options.sample_rule.trim_after = c.scrub_trim_after;
  if (phase == robot::WashPhase::kScrub && c.scrub_pad_before >= 0)
    options.sample_rule.pad_before = c.scrub_pad_before;
  l.model = washing::CalibrateRobustLabeller(calibration, model, options);
  auto grade = [&](const washing::RobustLabellerModel& labeller,
                   const std::vector<washing::TrialRecord>& trials, washing::LabelScores* literal,
                   washing::LabelScores* robust, std::vector<std::vector<int>>* keep,
                   std::optional<QuietTruth>* quiet = nullptr) {
    std::vector<std::vector<int>> lit, rob, truth;
    std::vector<const washing::TrialRecord*> graded;
    for (const auto& r : trials) {
      if (!washing::KeepForTraining(r)) {  // did not run as planned: not labelled, not graded
        continue;
      }
      const washing::EffortTrace t = TraceOf(r);
      lit.push_back(washing::LabelLiteral(t, c.literal));
      rob.push_back(washing::LabelRobust(t, labeller, model).p);
      truth.push_back(TruthOf(r));
      graded.push_back(&r);
    }
    *literal = washing::GradeLabels(lit, truth);
    *robust = washing::GradeLabels(rob, truth);
    if (quiet) *quiet = GradeQuietTruth(graded, rob);
    if (keep) {
      keep->clear();
      for (const auto& r : trials) keep->emplace_back(r.length(), 0);
      for (size_t i = 0, k = 0; i < trials.size(); ++i)
        if (washing::KeepForTraining(trials[i])) (*keep)[i] = rob[k++];
    }
  };
  grade(l.model, taught, &l.literal, &l.robust, &l.taught_labels, &l.quiet);
  if (!other.empty())
    grade(l.model, other, &l.literal_other, &l.robust_other, nullptr, &l.quiet_other);
  if (options.sample_rule.samples > 1) {
    // What the samples add, on the very trials: the 2 Hz rule of the config (its
    // release_steps / scrub_release_steps), calibrated on the same person-off trials.
    washing::RobustLabellerOptions step_rate = options;
    step_rate.sample_rule = {};
    const washing::RobustLabellerModel at_2hz =
        washing::CalibrateRobustLabeller(calibration, model, step_rate);
    washing::LabelScores unused;
    grade(at_2hz, taught, &unused, &l.step_rate.emplace(), nullptr, &l.quiet_2hz);
    if (!other.empty())
      grade(at_2hz, other, &unused, &l.step_rate_other.emplace(), nullptr, &l.quiet_2hz_other);
  }
  return l;
}

nlohmann::json ScoresJson(const washing::LabelScores& s) {
  return {{"steps", s.steps},
          {"tp", s.tp},
          {"fp", s.fp},
          {"fn", s.fn},
          {"precision", s.precision},
          {"recall", s.recall},
          {"f1", s.f1},
          {"f1_ci95", {s.f1_lower, s.f1_upper}},
          {"pushes", s.pushes},
          {"pushes_detected", s.pushes_detected},
          {"push_detection_rate", s.push_detection_rate},
          {"false_alarm_runs", s.false_alarm_runs},
          {"fn_first", s.fn_first},
          {"fn_last", s.fn_last},
          {"fn_inner", s.fn_inner},
          {"fn_single", s.fn_single},
          {"fp_after", s.fp_after},
          {"fp_before", s.fp_before},
          {"fp_apart", s.fp_apart}};
}

// ------------------------------------------------------------------ training
// p_pred[t]: the model's prediction of p_t from x_1..x_{t-1} (p_pred[0] = 0), run step by
// step through the live preprocessor with the predicted p fed back, as the controller does.
std::vector<double> PredictAssistance(const core::AutoregressiveModel& model,
                                      const core::Episode& episode,
                                      const washing::PreprocessConfig& config) {
  washing::LivePreprocessor live(config, model.layout());
  const int p_index = model.layout().p_index();
  std::vector<double> p_pred(episode.x.rows(), 0.0);
  core::LstmState state = model.InitialState(), next = state;
  Eigen::VectorXd x_next;
  for (Eigen::Index t = 0; t + 1 < episode.x.rows(); ++t) {
    Eigen::VectorXd row = episode.x.row(t).transpose();
    row[p_index] = p_pred[t];
    model.Step(state, live.Step(row), &next, &x_next);
    state = next;
    p_pred[t + 1] = x_next[p_index];
  }
  return p_pred;
}

// The level at which the held-out p_pred is scored as an alarm: the washing controller's
// abort (paper: p_pred >= 0.8; `washing.controller.abort_threshold`).
constexpr double kAbortLevel = 0.8;

struct Training {
  std::vector<std::string> model_files;
  nlohmann::json seeds = nlohmann::json::array();
  std::string curves_csv;
};

Training TrainPhase(const PrepareConfig& c, WashPhase phase, const core::Dataset& train,
                    const std::vector<core::Episode>& heldout, const std::string& dir) {
  Training out;
  out.curves_csv = "phase,seed,epoch,train_loss,validation_loss\n";
  fs::create_directories(dir + "/models");
  const core::Dataset prepared = washing::PreprocessDataset(train, c.preprocessing);
  for (unsigned long long seed : c.training_seeds) {
    core::TrainerOptions o = c.training;
    o.seed = seed;
    const auto t0 = std::chrono::steady_clock::now();
    // The preprocessing travels with the model: the controller re-applies it at run time
    // (validated by PrepareConfig::IsValid when the config was loaded).
    const std::string file = dir + "/models/model_seed" + std::to_string(seed) + ".model";
    const core::TrainingResult r = TrainAndSaveModel(
        prepared, o,
        {{"phase", robot::ToString(phase)},
         {washing::kPreprocessMetadataKey, washing::PreprocessConfigToJson(c.preprocessing)}},
        file);
    const double seconds = core::SecondsSince(t0);
    out.model_files.push_back(file);
    for (const core::EpochRecord& e : r.history) {
      out.curves_csv += std::string(robot::ToString(phase)) + "," + std::to_string(seed) + "," +
                        std::to_string(e.epoch) + "," + FormatG(e.train.total) + "," +
                        FormatG(e.validation.total) + "\n";
    }
    // p prediction on held-out trials, as at run time: the live preprocessor, and the p
    // fed with x_t is the model's own prediction of p_t (labels are never fed back).
    std::vector<double> scores;
    std::vector<int> labels;
    washing::Anticipation anticipation;
    washing::Alarms alarms;  // at the washing controller's abort level (paper 0.8)
    const int p_index = r.model.layout().p_index();
    for (const core::Episode& e : heldout) {
      const std::vector<double> p_pred = PredictAssistance(r.model, e, c.preprocessing);
      std::vector<int> p_label(e.x.rows(), 0);
      for (Eigen::Index t = 0; t < e.x.rows(); ++t) p_label[t] = e.x(t, p_index) >= 0.5 ? 1 : 0;
      for (Eigen::Index t = 1; t < e.x.rows(); ++t) {
        scores.push_back(p_pred[t]);
        labels.push_back(p_label[t]);
      }
      const washing::Anticipation a = washing::AnticipatedPushes(p_pred, p_label, 2);
      anticipation.pushes += a.pushes;
      anticipation.anticipated += a.anticipated;
      alarms += washing::ThresholdAlarms(p_pred, p_label, 2, kAbortLevel);
    }
    const double auc = scores.empty() ? std::nan("") : washing::RocAuc(scores, labels);
    out.seeds.push_back({{"seed", seed},
                         {"model", file},
                         {"epochs_run", r.history.size()},
                         {"best_epoch", r.best_epoch},
                         {"best_validation_loss", r.best_validation_loss},
                         {"train_episodes", r.train_episodes},
                         {"validation_episodes", r.validation_episodes},
                         {"seconds", seconds},
                         {"heldout_episodes", heldout.size()},
                         {"heldout_auc", std::isnan(auc) ? nlohmann::json() : nlohmann::json(auc)},
                         {"heldout_pushes", anticipation.pushes},
                         {"heldout_pushes_anticipated_1s", anticipation.anticipated},
                         {"heldout_anticipated_share", anticipation.share()},
                         {"heldout_alarm_level", kAbortLevel},
                         {"heldout_alarm_steps", alarms.steps},
                         {"heldout_alarms", alarms.alarms},
                         {"heldout_alarms_at_push", alarms.at_push},
                         {"heldout_alarms_push_within_1s", alarms.push_within}});
    std::cout << "train " << robot::ToString(phase) << " seed " << seed << ": " << r.history.size()
              << " epochs, best validation loss " << r.best_validation_loss << ", held-out p AUC "
              << auc << ", pushes anticipated " << anticipation.anticipated << "/"
              << anticipation.pushes << ", alarms (p_pred >= " << kAbortLevel << ") "
              << alarms.alarms << "/" << alarms.steps << " steps, " << alarms.push_within
              << " borne out within 1 s, " << seconds << " s\n"
              << std::flush;
  }
  return out;
}

// ------------------------------------------------------------------ data summary
nlohmann::json ObjectRows(WashPhase phase, const std::vector<washing::TrialRecord>& uncorrected,
                          const std::vector<washing::TrialRecord>& taught,
                          const std::vector<std::vector<int>>& labels) {
  std::map<std::string, nlohmann::json> rows;
  auto add = [&](const washing::TrialRecord& r, const char* set) {
    nlohmann::json& o = rows[r.object];
    o["object"] = r.object;
    nlohmann::json& s = o[set];
    if (s.is_null()) s = nlohmann::json::object();
    s["trials"] = s.value("trials", 0) + 1;
    s["failed"] = s.value("failed", 0) + (r.outcome != "ok" ? 1 : 0);
    s["dropped"] = s.value("dropped", 0) + (r.outcome == "dropped" ? 1 : 0);
    for (const char* m : {"splash", "coverage", "dirt_left", "pushes"})
      if (r.metrics.count(m))
        s[std::string("sum_") + m] = s.value(std::string("sum_") + m, 0.0) + r.metrics.at(m);
    for (const auto& [k, v] : r.metrics)
      if (k.rfind("pushes_", 0) == 0) s[k] = s.value(k, 0.0) + v;
    double truth = 0;
    for (double p : r.p_true) truth += p;
    s["p_true_steps"] = s.value("p_true_steps", 0.0) + truth;
    s["steps"] = s.value("steps", 0) + r.length();
  };
  for (const auto& r : uncorrected) add(r, "uncorrected");
  for (size_t i = 0; i < taught.size(); ++i) {
    add(taught[i], "taught");
    double labelled = 0;
    for (int p : labels[i]) labelled += p;
    nlohmann::json& s = rows[taught[i].object]["taught"];
    s["p_labelled_steps"] = s.value("p_labelled_steps", 0.0) + labelled;
    s["kept"] = s.value("kept", 0) + (washing::KeepForTraining(taught[i]) ? 1 : 0);
  }
  nlohmann::json out = nlohmann::json::array();
  for (auto& [name, o] : rows) {
    for (const char* set : {"uncorrected", "taught"}) {
      if (!o.contains(set)) continue;
      nlohmann::json& s = o[set];
      const double n = s["trials"].get<double>();
      s["failure_rate"] = s["failed"].get<double>() / n;
      for (const char* m : {"splash", "coverage", "dirt_left", "pushes"}) {
        const std::string k = std::string("sum_") + m;
        if (s.contains(k)) {
          s[std::string("mean_") + m] = s[k].get<double>() / n;
          s.erase(k);
        }
      }
      s["p_true_share"] = s["p_true_steps"].get<double>() / s["steps"].get<double>();
      if (s.contains("p_labelled_steps"))
        s["p_labelled_share"] = s["p_labelled_steps"].get<double>() / s["steps"].get<double>();
    }
    o["phase"] = robot::ToString(phase);
    out.push_back(o);
  }
  return out;
}

}  // namespace

robot::sim::PersonOptions DefaultOtherPerson() {
  robot::sim::PersonOptions p;
  // Only the scripted test pushes: the hold itself (max_force, stiffness) stays the
  // default person's here; experiments/robot/checks/fresh_data.yaml varies it.
  p.push_force *= 0.6;
  p.splash_threshold *= 1.3;  // tolerates more splash before stepping in
  p.too_light_time *= 1.5;    // reacts later
  p.too_hard_time *= 1.5;
  p.cooldown *= 1.5;
  return p;
}

bool PrepareConfig::IsValid(std::string* error) const {
  std::ostringstream m;
  std::string sub;
  if (phases.empty())
    m << "phases is empty";
  else if (trials < 2 || trials > 999)
    m << "trials = " << trials << " is outside [2, 999]";
  else if (heldout_trials < 1 || heldout_trials >= trials)
    m << "heldout_trials = " << heldout_trials << " must be in [1, trials - 1]";
  else if (other_person_trials < 0 || other_person_trials > 999)
    m << "other_person_trials = " << other_person_trials << " is outside [0, 999]";
  else if (first_seed > (1ull << 53))
    m << "first_seed = " << first_seed << " is above 2^53";
  else if (training_seeds.empty())
    m << "training.seeds is empty";
  else if (!sim.IsValid(&sub))
    m << "sim: " << sub;
  else if (!other_person.IsValid(&sub))
    m << "other_person: " << sub;
  else if (!literal.IsValid(&sub))
    m << "labeller.literal: " << sub;
  else if (!robust.IsValid(&sub))
    m << "labeller.robust: " << sub;
  else if (scrub_release_steps < -1 || scrub_release_steps > 10)
    m << "labeller.robust.scrub_release_steps = " << scrub_release_steps << " is outside [-1, 10]";
  else if (scrub_trim_after < -1 || scrub_trim_after > 1000)
    m << "labeller.robust.scrub_trim_after = " << scrub_trim_after << " is outside [-1, 1000]";
  else if (scrub_pad_before < -1 || scrub_pad_before > 1000)
    m << "labeller.robust.scrub_pad_before = " << scrub_pad_before << " is outside [-1, 1000]";
  else if (robust.sample_rule.samples > 1 && robust.sample_rule.samples != sim.effort_samples)
    m << "labeller.robust.sample_rule.samples = " << robust.sample_rule.samples
      << " needs as many efforts per step, but sim.effort_samples = " << sim.effort_samples;
  else if (!preprocessing.IsValid(&sub))
    m << "preprocessing: " << sub;
  else if (!training.IsValid(&sub))
    m << "training: " << sub;
  else if (training.epochs < 1)  // 0 wrote the random initial weights as the trained model
    m << "training.epochs must be >= 1 (0 trains nothing)";
  else if (!dirt.IsValid(&sub))
    m << "dirt: " << sub;
  else {
    try {
      ResolveObjects(objects);
    } catch (const std::invalid_argument& e) {
      m << "objects: " << e.what();
    }
  }
  if (m.str().empty()) return true;
  if (error) *error = m.str();
  return false;
}

void MakeQuick(PrepareConfig* c) {
  c->objects = "round_plate,rice_bowl,fork";
  c->trials = 3;
  c->heldout_trials = 1;
  c->other_person_trials = 1;
  c->training.epochs = 3;
  c->training_seeds = {1};
  c->dirt.dirty_scenes_per_object = 1;
  c->dirt.clean_scenes_per_object = 1;
  c->dirt.figures = 1;
}

nlohmann::json RunPrepare(const PrepareConfig& c, const std::string& out,
                          const nlohmann::json& run_record) {
  std::string error;
  if (!c.IsValid(&error)) throw std::invalid_argument("robot prepare: " + error);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> objects = ResolveObjects(c.objects);
  const robot::Pr2Model model({.torso_lift = c.sim.torso_lift});
  nlohmann::json data = {{"run", run_record}, {"config", PrepareConfigJson(c)}};
  nlohmann::json labelling = {{"run", run_record}};
  std::string curves;
  for (WashPhase phase : c.phases) {
    const std::string name = robot::ToString(phase);
    const std::string dir = out + "/" + name;
    auto collect = [&](const std::string& sub, bool person, int trials,
                       const SimCollectOptions& sim) {
      washing::CollectOptions o;
      o.phase = phase;
      o.objects = objects;
      o.trials = trials;
      o.first_seed = c.first_seed;
      o.person = person;
      o.effort_samples = sim.effort_samples;
      washing::Collect(MakeSimTrialRunner(sim), o, dir + "/" + sub, &std::cout);
      return washing::LoadTrials(dir + "/" + sub);
    };
    const auto tc = std::chrono::steady_clock::now();
    const auto uncorrected = collect("uncorrected", false, c.trials, c.sim);
    const auto taught = collect("taught", true, c.trials, c.sim);
    std::vector<washing::TrialRecord> other;
    if (c.other_person_trials > 0) {
      SimCollectOptions so = c.sim;
      so.sim.person = c.other_person;
      so.scene_seed_offset += 7777;  // other scenes too, not only another person
      other = [&] {
        washing::CollectOptions o;
        o.phase = phase;
        o.objects = objects;
        o.trials = c.other_person_trials;
        o.first_seed = c.first_seed + 500;
        o.person = true;
        o.effort_samples = so.effort_samples;
        washing::Collect(MakeSimTrialRunner(so), o, dir + "/other_person", &std::cout);
        return washing::LoadTrials(dir + "/other_person");
      }();
    }
    const double collect_seconds = core::SecondsSince(tc);
    const Labelling l = LabelPhase(c, phase, model, uncorrected, taught, other);
    core::WriteFileAtomically(dir + "/labeller.json",
                              washing::RobustLabellerToJson(l.model) + "\n");
    std::cout << "label " << name << ": robust F1 " << l.robust.f1 << " (other person "
              << l.robust_other.f1 << "), literal F1 " << l.literal.f1 << "\n";
    core::Dataset train, all;
    train.layout = all.layout = core::Layout::Washing();
    std::vector<core::Episode> heldout;
    int discarded = 0;
    for (size_t i = 0; i < taught.size(); ++i) {
      if (!washing::KeepForTraining(taught[i])) {
        ++discarded;
        continue;
      }
      core::Episode e = washing::ToEpisode(taught[i], AsDouble(l.taught_labels[i]), c.episode_u);
      all.episodes.push_back(e);
      (HeldOut(taught[i], c) ? heldout : train.episodes).push_back(std::move(e));
    }
    if (train.episodes.empty())
      throw std::runtime_error("robot prepare: " + name + ": no trial left to train on");
    core::SaveDataset(all, dir + "/dataset");
    const Training tr = TrainPhase(c, phase, train, heldout, dir);
    curves += tr.curves_csv.substr(curves.empty() ? 0 : tr.curves_csv.find('\n') + 1);
    core::WriteFileAtomically(dir + "/learning_curves.csv", tr.curves_csv);
    labelling[name] = {{"literal", ScoresJson(l.literal)},
                       {"robust", ScoresJson(l.robust)},
                       {"literal_other_person", ScoresJson(l.literal_other)},
                       {"robust_other_person", ScoresJson(l.robust_other)},
                       {"calibration_trials", l.model.calibration_traces},
                       {"on_threshold_sigma", l.model.on_threshold},
                       {"off_threshold_sigma", l.model.off_threshold}};
    if (l.step_rate) labelling[name]["robust_2hz"] = ScoresJson(*l.step_rate);
    for (const auto& [quiet, key] :
         {std::pair{&l.quiet, "quiet_truth"}, std::pair{&l.quiet_other, "quiet_truth_other_person"},
          std::pair{&l.quiet_2hz, "quiet_truth_2hz"},
          std::pair{&l.quiet_2hz_other, "quiet_truth_2hz_other_person"}})
      if (*quiet)
        labelling[name][key] = {{"force_below_n", kQuietForce},
                                {"moment_below_nm", kQuietMoment},
                                {"truth_steps", (*quiet)->truth_steps},
                                {"quiet_steps", (*quiet)->quiet_steps},
                                {"robust_missed", (*quiet)->missed},
                                {"robust_missed_quiet", (*quiet)->missed_quiet},
                                {"missed_force_median_n", (*quiet)->missed_force_median},
                                {"found_force_median_n", (*quiet)->found_force_median},
                                {"robust_without_quiet", ScoresJson((*quiet)->loaded)}};
    if (l.step_rate_other)
      labelling[name]["robust_2hz_other_person"] = ScoresJson(*l.step_rate_other);
    if (l.model.sample_rule.samples > 1) {  // absent: the 2 Hz rule (every earlier result)
      const washing::SampleRule& r = l.model.sample_rule;
      labelling[name]["sample_rule"] = {{"samples", r.samples},     {"min_run", r.min_run},
                                        {"max_gap", r.max_gap},     {"pad_before", r.pad_before},
                                        {"pad_after", r.pad_after}, {"trim_after", r.trim_after}};
    }
    data[name] = {{"objects", ObjectRows(phase, uncorrected, taught, l.taught_labels)},
                  {"trials_taught", taught.size()},
                  {"trials_discarded", discarded},
                  {"episodes_trained", train.episodes.size()},
                  {"episodes_heldout", heldout.size()},
                  {"models", tr.seeds},
                  {"collect_seconds", collect_seconds}};
  }
  if (!curves.empty()) core::WriteFileAtomically(out + "/learning_curves.csv", curves);
  if (c.evaluate_dirt) {
    const nlohmann::json dirt = EvaluateDirtDetection(c.dirt, out, run_record);
    data["dirt"] = {{"hit_rate", dirt["hit_rate"]},
                    {"invented_on_clean", dirt["invented_on_clean"]}};
  }
  data["wall_seconds"] = core::SecondsSince(t0);
  core::WriteFileAtomically(out + "/labelling.json", labelling.dump(2) + "\n");
  core::WriteFileAtomically(out + "/data.json", data.dump(2) + "\n");
  core::WriteFileAtomically(out + "/labelling.md", LabellingMarkdown(labelling));
  core::WriteFileAtomically(out + "/data.md", DataMarkdown(data));
  DrawPlotScript("learning_curves.py", out);
  return data;
}

}  // namespace assistopt::experiments
