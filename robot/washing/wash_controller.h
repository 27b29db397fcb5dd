// The washing controller (paper section 4.3): the robot optimises its own motion by
// back-propagating the error to the references through the trained model, at 2 Hz, on any
// Pr2Driver (simulator or ROS; no simulator header here).
//
// Each step t of a phase (rinse 80 steps, scrub 150, the paper's C_epoch^test):
//   1. read the joint state and the object box; a refused (stale) read or a non-finite value
//      ends the step safely: nothing is sent (the arms hold their last target), the model is
//      not advanced, and after `max_consecutive_refusals` such steps the phase stops;
//   2. s_t = T(raw s_t, p_t) with the preprocessing the model was trained with (the
//      StateTransform seam; identity by default), raw s = (14 efforts, 10 box numbers);
//   3. references for step t (PhaseReferences: p_ref = 0, s_obj^ref = the start box,
//      u_ref = IK to the target point; the fixed arm's u_ref = its fixed trajectory);
//   4. the per-step box B_t: for the optimised arm
//        [max(q_min, c - v_max dt), min(q_max, c + v_max dt)],  c = clamp(q_measured),
//      i.e. the joint limits intersected with the velocity limit around the measured angle
//      (continuous joints: the velocity window only); for the fixed arm lower = upper = its
//      fixed-trajectory target clamped into that same window, so it follows the fixed
//      trajectory (paper: the faucet hand, the hand holding the dish) and is not optimised;
//   5. u_t = argmin L(u) over B_t by core::Controller::Decide (Algorithm 2; any registered
//      solver, C_iter = 5) with L = beta_s L_s + beta_u L_u + beta_p L_p as the condition
//      names; the solver only ever sees B_t (a wrapper intersects the controller's static box
//      with B_t), and whatever it returns (NaN, out of bounds, an exception) is projected into
//      B_t (NaN -> the box centre) before it is sent;
//   6. if p_pred >= abort_threshold (default 0.8, paper) or p_pred is not finite: nothing is
//      sent, the phase returns kAborted with the step; RunWithRetries calls the caller's
//      recovery (place the dish, return, start over) and retries, at most max_retries times;
//   7. otherwise both arms are commanded through CommandArm (duration = the period), the
//      faucet is switched when the fixed trajectory says so (rinse), and x_t = (s_t, u_sent,
//      p_t) is committed (Algorithm 1 line 7; p_t = the model's prediction from step t - 1,
//      p_1 = 0); then the loop waits for the next 0.5 s tick of the driver clock.
//   With guided_approach, step 4's box of the sponge arm is a point during the scrub's
//   approach steps: the arm follows its approach u_ref (see the option).
//
// What the paper leaves open, and what is chosen here:
//  - No BP executes the model's own prediction of u_t (core::StartPoint::kPredicted, the
//    autoregressive rollout without optimisation), projected into B_t; the optimised
//    conditions start the solver from the same point.
//  - The u committed to the model is what the driver was sent (after its clamp), not the
//    decision; with B_t equal to the driver's own clamp they coincide.
//  - An abort sends nothing at that step; a non-finite p_pred counts as an abort.
//  - Refused steps count towards the phase's length (the phase is 80 / 150 ticks of 2 Hz).
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/controller.h"
#include "core/model.h"
#include "core/optimizer.h"
#include "robot/pr2_driver.h"
#include "robot/wash_phase.h"
#include "robot/washing/preprocess.h"
#include "robot/washing/references.h"

