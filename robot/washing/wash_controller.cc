#include "robot/washing/wash_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/elapsed.h"
#include "core/message.h"
#include "core/no_optimizer.h"

namespace assistopt::robot::washing {

LivePreprocessTransform::LivePreprocessTransform(const core::AutoregressiveModel& model)
    : layout_(model.layout()),
      live_(StoredPreprocessConfig(model), model.layout()),
      x_(Eigen::VectorXd::Zero(model.layout().dim())) {}

Eigen::VectorXd LivePreprocessTransform::Apply(const Eigen::VectorXd& raw_s, double p_prev) {
  if (raw_s.size() != layout_.s_dim())
    throw std::invalid_argument("LivePreprocessTransform: s has " + std::to_string(raw_s.size()) +
                                " numbers, the layout " + std::to_string(layout_.s_dim()));
  x_.head(layout_.s_dim()) = raw_s;
  x_[layout_.p_index()] = p_prev;
  return live_.Step(x_).head(layout_.s_dim());
}
namespace {

// The static box handed to core::Controller: the joint limits, with continuous joints
// bounded by a large finite number (Box::Project puts NaN at the box centre, so it must be
// finite). The real bound of every step is B_t.
constexpr double kContinuousBound = 1e6;

int Offset(Arm arm) { return 7 * static_cast<int>(arm); }

core::Box JointLimitBox(const Pr2Model& model) {
  core::Box b{Eigen::VectorXd(kNumArmJoints), Eigen::VectorXd(kNumArmJoints)};
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    const JointLimits& lim = model.limits(arm);
    for (int j = 0; j < kArmDof; ++j) {
      b.lower[Offset(arm) + j] = std::max(lim.lower[j], -kContinuousBound);
      b.upper[Offset(arm) + j] = std::min(lim.upper[j], kContinuousBound);
    }
  }
  return b;
}

}  // namespace

const char* ToString(Condition condition) {
  switch (condition) {
    case Condition::kNoBp:
      return "no_bp";
    case Condition::kBpWithoutP:
      return "bp_without_p";
    case Condition::kBpWithoutU:
      return "bp_without_u";
    case Condition::kBpWithoutS:
      return "bp_without_s";
    case Condition::kFullBp:
      return "full_bp";
  }
  return "unknown";
}

Condition ParseCondition(const std::string& text) {
  for (Condition c : {Condition::kNoBp, Condition::kBpWithoutP, Condition::kBpWithoutU,
                      Condition::kBpWithoutS, Condition::kFullBp}) {
    if (text == ToString(c)) return c;
  }
  throw std::invalid_argument("unknown condition '" + text +
                              "' (no_bp, bp_without_p, bp_without_u, bp_without_s, full_bp)");
}

const char* ToString(PhaseStatus status) {
  switch (status) {
    case PhaseStatus::kCompleted:
      return "completed";
    case PhaseStatus::kAborted:
      return "aborted";
    case PhaseStatus::kStateRefused:
      return "state_refused";
  }
  return "unknown";
}

ConditionTerms TermsOf(Condition condition) {
  switch (condition) {
    case Condition::kNoBp:
      return {.optimize = false, .s = false, .u = false, .p = false};
    case Condition::kBpWithoutP:
      return {.optimize = true, .s = true, .u = true, .p = false};
    case Condition::kBpWithoutU:
      return {.optimize = true, .s = true, .u = false, .p = true};
    case Condition::kBpWithoutS:
      return {.optimize = true, .s = false, .u = true, .p = true};
    case Condition::kFullBp:
      return {.optimize = true, .s = true, .u = true, .p = true};
  }
  throw std::invalid_argument("unknown condition");
}

core::ControllerOptions ApplyCondition(Condition condition, core::ControllerOptions base) {
  const ConditionTerms t = TermsOf(condition);
  if (!t.optimize) base.start = core::StartPoint::kPredicted;
  if (!t.s) base.objective.beta_s = 0.0;
  if (!t.u) base.objective.beta_u = 0.0;
  if (!t.p) base.objective.beta_p = 0.0;
  return base;
}

