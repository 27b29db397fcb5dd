// Labelling the assistance p from the robot's own joint torques (paper section 4.1.3:
// "the changes in the estimated joint torques of both arms at time t - 1 and time t are
// automatically labeled with a threshold value"), and grading labels against ground truth.
//
// Input: an EffortTrace, one row per 2 Hz step, only what the robot itself knows (never
// simulator ground truth). Row t is the state read at the end of step t, after the command
// of step t was sent and tracked for one period (robot/washing/trajectories.cc: Command,
// Wait(period), ReadJointState). Columns are the 14 arm joints, right 0..6 then left 7..13.
//
// Literal labeller (the paper):
//   d_t = || tau_t - tau_{t-1} ||      (d_0 = 0, so p_0 = 0)
//   p_t = 1  iff  d_t > threshold,
// with the norm either the 2-norm over the 14 joints (N m) or max_j |dtau_j| / scale_j.
// It flags the robot's own fast moves (the left hand's faucet moves jump 20-30 N m) and,
// because a push shows as a change only where it starts and ends, misses its middle steps.
//
// Robust labeller (ours): a residual against what the robot's own commands explain.
//   Per joint j (arm a = arm of j), features f_t,j (all robot-side):
//     1 (bias); G_j(q_t) (gravity torque of the bare arm at the measured angles, Pr2Model);
//     sign(dc_t,j), 0 when |dc_t,j| < 1e-3 rad (Coulomb friction of the joint's own motion);
//     dc_{t-l,i} = c_{t-l,i} - c_{t-l-1,i} for lags l = 0..command_lags-1 and joints i of arm
//       a (or only i = j without arm_coupling) (the commanded motion: a fast command step
//       makes an inertial/tracking transient through the PID); c_{-1} = start_position
//       (before the trace the arm held still), or c_0 without one; differences of the
//       continuous joints (forearm and wrist roll) are wrapped into (-pi, pi], since a
//       command is unwrapped next to the current angle and /joint_states may not be;
//     optionally e_t,i = c_t,i - q_t,i (tracking error; OFF by default: the PID effort is
//       ~ Kp e, so a push, which makes the arm yield, is itself "explained" by e).
//   Model: tau_t,j ~ w_j . f_t,j, w_j by ridge least squares on person-off calibration
//   traces (columns scaled to unit RMS, penalty ridge * rows on all but the bias).
//   Residual r_t,j = tau_t,j - w_j . f_t,j - b_j, with b_j the median of the trace's own
//   residuals of joint j when subtract_trace_median (absorbs a payload or offset the
//   calibration did not see; assumes pushes cover under half the trace), else 0.
//   Score z_t = max_j |r_t,j| / sigma_j, sigma_j = Q_s(|r_j - median r_j|) / Phi^-1((1 + s) / 2)
//   over the calibration residuals of joint j (>= min_sigma), s = sigma_quantile: s = 0.5 is
//   1.4826 MAD; the default 0.99 scales each joint by its own tail, since contacts (sponge,
//   faucet) make some joints' residuals heavy-tailed and a MAD would let them dominate the max.
//   Labels, in this order:
//     1. hysteresis: switch on at z_t >= on_threshold, stay on while z_t >= off_threshold;
//     2. gaps: an off run of <= max_gap steps between two on runs is set on (a push's middle
//        step may dip);
//     3. minimum duration: on runs shorter than min_steps are dropped (noise spikes);
//     4. release: each run is extended by release_steps steps, because p_t covers the
//        interval (t-1, t] and the step whose sample first shows the released arm is the one
//        in which the person let go.
//   Force channel (ours; force.enabled): the closed chain of the two arms. Each arm's
//   effort maps to the force at its tool, F_a = -[(J_a J_a^T + d I)^-1 J_a tau_a]_0..2
//   (tau = -J^T W for an external wrench W; J at the measured angles, Pr2Model). A force
//   between the two hands (the sponge pressing the held dish, a dish pushing back) acts on
//   both arms with opposite signs and cancels in y_t = F_R + F_L, whatever its size; a
//   person's hand on either arm does not. y_t is regressed (ridge, per axis) on
//   [1, F_R(G_R(q)), F_L(G_L(q)), dc_{t-l,i} of all 14 joints for l < command_lags,
//   sin c_t,i and cos c_t,i of all 14 joints (force.command_positions: the contact's
//   dependence on where the plan puts the hands)], its residual has the per-trace median
//   removed (subtract_trace_median: the dish's weight) and is scaled per axis by sigma_f
//   (the joints' quantile rule). Score z_t = max(joint score, max_axis |r_f| / sigma_f),
//   either channel switchable. Scrubbing is why: the sponge's contact force swings by
//   10-20 N along a stroke and makes the joint residuals heavy-tailed (recall 0.17).
//   Settling (settle_error > 0): step t is not scored (z_t = 0, so p_t = 0) and not
//   calibrated on when an arm's tracking error ||c_k - q_k|| (rad, over its 7 joints)
//   exceeded settle_error at some k in [t - settle_steps, t]: after a velocity-limited
//   move (the phase's first move from rest, 2.5 rad in 0.5 s) the arm rings for a step or
//   two in a way that is not linear in the commands. A person's push deflects the stiff
//   arms by at most 0.08 rad (scrub) / 0.16 rad (rinse) in the collected data, so 0.2 rad
//   cannot be reached by a push alone.
//   Samples inside the step (ours; samples = K > 1): a 2 Hz sample cannot see a hold that
//   began just before it (its onset ramp carries no force yet) nor date a release, yet
//   the ground truth marks every step the person touched in its half second. A robot
//   hears /joint_states at ~100 Hz, so a trace may carry K efforts per step
//   (EffortTrace::sampled_effort; sample K is the step's own). Sample i of step t is
//   scored like the step (the same features f_t,j, so what command t explains) with weights,
//   sigma and force weights of its own (command t's tracking transient runs along the
//   period: sample 1 sees the fresh command's kick, sample K the settled arm). Labels at
//   the samples' rate, on the T K scores in time order: hysteresis (on / off as above),
//   gaps of <= max_gap samples closed, runs shorter than min_run samples dropped, each
//   run's last trim_after samples cut (never its first; a transient of the robot that
//   outlasts the hand), then widened by pad_before samples before and pad_after after
//   (the hold's raised-cosine onset and release carry too little force to score at
//   their ends); step t is 1 when one of its samples is (SampleRule). The settling rule
//   clears all of a step's samples. Onsets late in a period are then seen in the next
//   period's first samples, dated back into their own step by the padding; the labels are
//   made after the trial, so the next period is known (at run time p is the model's, not
//   the labeller's).
//   Calibration thresholds: on_threshold = max(min_on_threshold, margin * B), B = the smallest
//   threshold whose full label rule (1-4) labels at most target_false_positive_rate (0.2 %) of
//   the calibration steps (bisection), or B = Q_quantile(z) over every calibration step when
//   the target is 0 (the minimum duration lets the first sit below the second); off_threshold =
//   min(on_threshold, max(off_ratio * on_threshold, Q_off_quantile(z))): the run ends once the
//   score is back in the band person-off steps reach.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/episode.h"
#include "core/layout.h"
#include "robot/pr2_driver.h"
#include "robot/pr2_model.h"