namespace assistopt::robot::washing {

// The ablation of the paper (section 4.3, figures "No back-propagating p/u/s").
enum class Condition {
  kNoBp,        // no optimisation: the model's predicted u
  kBpWithoutP,  // terms u, s
  kBpWithoutU,  // terms p, s
  kBpWithoutS,  // terms u, p
  kFullBp,      // terms u, p, s
};
const char* ToString(Condition condition);  // "no_bp", "bp_without_p", ..., "full_bp"
// Inverse of ToString; throws std::invalid_argument naming the text otherwise.
Condition ParseCondition(const std::string& text);

struct ConditionTerms {
  bool optimize = true;
  bool s = true, u = true, p = true;
};
ConditionTerms TermsOf(Condition condition);
// `base` with exactly the condition's terms: a disabled term's beta becomes 0, enabled
// betas keep their values; No BP sets start = kPredicted (its solver is core::NoOptimizer).
core::ControllerOptions ApplyCondition(Condition condition, core::ControllerOptions base);
// Clears the masks of the disabled s and u terms (so neither they nor the delta window
// contribute); p has no mask, its beta is 0.
void ApplyCondition(Condition condition, core::ControlReferences* refs);

// The seam for the preprocessing the model was trained with (robot/washing/preprocess.h
// provides the live, causal one): raw s (24 numbers) and the previous p -> model-input s.
class StateTransform {
 public:
  virtual ~StateTransform() = default;
  virtual void Reset() = 0;
  virtual Eigen::VectorXd Apply(const Eigen::VectorXd& raw_s, double p_prev) = 0;
};
class IdentityStateTransform final : public StateTransform {
 public:
  void Reset() override {}
  Eigen::VectorXd Apply(const Eigen::VectorXd& raw_s, double) override { return raw_s; }
};

// The model's own preprocessing at run time (robot/washing/preprocess.h's LivePreprocessor;
// it takes a whole raw row and leaves u and p unchanged): the p in the row is "p fed with
// x_t", the model's prediction of p_t from step t - 1 (0 at t = 1). Construct it from the
// model: it refuses a model that records no preprocessing (RequireMatchingPreprocess).
class LivePreprocessTransform final : public StateTransform {
 public:
  explicit LivePreprocessTransform(const core::AutoregressiveModel& model);
  void Reset() override { live_.Reset(); }
  Eigen::VectorXd Apply(const Eigen::VectorXd& raw_s, double p_prev) override;