void ApplyCondition(Condition condition, core::ControlReferences* refs) {
  const ConditionTerms t = TermsOf(condition);
  if (!t.s) refs->s_mask.setConstant(false);
  if (!t.u) refs->u_mask.setConstant(false);
}

bool WashControllerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "WashControllerOptions: " + m;
    return false;
  };
  if (!(abort_threshold > 0.0 && abort_threshold <= 1.0))
    return fail("abort_threshold must be in (0, 1]");
  if (!(period > 0.0 && period <= 10.0)) return fail("period must be in (0, 10] s");
  // The same caps as the CLI's --steps and --max-retries: 2^31 steps allocated until bad_alloc,
  // 1e6 ran for hours without a word (hostile input, 2026-12-24).
  if (rinse_steps < 1 || scrub_steps < 1 || rinse_steps > 100000 || scrub_steps > 100000)
    return fail("rinse_steps and scrub_steps must be in [1, 100000], got " +
                std::to_string(rinse_steps) + " and " + std::to_string(scrub_steps));
  if (controller.budget.max_iterations < 1 || controller.budget.max_iterations > 10000)
    return fail("iterations = " + std::to_string(controller.budget.max_iterations) +
                " is outside [1, 10000] (the paper's C_iter = 5)");
  if (controller.objective.horizon > 50)
    return fail("horizon = " + std::to_string(controller.objective.horizon) +
                " is above 50 (a solver row's cap)");
  if (!(velocity_scale > 0.0 && velocity_scale <= 1.0))
    return fail("velocity_scale must be in (0, 1]");
  if (max_consecutive_refusals < 1 || max_consecutive_refusals > 100000)
    return fail("max_consecutive_refusals must be in [1, 100000]");
  if (max_retries < 0 || max_retries > 100)
    return fail("max_retries = " + std::to_string(max_retries) + " is outside [0, 100]");
  if (!(anchor_radius >= 0.0 && anchor_radius <= 10.0))
    return fail("anchor_radius = " + core::NumberText(anchor_radius) +
                " is outside [0, 10] (rad; 0: off)");
  if (anchor_radius > 0.0 && commit_u != CommitU::kSent)
    return fail("anchor_radius needs commit_u sent");
  core::ControllerOptions c = ApplyCondition(condition, controller);
  c.abort_threshold = abort_threshold;
  return c.IsValid(error);
}

// Hands the solver the controller's box intersected with B_t, and makes whatever comes back
// (NaN, out of bounds, an exception) a point inside it.
class WashController::BoundedOptimizer final : public core::Optimizer {
 public:
  explicit BoundedOptimizer(core::Optimizer* inner) : inner_(inner) {}
  void set_step_box(const core::Box& box) { step_ = box; }
  bool failed() const { return failed_; }
  std::string Name() const override { return inner_->Name(); }

  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget& budget, Eigen::VectorXd* u) override {
    failed_ = false;
    const int n = box.size(), m = step_.size();
    box_.lower.resize(n);
    box_.upper.resize(n);
    for (int i = 0; i < n; ++i) {  // a horizon H > 1 repeats B_t for every control
      const int j = i % m;
      box_.lower[i] = std::max(box.lower[i], step_.lower[j]);
      box_.upper[i] = std::min(box.upper[i], step_.upper[j]);
      if (box_.lower[i] > box_.upper[i]) box_.lower[i] = box_.upper[i] = step_.lower[j];
    }
    if (u->size() != n) u->setConstant(n, std::numeric_limits<double>::quiet_NaN());
    box_.Project(*u);
    start_ = *u;
    core::Summary s;
    try {
      s = inner_->Minimize(f, box_, budget, u);
    } catch (const std::exception& e) {
      failed_ = true;
      s.solver = Name();
      s.termination = core::Termination::kBackendFailure;
      s.message = std::string("solver threw: ") + e.what();
      *u = start_;
    }
    if (u->size() != n) {
      failed_ = true;
      *u = start_;
    }
    if (!u->allFinite() || !box_.Contains(*u)) failed_ = true;
    box_.Project(*u);
    return s;
  }

 private:
  core::Optimizer* inner_;
  core::Box step_, box_;
  Eigen::VectorXd start_;
  bool failed_ = false;
};

