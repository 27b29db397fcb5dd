#include "experiments/robot_prepare_report.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include "experiments/report_format.h"

namespace assistopt::experiments {
namespace {

std::string Num(const nlohmann::json& j, const char* key, int decimals) {
  if (!j.contains(key) || j[key].is_null()) return "–";
  return FixedText(j[key].get<double>(), decimals);
}

std::string Pct(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return "–";
  return FixedText(100.0 * j[key].get<double>(), 0) + "%";
}

// ", 10 effort samples per step (runs >= 4 samples, gaps <= 2 closed, padded 1 before and 1
// after)" for the sampled rule, empty for the 2 Hz one.
std::string SampleRuleText(const nlohmann::json& phase) {
  if (!phase.contains("sample_rule")) return "";
  const nlohmann::json& r = phase["sample_rule"];
  std::ostringstream o;
  o << ", " << r.value("samples", 1)
    << " effort samples per step (runs >= " << r.value("min_run", 0)
    << " samples, gaps <= " << r.value("max_gap", 0) << " closed, trimmed by "
    << r.value("trim_after", 0) << " at the end, padded " << r.value("pad_before", 0)
    << " before and " << r.value("pad_after", 0) << " after)";
  return o.str();
}

std::string RunLine(const nlohmann::json& run) {
  std::ostringstream o;
  o << "git " << run.value("git", std::string("?")) << ", seed " << run.value("seed", 0)
    << ", host " << run.value("host", std::string("?"));
  return o.str();
}

}  // namespace

std::string FormatG(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

// " [0.871, 0.932]": the F1's episode-bootstrap interval, when the run recorded one.
std::string F1Interval(const nlohmann::json& scores) {
  if (!scores.contains("f1_ci95") || !scores["f1_ci95"].is_array() ||
      scores["f1_ci95"].size() != 2 || !scores["f1_ci95"][0].is_number() ||
      !scores["f1_ci95"][1].is_number())
    return "";
  return " [" + FixedText(scores["f1_ci95"][0].get<double>(), 3) + ", " +
         FixedText(scores["f1_ci95"][1].get<double>(), 3) + "]";
}

// The rows of the labelling tables: labelling.json key, labeller, person.
constexpr std::tuple<const char*, const char*, const char*> kLabellerRows[] = {
    {"robust", "robust", "default"},
    {"robust_other_person", "robust", "other"},
    {"robust_2hz", "robust (2 Hz rule)", "default"},
    {"robust_2hz_other_person", "robust (2 Hz rule)", "other"},
    {"literal", "literal", "default"},
    {"literal_other_person", "literal", "other"}};

// The table of truth steps the hand barely loaded, when the trials recorded its wrench.
std::string QuietTruthTable(const nlohmann::json& l) {
  std::ostringstream o;
  bool any = false;
  for (const char* phase : {"rinse", "scrub"})
    for (const auto& [key, who, person] :
         {std::tuple{"quiet_truth", "robust", "default"},
          std::tuple{"quiet_truth_other_person", "robust", "other"},
          std::tuple{"quiet_truth_2hz", "robust (2 Hz rule)", "default"},
          std::tuple{"quiet_truth_2hz_other_person", "robust (2 Hz rule)", "other"}}) {
      if (!l.contains(phase) || !l[phase].contains(key)) continue;
      const nlohmann::json& q = l[phase][key];
      if (!any) {
        o << "\nTruth steps the person's hand barely loaded: its largest force stayed under "
          << Num(q, "force_below_n", 1) << " N and its largest moment under "
          << Num(q, "moment_below_nm", 1)
          << " N m over the whole step (the simulator's log of the person's wrench, grading "
             "only): no torque labeller can see those. Beside it, the labeller's F1 with them "
             "left out of the grading, and the median of the hand's largest force over the "
             "truth steps it missed and over those it found.\n\n"
          << "| phase | labeller | person | truth steps | quiet | misses | quiet | F1 without "
             "the quiet steps | hand force, missed / found (median, N) |\n"
             "|---|---|---|---|---|---|---|---|---|\n";
        any = true;
      }
      const long long truth = q.value("truth_steps", 0LL), quiet = q.value("quiet_steps", 0LL);
      const long long missed = q.value("robust_missed", 0LL),
                      missed_quiet = q.value("robust_missed_quiet", 0LL);
      auto share = [](long long part, long long all) {
        return all > 0 ? " (" + FixedText(100.0 * part / all, 0) + "%)" : std::string();
      };
      const nlohmann::json loaded = q.value("robust_without_quiet", nlohmann::json::object());
      o << "| " << phase << " | " << who << " | " << person << " | " << truth << " | " << quiet
        << share(quiet, truth) << " | " << missed << " | " << missed_quiet
        << share(missed_quiet, missed) << " | " << Num(loaded, "f1", 3) << F1Interval(loaded)
        << " | " << Num(q, "missed_force_median_n", 1) << " / " << Num(q, "found_force_median_n", 1)
        << " |\n";
    }
  return o.str();
}

std::string LabellingMarkdown(const nlohmann::json& l) {
  std::ostringstream o;
  o << "# Labelling p from the torques, graded against the simulator's ground truth\n\n"
    << "Per-step precision / recall / F1 and the share of pushes detected (a push = a run "
       "of ground-truth p = 1; detected when a labelled step overlaps it), over every taught "
       "trial, for the paper's literal torque-change labeller and the robust residual "
       "labeller (calibrated on the uncorrected, person-off trials of the same phase). "
       "\"Other person\": trials of a person configured differently (the config's "
       "other_person: the rules' thresholds and reaction times, and the hold where it is set) "
       "in other scenes, labelled with the same calibration. With effort samples inside the "
       "step (the robust labeller's sample rule), \"robust (2 Hz rule)\" is the same labeller "
       "calibrated and run on the step samples only, on the same trials. F1's 95% interval: "
       "a bootstrap over the trials (each resampled whole), 1000 draws.\n\n"
    << "| phase | labeller | person | steps | precision | recall | F1 | pushes detected |\n"
    << "|---|---|---|---|---|---|---|---|\n";
  for (const char* phase : {"rinse", "scrub"}) {
    if (!l.contains(phase)) continue;
    const nlohmann::json& p = l[phase];
    for (const auto& [key, who, person] : kLabellerRows) {
      if (!l[phase].contains(key)) continue;  // the 2 Hz rows: only beside a sampled rule
      const nlohmann::json& s = p[key];
      o << "| " << phase << " | " << who << " | " << person << " | " << s.value("steps", 0) << " | "
        << Num(s, "precision", 3) << " | " << Num(s, "recall", 3) << " | " << Num(s, "f1", 3)
        << F1Interval(s) << " | " << s.value("pushes_detected", 0) << " / " << s.value("pushes", 0)
        << " |\n";
    }
  }
  o << "\nWhere the labellers' errors are. Missed steps (ground truth 1, labelled 0) by "
       "their place in the push: its first step, its last, one in between, or a whole one-step "
       "push; false steps (labelled 1, ground truth 0): right after a push, right before one, or "
       "apart. The ground truth marks a step when the person held the arm at any time in its "
       "half second, so a hold that began just before the sample, or the end of its release, "
       "shows almost no force there: misses at the edges are the 2 Hz sampling, misses inside "
       "a push are the labeller's.\n\n"
    << "| phase | labeller | person | missed: first | last | inner | one-step push | at an edge "
       "| false: after | before | apart |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const char* phase : {"rinse", "scrub"}) {
    if (!l.contains(phase)) continue;
    for (const auto& [key, who, person] : kLabellerRows) {
      if (!l[phase].contains(key)) continue;  // the 2 Hz rows: only beside a sampled rule
      const nlohmann::json& s = l[phase][key];
      if (!s.contains("fn_first")) continue;  // written before the breakdown existed
      const long long first = s.value("fn_first", 0LL), last = s.value("fn_last", 0LL);
      const long long fn = s.value("fn", 0LL);
      o << "| " << phase << " | " << who << " | " << person << " | " << first << " | " << last
        << " | " << s.value("fn_inner", 0LL) << " | " << s.value("fn_single", 0LL) << " | "
        << (fn > 0 ? FixedText(100.0 * static_cast<double>(first + last) / static_cast<double>(fn),
                               0) +
                         "%"
                   : std::string("-"))
        << " | " << s.value("fp_after", 0LL) << " | " << s.value("fp_before", 0LL) << " | "
        << s.value("fp_apart", 0LL) << " |\n";
    }
  }
  o << QuietTruthTable(l);
  o << "\nThresholds (robust, in noise sigmas): ";
  for (const char* phase : {"rinse", "scrub"})
    if (l.contains(phase))
      o << phase << " on " << Num(l[phase], "on_threshold_sigma", 2) << " / off "
        << Num(l[phase], "off_threshold_sigma", 2) << " from "
        << l[phase].value("calibration_trials", 0) << " person-off trials"
        << SampleRuleText(l[phase]) << "; ";
  o << "\n\nRun: " << RunLine(l.value("run", nlohmann::json::object())) << "\n";
  return o.str();
}

std::string DataMarkdown(const nlohmann::json& d) {
  std::ostringstream o;
  o << "# The washing data: uncorrected vs taught trials, labels, models\n\n"
    << "Per object: the initial trajectory alone (person off) and with the simulated person "
       "correcting it (taught). A trial fails (robot/sim/outcome.h) when a rinse splashes "
       "(> 0.1 of the rays) or leaves the dish dry (coverage < 0.8), a scrub presses too hard "
       "(> 0.5 s above 15 N) or too lightly (below 2 N for > 35% of the pressing), or the "
       "dish nearly drops (slip > 1 cm) or drops. p_true: the share of steps the person "
       "assisted (ground truth); p labelled: the robust labeller's share (what is trained "
       "on). Dropped trials are kept on disk and not trained on.\n";
  for (const char* phase : {"rinse", "scrub"}) {
    if (!d.contains(phase)) continue;
    const nlohmann::json& p = d[phase];
    const bool rinse = std::string(phase) == "rinse";
    o << "\n## " << phase << "\n\n| object | uncorrected failed | "
      << (rinse ? "splash off / on | coverage off / on" : "dirt removed off / on")
      << " | taught failed | p_true | p labelled | pushes per trial | dropped (kept) |\n"
      << (rinse ? "|---|---|---|---|---|---|---|---|---|\n"
                : "|---|---|---|---|---|---|---|---|\n");
    double off_fail = 0, off_n = 0, on_fail = 0, on_n = 0, p_true = 0, p_lab = 0, steps = 0;
    for (const nlohmann::json& row : p["objects"]) {
      const nlohmann::json& u = row["uncorrected"];
      const nlohmann::json& t = row["taught"];
      o << "| " << row["object"].get<std::string>() << " | " << u.value("failed", 0) << " / "
        << u.value("trials", 0) << " | ";
      if (rinse) {
        o << Num(u, "mean_splash", 3) << " / " << Num(t, "mean_splash", 3) << " | "
          << Num(u, "mean_coverage", 2) << " / " << Num(t, "mean_coverage", 2);
      } else {
        const double du = 1 - u.value("mean_dirt_left", 1.0),
                     dt = 1 - t.value("mean_dirt_left", 1.0);
        o << FixedText(du, 2) << " / " << FixedText(dt, 2);
      }
      o << " | " << t.value("failed", 0) << " / " << t.value("trials", 0) << " | "
        << Pct(t, "p_true_share") << " | " << Pct(t, "p_labelled_share") << " | "
        << Num(t, "mean_pushes", 1) << " | " << t.value("dropped", 0) << " (" << t.value("kept", 0)
        << " kept) |\n";
      off_fail += u.value("failed", 0);
      off_n += u.value("trials", 0);
      on_fail += t.value("failed", 0);
      on_n += t.value("trials", 0);
      p_true += t.value("p_true_steps", 0.0);
      p_lab += t.value("p_labelled_steps", 0.0);
      steps += t.value("steps", 0.0);
    }
    if (off_n > 0 && on_n > 0 && steps > 0) {
      o << "\nAll objects: uncorrected failed " << FixedText(100 * off_fail / off_n, 0)
        << "%, taught failed " << FixedText(100 * on_fail / on_n, 0) << "%, p_true "
        << FixedText(100 * p_true / steps, 1) << "% of taught steps, p labelled "
        << FixedText(100 * p_lab / steps, 1) << "%; " << p.value("episodes_trained", 0)
        << " episodes trained on, " << p.value("episodes_heldout", 0) << " held out, "
        << p.value("trials_discarded", 0)
        << " discarded (dropped, or the trajectory did not run).\n";
    }
    o << "\nPushes by reason (taught, all objects): ";
    std::map<std::string, double> reasons;
    for (const nlohmann::json& row : p["objects"])
      for (const auto& [k, v] : row["taught"].items())
        if (k.rfind("pushes_", 0) == 0) reasons[k.substr(7)] += v.get<double>();
    for (const auto& [k, v] : reasons) o << k << " " << v << "; ";
    o << "\n\n| model seed | epochs | best validation loss | held-out p AUC | pushes anticipated "
         "(p_pred >= 0.5 within 1 s) | alarms: steps with p_pred >= 0.8 (the abort level) | "
         "alarms labelled p = 1 at the step / within 1 s |\n|---|---|---|---|---|---|---|\n";
    for (const nlohmann::json& m : p["models"]) {
      o << "| " << m.value("seed", 0) << " | " << m.value("epochs_run", 0) << " | "
        << Num(m, "best_validation_loss", 4) << " | " << Num(m, "heldout_auc", 3) << " | "
        << m.value("heldout_pushes_anticipated_1s", 0) << " / " << m.value("heldout_pushes", 0)
        << " | " << m.value("heldout_alarms", 0) << " / " << m.value("heldout_alarm_steps", 0)
        << " | " << m.value("heldout_alarms_at_push", 0) << " / "
        << m.value("heldout_alarms_push_within_1s", 0) << " |\n";
    }
  }
  o << "\nWall time: " << Num(d, "wall_seconds", 0)
    << " s. Run: " << RunLine(d.value("run", nlohmann::json::object())) << "\n";
  return o.str();
}

}  // namespace assistopt::experiments