 private:
  core::Layout layout_;
  LivePreprocessor live_;
  Eigen::VectorXd x_;
};

// The p_t committed with x_t (and given to the state transform's filter): the paper's
// Algorithm 1 stores the model's own prediction from step t - 1 (kPredicted); kZero commits
// p_ref = 0 ("the robot acts alone"), so the model's belief is not fed back into it. The
// trained inputs were the labeller's 0/1; a fed-back 0.2-0.6 is an input it never saw.
enum class PFeedback { kPredicted, kZero };

// The u committed with x_t: kSent, the command sent at step t (what the models trained with
// `episode_u: command` saw: the dataset's u is the command); kMeasured, the angles measured
// at the start of step t + 1, where the command took the arm (and the person, if they
// pushed), which is what `episode_u: measured` trains on (u_t = the angles read after
// command t, with s_{t+1}). kMeasured defers the commit of x_t to the next step's read:
// its s_t and p_t are kept, and x_t is committed once those angles are known, before s_{t+1}
// is preprocessed (the filter uses the p_t it yields). A phase's last x is not committed.
enum class CommitU { kSent, kMeasured };

using OptimizerFactory = std::function<std::unique_ptr<core::Optimizer>()>;
// Places the dish, returns to the initial pose; true when the robot is ready to retry.
using RecoveryFn = std::function<bool(Pr2Driver&)>;

struct WashControllerOptions {
  Condition condition = Condition::kFullBp;
  // Betas (1 each, normalised units; the paper gives none), budget (5 iterations, the paper's
  // C_iter^test), horizon (1). Its abort_threshold is replaced by the one below.
  core::ControllerOptions controller;
  double abort_threshold = 0.8;      // paper: abort when p_pred >= 0.8
  double period = 0.5;               // s, 2 Hz
  int rinse_steps = 80;              // paper C_epoch^test for rinsing
  int scrub_steps = 150;             // paper C_epoch^test for scrubbing
  double velocity_scale = 1.0;       // share of the model's velocity limits used by B_t, (0, 1]
  int max_consecutive_refusals = 4;  // refused / non-finite reads in a row that stop a phase
  int max_retries = 2;               // RunWithRetries: retries after aborts
  // u_0 (Algorithm 1 line 1; the start point of step 0): false, the measured angles after
  // grasp and lift; true, the step-0 reference u_ref where it is set (the measured angles
  // elsewhere), as the initial trajectory's first command heads for its first target (the
  // scrub's first taught command is a long move towards the dish, never the rest pose).
  bool start_at_reference = false;
  // The scrub's approach (PhaseReferences::approaching: the first approach_steps steps, the
  // sponge carried from its rest pose to above the dirt) as a fixed motion: true, the sponge
  // arm's box B_t is pinned to its approach u_ref clamped into the velocity window, in every
  // condition, as the fixed arm follows its trajectory; false, the condition's controller
  // decides those steps too. The transit is not washing; the model's own approach pose
  // (No BP) was 0.17 rad low in shoulder lift on flat_bowl, its rim in the sponge's path, and
  // 20 of 70 test scrubs dropped the dish at step 3 without it (issue 11).
  bool guided_approach = true;
  PFeedback p_feedback = PFeedback::kPredicted;  // paper (Algorithm 1 line 7)
  CommitU commit_u = CommitU::kSent;             // match the model's episode_u (see CommitU)
  // The imitation anchor (not in the paper; issue 11): > 0 (rad) bounds the optimised arm's
  // u_t to within this of a_t, the u the model predicts for step t when it has been fed its own
  // predicted controls at every step (with the real s and p): a shadow LSTM state committed
  // with x'_t = (s_t, a_t, p_t), i.e. the No BP motion the model would run from the same states.
  // BP's per-step change is kept, not undone, at the next step (the model follows the u it is
  // committed), so without a bound its small steps add up to motions the data never showed; the
  // anchor caps that sum. a_t is projected into B_t first, as No BP's command is, and the shadow
  // is committed with that: when the arm follows a_t the shadow's history is No BP's. 0: off
  // (the paper). Optimising conditions only (No BP executes the prediction), and only with
  // commit_u sent (the shadow is committed with the real x_t's s and p).
  double anchor_radius = 0.0;
  bool IsValid(std::string* error) const;
};

enum class PhaseStatus { kCompleted, kAborted, kStateRefused };
const char* ToString(PhaseStatus status);  // "completed", "aborted", "state_refused"

struct StepRecord {
  int step = 0;
  double time = 0.0;  // s, driver clock at the start of the step
  Eigen::VectorXd x;  // x_t = (s_t model input, u sent, p_t); empty when refused (with
                      // commit_u measured, the x committed is this one with u the angles
                      // read at the next step)
  JointVector u_decided = JointVector::Zero();  // the controller's u_t (before projection)
  JointVector u_sent = JointVector::Zero();     // after projection into B_t and the driver
  JointVector u_ref = JointVector::Zero();
  bool has_target = false;  // the optimised arm's u_ref is set (scrub: a dirty point was seen)
  JointVector lower = JointVector::Zero(), upper = JointVector::Zero();  // B_t
  std::array<double, 10> s_obj_ref{};
  JointVector anchor = JointVector::Zero();  // a_t in B_t (anchor_radius > 0; else zero)
  double p_pred = 0.0;                       // predicted p_{t+1} at u_t
  core::Summary summary;                     // the solver's report (empty solver name for No BP)
  bool refused = false;       // state read refused or non-finite (nothing sent), or the driver
                              // refused an arm's command (that arm holds; see commands_accepted)
  int commands_accepted = 0;  // arm commands the driver took (0..2)
  bool aborted = false;       // p_pred >= threshold: nothing sent
  bool projected = false;     // the decision was outside B_t (or NaN) and was projected
  bool optimizer_failed = false;  // the solver threw or returned a non-finite point
  bool position_clamped = false, velocity_clamped = false;  // by the driver
  std::string error;                                        // why a read was refused
  double decide_seconds = 0.0;                              // wall time of Decide
  double step_seconds = 0.0;  // wall time of the step without the wait
};

struct PhaseResult {
  WashPhase phase = WashPhase::kIdle;
  PhaseStatus status = PhaseStatus::kCompleted;
  int abort_step = -1;  // step of the abort, -1 if none
  std::vector<StepRecord> steps;
  int refusals = 0, projections = 0, driver_clamps = 0, optimizer_failures = 0;
  int faucet_failures = 0;
  double max_p_pred = 0.0;
};

struct WashRunResult {
  PhaseStatus status = PhaseStatus::kCompleted;  // of the last attempt
  std::vector<PhaseResult> attempts;
  int aborts = 0, recoveries = 0, failed_recoveries = 0;
};

class WashController {
 public:
  // `model` (Layout::Washing()) and `transform` must outlive the controller; a null transform
  // is the identity. `make_optimizer` may be empty only for No BP (callers pass e.g.
  // [] { return solvers::MakeOptimizer("nsgd"); }). Throws std::invalid_argument.
  WashController(const core::AutoregressiveModel& model, WashControllerOptions options,
                 OptimizerFactory make_optimizer, StateTransform* transform = nullptr);
  ~WashController();