WashController::WashController(const core::AutoregressiveModel& model,
                               WashControllerOptions options, OptimizerFactory make_optimizer,
                               StateTransform* transform)
    : model_(model), options_(options), transform_(transform ? transform : &identity_) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  if (model.layout() != core::Layout::Washing())
    throw std::invalid_argument("WashController: the model's layout is not Layout::Washing()");
  core::ControllerOptions c = ApplyCondition(options_.condition, options_.controller);
  c.abort_threshold = options_.abort_threshold;
  const bool optimize = TermsOf(options_.condition).optimize;
  if (optimize) {
    if (!make_optimizer)
      throw std::invalid_argument("WashController: an optimizer factory is required");
    inner_ = make_optimizer();
    if (!inner_) throw std::invalid_argument("WashController: the optimizer factory returned null");
  } else {
    // No BP executes the model's prediction inside the joint limits; the step box B_t is
    // the solver's (what reaches the arm is velocity-clamped when commanded either way).
    inner_ = std::make_unique<core::NoOptimizer>();
  }
  bounded_ = std::make_unique<BoundedOptimizer>(inner_.get());
  // The joint limits of the default model: every Pr2Model has the same (pr2_description).
  controller_ = std::make_unique<core::Controller>(model, JointLimitBox(Pr2Model()), c,
                                                   optimize ? bounded_.get() : inner_.get());
  const core::Layout& layout = model.layout();
  refs_ = core::ControlReferences::None(layout);
  raw_s_.setZero(layout.s_dim());
  s_.setZero(layout.s_dim());
  x_.setZero(layout.dim());
  x_next_.setZero(layout.dim());
  scratch_ = model.InitialState();
  shadow_ = shadow_next_ = model.InitialState();
  x_shadow_.setZero(layout.dim());
  x_shadow_next_.setZero(layout.dim());
}

bool WashController::anchored() const {
  return options_.anchor_radius > 0.0 && TermsOf(options_.condition).optimize;
}

void WashController::ApplyAnchor(Arm optimized_arm, core::Box* box) const {
  const int o = Offset(optimized_arm);
  for (int j = o; j < o + kArmDof; ++j) {
    const double lo = box->lower[j], hi = box->upper[j];
    box->lower[j] = std::max(lo, anchor_[j] - options_.anchor_radius);
    box->upper[j] = std::min(hi, anchor_[j] + options_.anchor_radius);
    if (!(box->lower[j] <= box->upper[j]))  // NaN (a_t is projected into B_t): B_t's lower end
      box->lower[j] = box->upper[j] = lo;
  }
}

WashController::~WashController() = default;

core::Box WashController::ReachBox(const Pr2Model& model, const JointVector& measured,
                                   double period, double velocity_scale) {
  core::Box b{Eigen::VectorXd(kNumArmJoints), Eigen::VectorXd(kNumArmJoints)};
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    const JointLimits& lim = model.limits(arm);
    const ArmVector c = model.ClampPosition(arm, measured.segment<kArmDof>(Offset(arm)));
    for (int j = 0; j < kArmDof; ++j) {
      const double w = lim.velocity[j] * period * velocity_scale;
      b.lower[Offset(arm) + j] = std::max(lim.lower[j], c[j] - w);
      b.upper[Offset(arm) + j] = std::min(lim.upper[j], c[j] + w);
    }
  }
  return b;
}