namespace assistopt::robot::washing {

// One episode as the robot recorded it: T rows, 14 joint columns.
struct EffortTrace {
  std::vector<double> time;  // s, driver clock of each row, strictly increasing
  Eigen::MatrixXd effort;    // N m, measured efforts (JointState::effort)
  Eigen::MatrixXd position;  // rad, measured angles (JointState::position)
  Eigen::MatrixXd command;   // rad, the joint target sent for step t (tracked during (t-1, t])
  // rad, 14: the angles before the first command (the arm held still there); empty: the
  // arm is taken to have held c_0 (then the first step's commanded motion is unknown).
  Eigen::VectorXd start_position;
  // N m, T x 14 K (K in [2, kMaxEffortSamples]) or empty: the efforts at K evenly spaced instants
  // of each step's period (collect.h TrialRecord::sampled_effort), joints 0..13 of sample 1,
  // then 2...
  Eigen::MatrixXd sampled_effort;
  int steps() const { return static_cast<int>(effort.rows()); }
  int samples() const;  // K, 1 when sampled_effort is empty
  // T x 14: the efforts of sample i in [1, samples()] (sample samples() is `effort`).
  Eigen::MatrixXd EffortAt(int i) const;
};

// Throws std::invalid_argument naming the field ("EffortTrace.command has 13 columns ...",
// "EffortTrace.effort(4, 2) is not finite") when sizes differ, there are not 14 columns,
// a value is NaN/inf or time does not increase. `what` prefixes the message.
void ValidateTrace(const EffortTrace& trace, const std::string& what = "EffortTrace");

// A trace from a recorded episode (efforts = s_robot, positions = u of `layout`) and the
// commands the recorder sent (T x 14), with the episode's times.
EffortTrace TraceFromEpisode(const core::Episode& episode, const core::Layout& layout,
                             const Eigen::MatrixXd& command, const std::vector<double>& time,
                             const Eigen::VectorXd& start_position = {});

// The p column of an episode as 0/1 labels (p >= 0.5).
std::vector<int> LabelsFromEpisode(const core::Episode& episode, const core::Layout& layout);

// ---------------------------------------------------------------- literal labeller
enum class ChangeNorm { kL2, kMaxScaled };

struct LiteralLabellerOptions {
  ChangeNorm norm = ChangeNorm::kL2;
  // N m for kL2 (pushes: median 12-17 N m of change, otherwise 2-5; robot/README.md), a
  // pure number for kMaxScaled.
  double threshold = 8.0;
  Eigen::VectorXd scale;  // kMaxScaled: 14 per-joint scales (N m); empty = all 1
  bool IsValid(std::string* error) const;
};

// d_t of the header (d_0 = 0).
Eigen::VectorXd TorqueChangeScore(const EffortTrace& trace, const LiteralLabellerOptions& options);
// p_t = [d_t > threshold].
std::vector<int> LabelLiteral(const EffortTrace& trace, const LiteralLabellerOptions& options);

// ---------------------------------------------------------------- robust labeller
struct ResidualFeatureOptions {
  bool gravity = true;          // G_j(q_t) from Pr2Model
  bool friction = true;         // sign(dc_t,j) (0 within 1e-3 rad): Coulomb friction
  int command_lags = 3;         // dc_t, dc_{t-1}, ... (0..4)
  bool arm_coupling = true;     // dc of all 7 joints of the arm, not only the joint's own
  bool tracking_error = false;  // c_t - q_t (see the header: absorbs pushes)
  bool IsValid(std::string* error) const;
};

// Features of one joint's model, per step.
int FeatureCount(const ResidualFeatureOptions& options);

// The force channel of the header.
struct ForceChannelOptions {
  bool enabled = false;
  bool command_positions = true;  // sin / cos of the 14 commanded angles as features
  double damping = 1e-4;          // d of (J J^T + d I)^-1 (m^2; keeps a singular arm finite)
  bool IsValid(std::string* error) const;
};

// Features of the force channel, per step.
int ForceFeatureCount(const ResidualFeatureOptions& features, const ForceChannelOptions& force);

// The label rule at the rate of the samples inside a step (header). The defaults are for
// K = 10 (20 Hz, 0.05 s apart): a hold lasts >= 1 s (PersonOptions::min_hold), so a run
// under 0.2 s is a contact spike.
struct SampleRule {
  int samples = 1;     // K; 1: off
  int min_run = 4;     // samples
  int max_gap = 2;     // samples
  int pad_before = 1;  // samples
  int pad_after = 1;   // samples
  // samples cut from the end of each run before the padding (a run keeps at least one):
  // the arm springs back when a person lets go, and that transient outlasts the hand.
  int trim_after = 0;
  bool IsValid(std::string* error) const;
};

struct RobustLabellerOptions {
  ResidualFeatureOptions features;
  bool joint_channel = true;  // the per-joint residual score
  ForceChannelOptions force;  // the closed-chain force score
  double settle_error = 0;    // rad; > 0: the header's settling rule (0.2 in the paper config)
  int settle_steps = 2;
  double ridge = 1e-4;  // penalty per row on the unit-RMS columns
  bool subtract_trace_median = true;
  double min_sigma = 0.05;  // N m, floor of the per-joint noise estimate
  // sigma_j = Q_sigma_quantile(|r_j - median|) / Phi^-1((1 + sigma_quantile) / 2): 0.5 is
  // 1.4826 MAD; a higher one scales each joint by its own tail (heavy-tailed contacts).
  double sigma_quantile = 0.99;
  // > 0: instead of the quantile, the base of on_threshold is the smallest threshold whose
  // full rule (hysteresis, gaps, minimum duration, release) labels at most this share of
  // the calibration steps.
  double target_false_positive_rate = 0.002;
  double quantile = 0.999;        // of the calibration scores
  double margin = 1.25;           // on_threshold = margin * quantile (>= min_on_threshold)
  double min_on_threshold = 4.0;  // in sigmas
  double off_ratio = 0.75;        // off_threshold = max(off_ratio * on, Q_off_quantile(z))
  double off_quantile = 0.99;     //   (capped at on_threshold)
  int min_steps = 2;              // a 1 s push shows in >= 2 samples at 2 Hz
  int max_gap = 1;
  int release_steps = 1;
  // The header's samples inside the step: 1 = the 2 Hz rule above (min_steps, max_gap,
  // release_steps); K > 1 = the sampled rule, every trace must carry K samples per step.
  SampleRule sample_rule;
  bool IsValid(std::string* error) const;
};

// What calibration produces; everything needed to label a trace (JSON-storable).
struct RobustLabellerModel {
  ResidualFeatureOptions features;
  double torso_lift = 0;  // m, of the Pr2Model the gravity features came from
  bool subtract_trace_median = true;
  bool joint_channel = true;
  Eigen::MatrixXd weights;  // 14 x FeatureCount(features), physical units
  Eigen::VectorXd sigma;    // 14, N m
  ForceChannelOptions force;
  Eigen::MatrixXd force_weights;  // 3 x ForceFeatureCount (empty when force is off)
  Eigen::VectorXd force_sigma;    // 3, N (empty when force is off)
  double settle_error = 0;
  int settle_steps = 2;
  double on_threshold = 0, off_threshold = 0;
  int min_steps = 2, max_gap = 1, release_steps = 1;
  // sample_rule.samples = K > 1: samples 1..K-1 of each step have their own weights and
  // sigmas here (K - 1 entries each; sample K's are weights / sigma / force_* above).
  SampleRule sample_rule;
  std::vector<Eigen::MatrixXd> sample_weights, sample_force_weights;
  std::vector<Eigen::VectorXd> sample_sigma, sample_force_sigma;
  // Provenance: calibration size and its score quantile.
  int calibration_traces = 0;
  long long calibration_steps = 0;
  double calibration_quantile = 0;        // the quantile level used
  double calibration_score_quantile = 0;  // Q_quantile(z) over the calibration steps
  bool IsValid(std::string* error) const;
};

// Fits the model on traces with nobody touching the robot. Throws std::invalid_argument on
// bad options, an empty set, a bad trace (naming "person_off[i]") or too few steps.
RobustLabellerModel CalibrateRobustLabeller(const std::vector<EffortTrace>& person_off,
                                            const Pr2Model& model,
                                            const RobustLabellerOptions& options = {});

struct RobustLabels {
  std::vector<int> p;              // 0/1 per step
  Eigen::VectorXd score;           // z_t (0 on settling steps); K > 1: max over its samples
  Eigen::MatrixXd sample_score;    // T x K, each sample's score (K = 1: the column z_t)
  Eigen::MatrixXd residual;        // T x 14, r_t,j in N m (after the median)
  Eigen::MatrixXd force_residual;  // T x 3, N (empty when the force channel is off)
  std::vector<int> settling;       // 1 where the settling rule left the step unscored
};

// Throws std::invalid_argument on a bad trace or when `model`'s torso differs from the
// labeller's (the gravity features would differ).
RobustLabels LabelRobust(const EffortTrace& trace, const RobustLabellerModel& labeller,
                         const Pr2Model& model);

// Steps 1-4 of the header's label rule on a score sequence (exposed for tests).
std::vector<int> HysteresisLabels(const Eigen::VectorXd& score, double on_threshold,
                                  double off_threshold, int min_steps, int max_gap,
                                  int release_steps);
// The sampled rule of the header on T x K sample scores; T step labels (exposed for tests).
std::vector<int> SampledLabels(const Eigen::MatrixXd& sample_score, double on_threshold,
                               double off_threshold, const SampleRule& rule);

// JSON text; parsing is strict (unknown keys, wrong types, wrong sizes) and throws
// std::runtime_error naming the field, e.g. "robust labeller JSON: field 'sigma': ...".
std::string RobustLabellerToJson(const RobustLabellerModel& model);
RobustLabellerModel RobustLabellerFromJson(const std::string& text);

// ---------------------------------------------------------------- grading
// Per step: tp, fp, fn, tn; precision = tp / (tp + fp) (1 when nothing was predicted),
// recall = tp / (tp + fn) (1 when there was nothing to find), f1 = 2PR / (P + R) (0 if
// P + R = 0). A push is a maximal run of truth = 1; it is detected when a predicted 1
// overlaps it. A predicted run overlapping no push is a false alarm. Pooled over episodes.
struct LabelScores {
  long long steps = 0, tp = 0, fp = 0, fn = 0, tn = 0;
  double precision = 1, recall = 1, f1 = 0;
  int pushes = 0, pushes_detected = 0;
  double push_detection_rate = 1;  // 1 when there are no pushes
  int predicted_runs = 0, false_alarm_runs = 0;
  // Where the errors are. A missed step (fn) is its push's first step, its last, one in
  // between, or a whole one-step push; a false step (fp) lies right after a push (the step
  // after its last), right before one, or apart from any. At 2 Hz a push's first and last
  // steps can carry almost no force at their sample (the hold's onset and release ramps), so
  // this says whether a labeller misses pushes or only their edges.
  long long fn_first = 0, fn_last = 0, fn_inner = 0, fn_single = 0;
  long long fp_after = 0, fp_before = 0, fp_apart = 0;
  // 95% interval of f1 from a bootstrap over the episodes (each resampled whole: the steps of
  // one episode are not independent), percentile method, 1000 draws from a fixed seed; equal
  // to f1 with one episode. With 18 trials of the other person the point value alone cannot
  // say whether a labeller reaches a goal such as F1 >= 0.9.
  double f1_lower = 0, f1_upper = 0;
};

// Throws std::invalid_argument naming the episode when sizes differ or a value is not 0/1.
LabelScores GradeLabels(const std::vector<std::vector<int>>& predicted,
                        const std::vector<std::vector<int>>& truth);
LabelScores GradeLabels(const std::vector<int>& predicted, const std::vector<int>& truth);

}  // namespace assistopt::robot::washing
