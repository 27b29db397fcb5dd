// Data collection for the washing task (paper 4.1): for each object and trial, the
// phase's initial trajectory runs on a Pr2Driver while the person (simulated or real)
// corrects it, and everything the robot measured is kept as a raw trial record. The
// assistance label p is made afterwards by the torque-change labeller (labeller.h),
// never taken from a simulator; a simulator's ground truth travels beside the record
// for grading only (TrialRecord::p_true).
//
// On disk, one folder per trial, written so an interrupted collection resumes:
//   DIR/<object>_t<trial>/trial.csv    time, 14 efforts, 10 box numbers, 14 angles,
//                                      14 commanded targets [, p_true [, p_force,
//                                      p_moment]] per 2 Hz step
//   DIR/<object>_t<trial>/effort_samples.csv   only when K = effort_samples > 1: per step the
//                                      14 efforts at each of K instants of its period
//   DIR/<object>_t<trial>/trial.json   phase, object, trial, seed, person, outcome,
//                                      metrics [, effort_samples]; written last: its
//                                      presence = trial done
#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "core/episode.h"
#include "robot/wash_phase.h"

namespace assistopt::robot::washing {

inline constexpr int kArmJoints = 14;  // right 0..6, left 7..13
inline constexpr int kBoxNumbers = 10;

struct TrialRecord {
  WashPhase phase = WashPhase::kRinse;
  std::string object;
  int trial = 0;
  unsigned long long seed = 0;     // the trial's trajectory seed (see TrialSeed)
  bool person = true;              // whether the person was there to correct
  std::vector<double> time;        // s, driver clock of each step
  Eigen::MatrixXd effort;          // T x 14, N m (measured /joint_states effort)
  Eigen::MatrixXd box;             // T x 10, object box (ObjectBox::ToArray order)
  Eigen::MatrixXd position;        // T x 14, rad (measured angles = u)
  Eigen::MatrixXd command;         // T x 14, rad (target sent at this step)
  Eigen::VectorXd start_position;  // 14 measured angles before the first command (or empty)
  Eigen::VectorXd start_effort;    // 14 efforts before the first command (or empty)
  Eigen::VectorXd start_box;       // 10 box numbers before the first command (or empty)
  // T x 14 K: K efforts per step from the joint-state stream (EpisodeRecord::sampled_effort,
  // the last equal to `effort`); empty: one per step (RinseOptions::effort_samples = 1).
  Eigen::MatrixXd sampled_effort;
  std::vector<double> p_true;  // T ground-truth assistance (simulator only; else empty)
  // T x 2 ground truth beside p_true (simulator only; empty in trials recorded before
  // 2026-12-24): the person's largest |force| (N) and |moment| (N m) on the robot in the step.
  Eigen::MatrixXd p_wrench;
  std::string outcome;                    // one of kTrialOutcomes (the runner's judgement)
  std::map<std::string, double> metrics;  // task metrics (splash, coverage, dirt_left, ...)

  int length() const { return static_cast<int>(time.size()); }
  int effort_samples() const;  // K of sampled_effort, 1 when it is empty
  // Throws std::invalid_argument naming the field when sizes disagree, a value is not finite
  // (p_true outside [0, 1] included) or the outcome is not one of kTrialOutcomes.
  void Validate() const;
};

// Every outcome a trial may record (see KeepForTraining for which are trained on). A closed
// list: an outcome outside it (a typo, a hand-edited trial.json: "bogus" loaded, hostile input
// 2026-12-24) would be neither trained on nor counted as any failure, without a word.
inline constexpr const char* kTrialOutcomes[] = {
    "ok", "failed", "dropped", "faucet_failed", "commands_refused", "sim_diverged"};
bool IsTrialOutcome(const std::string& outcome);

// Folder name of a trial: "<object>_t<trial, 3 digits>".
std::string TrialFolder(const std::string& object, int trial);
// Writes trial.csv then trial.json, each atomically (trial.json last).
void SaveTrial(const TrialRecord& trial, const std::string& directory);
// Throws std::runtime_error naming the file and the problem.
TrialRecord LoadTrial(const std::string& directory);
bool TrialDone(const std::string& directory);

// The episode the model is trained on, in core::Layout::Washing() order, as the washing
// controller builds x_t at run time: x_t = (s_t, u_t, p_t) with s_t = the efforts and box
// observed *before* command t (row t - 1 of the trial; the start state for t = 0), u_t =
// command t (the joint targets sent at step t, the control input) and p_t = the label of
// step t (size T, values in [0, 1]). A trial row is recorded after its command ran, so
// pairing row t's state with row t's angles (as the first version did) fed the model a
// state one step newer than the controller can ever observe when it chooses u_t; the
// controller then ran off the data from its first step (issue 11's diagnostic). Throws
// std::invalid_argument when the trial has no start state (recorded since that fix).
//
// Which angles are u_t. kCommand (the default, what every committed result uses): command t,
// the robot's own target; it is the same in a taught trial and its uncorrected twin (the
// initial trajectory does not re-plan from where the person moved the arm), so the person's
// correction reaches the model only through s. kMeasured: the angles measured after command
// t ran (trial row t), the paper's "actual joint angle", which carry the correction (0.06-0.1
// rad on the taught trials checked). The washing controller still commits the angles it
// sent; for kMeasured they differ from the training u by the tracking error and the push.
enum class EpisodeU { kCommand, kMeasured };
core::Episode ToEpisode(const TrialRecord& trial, const std::vector<double>& p,
                        EpisodeU u = EpisodeU::kCommand);

// Runs one trial on a robot: a simulator, or a real PR2 with its operator.
using TrialRunner = std::function<TrialRecord(WashPhase phase, const std::string& object, int trial,
                                              unsigned long long seed, bool person)>;

struct CollectOptions {
  WashPhase phase = WashPhase::kRinse;
  std::vector<std::string> objects;   // paper: the 9 training objects
  int trials = 10;                    // per object (paper C_obj^train = 10)
  unsigned long long first_seed = 1;  // trial k uses TrialSeed(first_seed, k)
  bool person = true;
  // Efforts per step the runner keeps (TrialRecord::effort_samples): a folder resumed with
  // another count holds another collection.
  int effort_samples = 1;
  bool IsValid(std::string* error) const;
};

// The trajectory seed of trial k. The same for every object, so "which object" and
// "which seed" are separate axes: trial k of two objects sways the same way.
unsigned long long TrialSeed(unsigned long long first_seed, int trial);

struct CollectSummary {
  int trials_run = 0;      // run now
  int trials_resumed = 0;  // found done on disk and not redone
  int trials_dropped = 0;  // outcome "dropped" (kept on disk, see KeepForTraining)
  double wall_seconds = 0;
};

// Runs every (object, trial) not yet done in `directory`, in object-major order,
// printing one progress line per trial to `progress` (may be null).
CollectSummary Collect(const TrialRunner& runner, const CollectOptions& options,
                       const std::string& directory, std::ostream* progress = nullptr);

// Every done trial in `directory` (sorted by object, then trial).
std::vector<TrialRecord> LoadTrials(const std::string& directory);

// The documented rule: a trial is trained on when it ran as planned, its outcome "ok" or
// "failed" (a failed uncorrected or taught trial is exactly what the model must learn
// from). A trial whose dish dropped ("dropped": after the drop the steps show an empty
// hand), whose trajectory did not run ("faucet_failed", "commands_refused") or whose
// simulation diverged ("sim_diverged") is kept on disk and counted in data.md, but not
// trained on, labelled or used for calibration.
bool KeepForTraining(const TrialRecord& trial);

}  // namespace assistopt::robot::washing