  // One attempt of a phase (refs.steps() steps) from the driver's current state.
  // The StateTransform is Reset at the start of every attempt.
  PhaseResult RunPhase(Pr2Driver& driver, PhaseReferences& refs);
  // Makes the references from the driver's state at each attempt, runs the phase, and on an
  // abort calls `recover` and retries (at most max_retries times; a failed recovery stops).
  WashRunResult RunWithRetries(Pr2Driver& driver,
                               const std::function<PhaseReferences(Pr2Driver&)>& make_refs,
                               const RecoveryFn& recover);

  // References from the driver's current state and box (right after grasp and lift), with
  // options().rinse_steps / scrub_steps steps. Throw std::runtime_error when the driver
  // refuses the state or the box.
  PhaseReferences MakeRinseReferences(Pr2Driver& driver, const SinkGeometry& sink,
                                      const ReferenceOptions& options = {}) const;
  PhaseReferences MakeScrubReferences(Pr2Driver& driver, DirtSource dirt,
                                      const ReferenceOptions& options = {}) const;

  const WashControllerOptions& options() const { return options_; }
  // Called after every step with its record, once the step's wait is over (the driver is at
  // the next tick): a simulator samples its ground truth here, a logger writes the step.
  using StepObserver = std::function<void(const StepRecord&)>;
  void set_step_observer(StepObserver observer) { observer_ = std::move(observer); }
  // Both arms within velocity limit x velocity_scale x period of the measured angles (clamped
  // into the joint limits), inside the limits: B_t before the fixed arm is pinned.
  static core::Box ReachBox(const Pr2Model& model, const JointVector& measured, double period,
                            double velocity_scale);
  // The per-step box B_t (exposed for tests): see the header comment.
  static core::Box StepBox(const Pr2Model& model, const JointVector& measured, Arm fixed_arm,
                           const ArmVector& fixed_target, double period, double velocity_scale);
  // Collapses `arm`'s part of `box` to `target` clamped into it (continuous joints unwrapped
  // near the measured angles clamped into the limits, which also stand in for a non-finite
  // target): that arm follows `target` as fast as the box allows. StepBox pins the fixed arm
  // with it; the guided approach pins the sponge arm.
  static void PinArm(const Pr2Model& model, Arm arm, const ArmVector& target,
                     const JointVector& measured, core::Box* box);

 private:
  class BoundedOptimizer;
  // One step; false when the phase must stop (abort, too many refusals).
  bool RunStep(Pr2Driver& driver, PhaseReferences& refs, int k, PhaseResult* result);
  // Reads and preprocesses s_t into s_; false (rec->error set) when refused or non-finite.
  bool ReadState(Pr2Driver& driver, JointState* js, StepRecord* rec);
  JointVector measured_ = JointVector::Zero();  // angles read at this step
  // x_ = (s, u, p_input_).
  void AssembleX(const Eigen::VectorXd& s, const JointVector& u);
  // Commits x_t = AssembleX(s, u) (and sets p_input_ to the model's p_{t+1}).
  void Commit(const Eigen::VectorXd& s, const JointVector& u);
  // Commands both arms with u, commits x_t (or, with commit_u measured, keeps it for the
  // next read), switches the faucet when due.
  void SendAndCommit(Pr2Driver& driver, const PhaseReferences& refs, int k, const JointVector& u,
                     StepRecord* rec, PhaseResult* result);

  const core::AutoregressiveModel& model_;
  WashControllerOptions options_;
  StepObserver observer_;
  std::unique_ptr<core::Optimizer> inner_;
  std::unique_ptr<BoundedOptimizer> bounded_;
  IdentityStateTransform identity_;
  StateTransform* transform_;
  std::unique_ptr<core::Controller> controller_;
  core::ControlReferences refs_;
  Eigen::VectorXd raw_s_, s_, x_, x_next_;
  core::LstmState scratch_;
  // The imitation anchor (anchor_radius > 0): the shadow's state, its next one, its input and
  // prediction, and a_t.
  core::LstmState shadow_, shadow_next_;
  Eigen::VectorXd x_shadow_, x_shadow_next_;
  JointVector anchor_ = JointVector::Zero();
  bool anchored() const;
  // Intersects the optimised arm's part of `box` with a_t +- anchor_radius.
  void ApplyAnchor(Arm optimized_arm, core::Box* box) const;
  double p_input_ = 0.0;
  // commit_u measured: x_t waiting for the angles of the next read.
  bool pending_ = false;
  Eigen::VectorXd pending_s_;
  bool faucet_on_ = false;
  int consecutive_refusals_ = 0;
  double phase_start_ = 0.0;
};

}  // namespace assistopt::robot::washing