core::Box WashController::StepBox(const Pr2Model& model, const JointVector& measured, Arm fixed_arm,
                                  const ArmVector& fixed_target, double period,
                                  double velocity_scale) {
  core::Box b = ReachBox(model, measured, period, velocity_scale);
  PinArm(model, fixed_arm, fixed_target, measured, &b);
  return b;
}

void WashController::PinArm(const Pr2Model& model, Arm arm, const ArmVector& target,
                            const JointVector& measured, core::Box* box) {
  const int o = Offset(arm);
  const ArmVector c = model.ClampPosition(arm, measured.segment<kArmDof>(o));
  const ArmVector t = model.UnwrapNear(arm, target, c);
  for (int j = 0; j < kArmDof; ++j) {
    box->lower[o + j] = box->upper[o + j] =
        std::isfinite(t[j]) ? std::clamp(t[j], box->lower[o + j], box->upper[o + j]) : c[j];
  }
}

PhaseResult WashController::RunPhase(Pr2Driver& driver, PhaseReferences& refs) {
  PhaseResult result;
  result.phase = refs.phase();
  result.steps.reserve(refs.steps());
  JointState start;
  // Algorithm 1 line 1: u_0 = the angles right after grasp and lift, p_0 = 0.
  JointVector u0;
  if (driver.ReadJointState(&start, nullptr) && start.position.allFinite()) {
    u0 = start.position;
    if (options_.start_at_reference) {
      const core::ControlReferences& r0 = refs.Update(0);
      for (int j = 0; j < kNumArmJoints; ++j)
        if (r0.u_mask[j] && std::isfinite(r0.u[j])) u0[j] = r0.u[j];
    }
  } else {
    u0 = 0.5 * (controller_->box().lower + controller_->box().upper);
  }
  controller_->Reset(u0);
  anchor_ = u0;  // a_0: the shadow starts where the controller does
  shadow_ = model_.InitialState();
  transform_->Reset();
  p_input_ = 0.0;
  pending_ = false;
  faucet_on_ = false;
  consecutive_refusals_ = 0;
  phase_start_ = driver.Now();
  for (int k = 0; k < refs.steps(); ++k) {
    const bool go_on = RunStep(driver, refs, k, &result);
    if (observer_) observer_(result.steps.back());
    if (!go_on) break;
  }
  if (faucet_on_ && driver.SetFaucet(false)) faucet_on_ = false;  // never leave the water on
  return result;
}

bool WashController::ReadState(Pr2Driver& driver, JointState* js, StepRecord* rec) {
  ObjectBox box;
  if (!driver.ReadJointState(js, &rec->error) || !driver.GetObjectBox(&box, &rec->error))
    return false;
  raw_s_.head<kNumArmJoints>() = js->effort;
  measured_ = js->position;
  const auto b = box.ToArray();
  for (int i = 0; i < 10; ++i) raw_s_[kNumArmJoints + i] = b[i];
  if (!raw_s_.allFinite() || !js->position.allFinite()) {
    rec->error = "non-finite joint state or object box";
    return false;
  }
  if (pending_) {  // commit_u measured: x_{t-1} with the angles the command reached
    pending_ = false;
    Commit(pending_s_, measured_);
  }
  s_ = transform_->Apply(raw_s_, p_input_);
  if (s_.size() != model_.layout().s_dim() || !s_.allFinite()) {
    rec->error = "the state transform gave a non-finite or wrongly sized state";
    return false;
  }
  return true;
}

void WashController::SendAndCommit(Pr2Driver& driver, const PhaseReferences& refs, int k,
                                   const JointVector& u, StepRecord* rec, PhaseResult* result) {
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    const CommandReport rep =
        driver.CommandArm(arm, u.segment<kArmDof>(Offset(arm)), options_.period);
    if (!rep.accepted) {
      // The driver refused (stale or out-of-range state, a safe stop): that arm holds its
      // last target; the step counts as refused, what did run is still recorded.
      rec->refused = true;
      rec->error = "command " + std::string(ArmName(arm)) + " refused: " + rep.error;
      rec->u_sent.segment<kArmDof>(Offset(arm)) = measured_.segment<kArmDof>(Offset(arm));
      continue;
    }
    ++rec->commands_accepted;
    rec->u_sent.segment<kArmDof>(Offset(arm)) = rep.sent;
    rec->position_clamped = rec->position_clamped || rep.position_clamped;
    rec->velocity_clamped = rec->velocity_clamped || rep.velocity_clamped;
  }
  if (rec->position_clamped || rec->velocity_clamped) ++result->driver_clamps;
  if (options_.commit_u == CommitU::kMeasured) {
    pending_ = true;
    pending_s_ = s_;
    AssembleX(s_, rec->u_sent);
  } else {
    Commit(s_, rec->u_sent);
  }
  rec->x = x_;
  if (const std::optional<bool> f = refs.FaucetAt(k); f && *f != faucet_on_) {
    if (driver.SetFaucet(*f)) {
      faucet_on_ = *f;
    } else {
      ++result->faucet_failures;
    }
  }
}

void WashController::AssembleX(const Eigen::VectorXd& s, const JointVector& u) {
  const core::Layout& layout = model_.layout();
  x_.head(layout.s_dim()) = s;
  x_.segment(layout.u().begin, layout.u_dim()) = u;
  x_[layout.p_index()] = p_input_;
}

void WashController::Commit(const Eigen::VectorXd& s, const JointVector& u) {
  const core::Layout& layout = model_.layout();
  if (anchored()) {  // the shadow: the same s and p, its own u; its prediction is a_{t+1}
    x_shadow_.head(layout.s_dim()) = s;
    x_shadow_.segment(layout.u().begin, layout.u_dim()) = anchor_;
    x_shadow_[layout.p_index()] = p_input_;
    model_.Step(shadow_, x_shadow_, &shadow_next_, &x_shadow_next_);
    std::swap(shadow_, shadow_next_);
    anchor_ = x_shadow_next_.segment(layout.u().begin, layout.u_dim());
  }
  AssembleX(s, u);
  model_.Step(controller_->state(), x_, &scratch_, &x_next_);  // p_{t+1}, as Commit computes it
  controller_->Commit(s, u);
  const double p_next = x_next_[layout.p_index()];
  p_input_ = options_.p_feedback == PFeedback::kZero ? 0.0 : std::isfinite(p_next) ? p_next : 1.0;
}

bool WashController::RunStep(Pr2Driver& driver, PhaseReferences& refs, int k, PhaseResult* result) {
  const auto t0 = std::chrono::steady_clock::now();
  StepRecord& rec = result->steps.emplace_back();
  rec.step = k;
  rec.time = driver.Now();
  rec.s_obj_ref = refs.s_obj_ref();
  auto wait_for_tick = [&] {
    rec.step_seconds = core::SecondsSince(t0);
    const double dt = phase_start_ + (k + 1) * options_.period - driver.Now();
    if (dt > 0) driver.Wait(dt);
  };
  // 1-2. Read and preprocess; anything refused or non-finite ends the step with nothing sent.
  JointState js;
  bool ok = ReadState(driver, &js, &rec);
  core::ControlDecision d;
  core::Box step;
  if (ok) {
    // 3-5. References, B_t, Decide.
    refs_ = refs.Update(k);
    ApplyCondition(options_.condition, &refs_);
    rec.u_ref = refs_.u;
    rec.has_target = refs.has_target();
    step = StepBox(driver.model(), js.position, refs.fixed_arm(), refs.FixedTarget(k),
                   options_.period, options_.velocity_scale);
    if (options_.guided_approach && refs.approaching(k))
      PinArm(driver.model(), refs.optimized_arm(), refs.approach_ref(), js.position, &step);
    if (anchored()) {
      // a_t as No BP would send it: projected into B_t (so the shadow, committed with it, runs
      // exactly No BP's history when the arm follows it), then B_t shrunk around it.
      Eigen::VectorXd a = anchor_;
      step.Project(a);
      anchor_ = a;
      rec.anchor = anchor_;
      ApplyAnchor(refs.optimized_arm(), &step);
    }
    rec.lower = step.lower;
    rec.upper = step.upper;
    bounded_->set_step_box(step);
    try {
      d = controller_->Decide(s_, refs_);
    } catch (const std::exception& e) {
      ok = false;
      rec.optimizer_failed = true;
      ++result->optimizer_failures;
      rec.error = std::string("decide: ") + e.what();
    }
  }
  if (!ok) {
    rec.refused = true;
    ++result->refusals;
    rec.step_seconds = core::SecondsSince(t0);
    if (++consecutive_refusals_ >= options_.max_consecutive_refusals) {
      result->status = PhaseStatus::kStateRefused;
      return false;
    }
    wait_for_tick();
    return true;
  }
  consecutive_refusals_ = 0;
  rec.summary = d.summary;
  rec.decide_seconds = d.seconds;
  rec.p_pred = d.p_pred;
  if (bounded_->failed()) {  // never for No BP: its NoOptimizer is not wrapped
    rec.optimizer_failed = true;
    ++result->optimizer_failures;
  }
  // Whatever was decided, what is sent lies in B_t (NaN -> the box centre).
  JointVector u = JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
  if (d.u.size() == kNumArmJoints) u = d.u;
  rec.u_decided = u;
  const bool finite = u.allFinite();
  step.Project(u);
  rec.projected = !finite || (u - rec.u_decided).cwiseAbs().maxCoeff() > 1e-12;
  if (rec.projected) ++result->projections;
  if (std::isfinite(d.p_pred)) result->max_p_pred = std::max(result->max_p_pred, d.p_pred);
  // 6. Abort: nothing is sent.
  if (!(d.p_pred < options_.abort_threshold)) {
    rec.aborted = true;
    result->status = PhaseStatus::kAborted;
    result->abort_step = k;
    rec.step_seconds = core::SecondsSince(t0);
    return false;
  }
  // 7. Send, commit, faucet, wait.
  SendAndCommit(driver, refs, k, u, &rec, result);
  wait_for_tick();
  return true;
}

namespace {
void ReadStart(Pr2Driver& driver, JointState* state, ObjectBox* box) {
  std::string error;
  if (!driver.ReadJointState(state, &error) || !driver.GetObjectBox(box, &error))
    throw std::runtime_error("washing references: " + error);
}
}  // namespace

PhaseReferences WashController::MakeRinseReferences(Pr2Driver& driver, const SinkGeometry& sink,
                                                    const ReferenceOptions& options) const {
  JointState state;
  ObjectBox box;
  ReadStart(driver, &state, &box);
  return PhaseReferences::Rinse(driver.model(), state, box, sink, options_.rinse_steps, options);
}

PhaseReferences WashController::MakeScrubReferences(Pr2Driver& driver, DirtSource dirt,
                                                    const ReferenceOptions& options) const {
  JointState state;
  ObjectBox box;
  ReadStart(driver, &state, &box);
  return PhaseReferences::Scrub(driver.model(), state, box, std::move(dirt), options_.scrub_steps,
                                options);
}

WashRunResult WashController::RunWithRetries(
    Pr2Driver& driver, const std::function<PhaseReferences(Pr2Driver&)>& make_refs,
    const RecoveryFn& recover) {
  WashRunResult r;
  for (int attempt = 0;; ++attempt) {
    PhaseReferences refs = make_refs(driver);
    r.attempts.push_back(RunPhase(driver, refs));
    r.status = r.attempts.back().status;
    if (r.status != PhaseStatus::kAborted) break;
    ++r.aborts;
    if (attempt >= options_.max_retries) break;
    if (!recover || !recover(driver)) {
      ++r.failed_recoveries;
      break;
    }
    ++r.recoveries;
  }
  return r;
}

}  // namespace assistopt::robot::washing
