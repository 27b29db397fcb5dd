#include "experiments/robot_wash.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/elapsed.h"
#include "core/message.h"
#include "robot/sim/sim_pr2.h"
#include "robot/washing/camera_dirt_source.h"
#include "solvers/registry.h"

namespace assistopt::experiments {

using robot::Arm;
using robot::WashPhase;
namespace washing = robot::washing;

bool WashSuccess::IsValid(std::string* error) const {
  if (!(min_dirt_removed >= 0 && min_dirt_removed <= 1)) {
    if (error)
      *error = "min_dirt_removed = " + core::NumberText(min_dirt_removed) + " is outside [0, 1]";
    return false;
  }
  return outcome.IsValid(error);
}

std::string SolverSpec::Label() const {
  std::ostringstream os;
  os << name;
  // Options in the label, so one run can hold a solver at several settings (distinct keys).
  if (!options.empty()) {
    os << "[";
    for (auto it = options.begin(); it != options.end(); ++it)
      os << (it == options.begin() ? "" : ",") << it->first << "=" << it->second;
    os << "]";
  }
  if (p_constraint) os << "+p<=" << p_max;
  if (horizon > 0) os << "+H=" << horizon;
  if (anchor_radius > 0) os << "+anchor=" << anchor_radius;
  return os.str();
}

bool SimWashOptions::IsValid(std::string* error) const {
  auto prefixed = [&](const char* what, bool ok) {
    if (!ok && error) *error = std::string(what) + ": " + *error;
    return ok;
  };
  std::string ignored;
  if (!error) error = &ignored;
  return prefixed("sim", sim.IsValid(error)) && prefixed("controller", controller.IsValid(error)) &&
         prefixed("references", references.IsValid(error)) &&
         prefixed("recovery", recovery.IsValid(error)) && prefixed("dirt", dirt.IsValid(error)) &&
         prefixed("success", success.IsValid(error));
}

washing::WashControllerOptions EpisodeControllerOptions(const washing::WashControllerOptions& base,
                                                        const WashEpisodeSpec& spec) {
  washing::WashControllerOptions co = base;
  co.condition = spec.condition;
  co.controller.objective.p_constraint = spec.solver.p_constraint;
  co.controller.objective.p_max = spec.solver.p_max;
  if (spec.condition != washing::Condition::kNoBp) {
    if (spec.solver.horizon > 0) co.controller.objective.horizon = spec.solver.horizon;
    if (spec.solver.anchor_radius > 0) co.anchor_radius = spec.solver.anchor_radius;
  }
  return co;
}

std::string WashEpisodeSpec::Key() const {
  std::ostringstream os;
  os << robot::ToString(phase) << "/" << object << "/s" << seed << "/t" << training_seed << "/"
     << washing::ToString(condition) << "/" << solver.Label();
  return os.str();
}

namespace {

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

// The sponge hand's collision shape: a box ahead of the left tool point (SpongeGeometry).
washing::MovingArm SpongeArm(const washing::RecoveryOptions& o, double sponge_face) {
  washing::MovingArm m{Arm::kLeft, o.shape, true, Eigen::Isometry3d::Identity(),
                       Eigen::Vector3d(sponge_face / 2, 0.03, 0.03)};
  m.tool_to_object.translation() = Eigen::Vector3d(sponge_face / 2, 0, 0);
  return m;
}

}  // namespace

// Long on purpose (~200 lines): the simulator, the controller, the step observer, the
// recovery and the grading share one episode's locals (the sim, the attempt counter, the
// ground-truth series); split when a second backend (ROS) needs the same wiring.
WashEpisodeResult RunSimWashEpisode(const core::AutoregressiveModel& model,
                                    const WashEpisodeSpec& spec, const SimWashOptions& options,
                                    const std::vector<int>& frame_steps) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("wash episode: " + error);
  if (spec.phase != WashPhase::kRinse && spec.phase != WashPhase::kScrub)
    throw std::invalid_argument("wash episode: phase must be rinse or scrub");
  const auto t0 = std::chrono::steady_clock::now();
  WashEpisodeResult result;
  result.spec = spec;
  result.frame_steps = frame_steps;

  robot::Pr2Model pr2({.torso_lift = options.sim.torso_lift});
  robot::sim::SimOptions so = options.sim.sim;
  so.seed = spec.seed + options.sim.scene_seed_offset;
  so.object = spec.object;
  so.person.enabled = options.person;
  robot::sim::SimPr2 sim(pr2, so);
  sim.SetPhase(spec.phase);

  // The robot side.
  const washing::WashControllerOptions co = EpisodeControllerOptions(options.controller, spec);
  washing::OptimizerFactory make_optimizer;
  if (spec.condition != washing::Condition::kNoBp) {
    const SolverSpec solver = spec.solver;
    make_optimizer = [solver] { return solvers::MakeOptimizer(solver.name, solver.options); };
  }
  washing::LivePreprocessTransform transform(model);
  washing::WashController controller(model, co, make_optimizer, &transform);
  robot::JointState start;
  if (!sim.ReadJointState(&start, &error))
    throw std::runtime_error("wash episode: the simulator gave no joint state: " + error);
  const washing::SinkGeometry sink;  // the robot's map
  const washing::WorkspaceGeometry world(sink, washing::BasinDimensions{});
  washing::DirtSourceStats dirt_stats;
  const washing::DirtSource dirt = washing::CameraDirtSource(sim, options.dirt, &dirt_stats);

  // Ground truth beside the loop.
  int attempt = 0;
  bool dropped = false;
  std::vector<double> in_band, contact;
  const double band_low = so.surface.force_low, band_high = so.surface.force_high;
  const Arm optimised = spec.phase == WashPhase::kRinse ? Arm::kRight : Arm::kLeft;
  controller.set_step_observer([&](const washing::StepRecord& rec) {
    WashStepTrace t;
    t.attempt = attempt;
    t.step = rec.step;
    t.time = rec.time;
    t.p_pred = std::isfinite(rec.p_pred) ? rec.p_pred : 1.0;
    t.p_true = sim.AssistedBetween(rec.time, rec.time + co.period) ? 1.0 : 0.0;
    t.aborted = rec.aborted;
    t.u_sent = rec.u_sent;
    t.u_ref = rec.u_ref;
    t.u_decided = rec.u_decided;
    t.x = rec.x;
    t.refused = rec.refused;
    const int off = robot::kArmDof * static_cast<int>(optimised);  // right 0..6, left 7..13
    if (rec.has_target) t.u_error = (rec.u_sent - rec.u_ref).segment<robot::kArmDof>(off).norm();
    if (rec.x.size() > 0) {
      const core::Layout& layout = model.layout();
      const Eigen::VectorXd box = rec.x.segment(layout.s_obj().begin, 10);
      double sq = 0, pos = 0;
      for (int i = 0; i < 10; ++i) sq += std::pow(box[i] - rec.s_obj_ref[i], 2);
      for (int i = 0; i < 3; ++i) pos += std::pow(box[i] - rec.s_obj_ref[i], 2);
      t.s_obj_error = std::sqrt(sq);
      t.box_position_error = std::sqrt(pos);
    }
    if (robot::JointState js; sim.ReadJointState(&js)) t.effort = js.effort;
    t.sponge_force = sim.FeltSpongeForce();  // as the task is judged (0.1 s mean)
    if (spec.phase == WashPhase::kScrub) {
      in_band.push_back(t.sponge_force >= band_low && t.sponge_force <= band_high ? 1.0 : 0.0);
      contact.push_back(t.sponge_force > 0 ? 1.0 : 0.0);
    }
    result.trace.push_back(t);
    if (attempt == 0 &&
        std::find(frame_steps.begin(), frame_steps.end(), rec.step) != frame_steps.end()) {
      robot::RgbImage image;
      if (sim.GetCameraImage(&image)) {
        result.frames.push_back(std::move(image));
      } else {
        result.frame_steps.erase(
            std::find(result.frame_steps.begin(), result.frame_steps.end(), rec.step));
      }
    }
  });

  auto make_refs = [&](robot::Pr2Driver& driver) {
    return spec.phase == WashPhase::kRinse
               ? controller.MakeRinseReferences(driver, sink, options.references)
               : controller.MakeScrubReferences(driver, dirt, options.references);
  };
  washing::RecoveryOptions ro = options.recovery;
  ro.arm = Arm::kRight;  // the hand holding the dish
  ro.plan.seed = static_cast<unsigned int>(spec.seed % 1000000u) + 1;
  auto recover = [&](robot::Pr2Driver& driver) {
    dropped = dropped || !sim.holding();
    if (!sim.holding()) {
      result.recovery_messages.push_back("dish dropped: nothing to place");
      return false;
    }
    if (spec.phase == WashPhase::kRinse) {
      std::string why;
      washing::ShutFaucet(driver, sink, start.arm_position(Arm::kLeft), co.period,
                          options.references.faucet_move_steps, options.references.ik, &why);
      result.recovery_messages.push_back("faucet: " + why);
    }
    if (spec.phase == WashPhase::kScrub) {
      const washing::RecoveryReport r =
          washing::RetractArm(driver, SpongeArm(ro, options.references.sponge_face),
                              start.arm_position(Arm::kLeft), ro, world);
      result.recovery_messages.push_back("retract sponge: " + r.message);
      if (!r.ok) return false;
    }
    const washing::RecoveryReport r =
        washing::PlaceDishAndReturn(driver, ro, world, start.arm_position(Arm::kRight));
    result.recovery_messages.push_back("place and return: " + r.message);
    if (!r.ok) return false;
    // Handing the dish back: the simulator grasps it again at the start pose.
    sim.Reset(start.arm_position(Arm::kRight), start.arm_position(Arm::kLeft));
    sim.SetPhase(spec.phase);
    ++attempt;
    return true;
  };
  const washing::WashRunResult run = controller.RunWithRetries(sim, make_refs, recover);
  dropped = dropped || !sim.holding();

  // Grading.
  const robot::sim::SimMetrics m = sim.Metrics();
  robot::sim::TaskOutcome judged = robot::sim::JudgeOutcome(m, spec.phase, options.success.outcome);
  std::string failure = judged.Reasons();
  auto add_failure = [&failure](const std::string& why) {
    failure += (failure.empty() ? "" : "+") + why;
  };
  result.status = washing::ToString(run.status);
  if (run.status != washing::PhaseStatus::kCompleted) add_failure(result.status);
  if (dropped && !judged.near_drop) add_failure("dropped");
  if (m.diverged) add_failure("sim_diverged");
  const double dirt_removed = 1.0 - m.dirt_left;
  if (spec.phase == WashPhase::kScrub && dirt_removed < options.success.min_dirt_removed)
    add_failure("dirty");
  result.failure = failure;
  result.success = failure.empty();

  std::vector<double> p_pred, p_true, u_err, s_err, pos_err, decide_ms;
  int projections = 0, refusals = 0, clamps = 0, optimizer_failures = 0;
  for (const washing::PhaseResult& a : run.attempts) {
    projections += a.projections;
    refusals += a.refusals;
    clamps += a.driver_clamps;
    optimizer_failures += a.optimizer_failures;
    for (const washing::StepRecord& s : a.steps)
      if (!s.refused) decide_ms.push_back(1e3 * s.decide_seconds);
  }
  for (const WashStepTrace& t : result.trace) {
    p_pred.push_back(t.p_pred);
    p_true.push_back(t.p_true);
    if (!t.refused) {
      u_err.push_back(t.u_error);
      s_err.push_back(t.s_obj_error);
      pos_err.push_back(t.box_position_error);
    }
  }
  double max_p = 0;
  for (double p : p_pred) max_p = std::max(max_p, p);
  auto& x = result.metrics;
  x["steps"] = static_cast<double>(result.trace.size());
  x["assistance_share"] = Mean(p_true);
  x["pushes"] = static_cast<double>(sim.assistance().size());
  x["mean_p_pred"] = Mean(p_pred);
  x["max_p_pred"] = max_p;
  x["u_error"] = Mean(u_err);
  x["s_obj_error"] = Mean(s_err);
  x["box_position_error_m"] = Mean(pos_err);
  x["coverage"] = m.coverage;
  x["splash"] = m.splash;
  x["dish_displacement_m"] = m.dish_displacement;
  x["dirt_removed"] = dirt_removed;
  x["in_band_share"] = Mean(in_band);
  x["contact_share"] = Mean(contact);
  x["peak_force_n"] = m.max_sponge_force;
  x["dropped"] = dropped ? 1.0 : 0.0;
  x["sim_diverged"] = m.diverged ? 1.0 : 0.0;
  x["max_dish_speed"] = m.max_dish_speed;
  x["aborts"] = run.aborts;
  x["recoveries"] = run.recoveries;
  x["failed_recoveries"] = run.failed_recoveries;
  x["projections"] = projections;
  x["refusals"] = refusals;
  x["driver_clamps"] = clamps;
  x["optimizer_failures"] = optimizer_failures;
  x["detections"] = dirt_stats.calls;
  x["detections_found"] = dirt_stats.found;
  x["decide_ms"] = Mean(decide_ms);
  x["success"] = result.success ? 1.0 : 0.0;
  x["wall_seconds"] = core::SecondsSince(t0);
  for (auto& [name, value] : x)
    if (!std::isfinite(value)) value = 0.0;  // only an empty mean could be; none is expected
  return result;
}

namespace {

// Every step's p_pred and whether the person helped in it: the ablation grades the model's
// prediction against the person over all steps of a cell (AblationCell::auc).
nlohmann::json PStepsJson(const WashEpisodeResult& r) {
  nlohmann::json pred = nlohmann::json::array(), person = nlohmann::json::array();
  for (const WashStepTrace& t : r.trace) {
    pred.push_back(t.p_pred);
    person.push_back(t.p_true > 0.5 ? 1 : 0);
  }
  return {{"p_pred", pred}, {"person", person}};
}

}  // namespace

nlohmann::json WashEpisodeJson(const WashEpisodeResult& r) {
  nlohmann::json solver_options = nlohmann::json::object();
  for (const auto& [k, v] : r.spec.solver.options) solver_options[k] = v;
  return {{"key", r.spec.Key()},
          {"phase", robot::ToString(r.spec.phase)},
          {"object", r.spec.object},
          {"seed", r.spec.seed},
          {"training_seed", r.spec.training_seed},
          {"condition", washing::ToString(r.spec.condition)},
          {"solver", r.spec.solver.Label()},
          {"solver_name", r.spec.solver.name},
          {"solver_options", solver_options},
          {"success", r.success},
          {"status", r.status},
          {"failure", r.failure},
          {"recovery", r.recovery_messages},
          {"metrics", r.metrics},
          {"p_steps", PStepsJson(r)}};
}

std::string WashTraceCsv(const WashEpisodeResult& r) {
  std::ostringstream os;
  os << std::setprecision(6);
  os << "attempt,step,time,p_pred,p_true,u_error,s_obj_error,box_position_error,sponge_force,"
        "aborted,refused";
  for (int j = 0; j < robot::kNumArmJoints; ++j) os << ",effort" << j;
  for (int j = 0; j < robot::kNumArmJoints; ++j) os << ",u" << j;
  for (int j = 0; j < robot::kNumArmJoints; ++j) os << ",u_ref" << j;
  for (int j = 0; j < robot::kNumArmJoints; ++j) os << ",u_decided" << j;
  const int dim = core::Layout::Washing().dim();
  for (int j = 0; j < dim; ++j) os << ",x" << j;
  os << "\n";
  for (const WashStepTrace& t : r.trace) {
    os << t.attempt << "," << t.step << "," << t.time << "," << t.p_pred << "," << t.p_true << ","
       << t.u_error << "," << t.s_obj_error << "," << t.box_position_error << "," << t.sponge_force
       << "," << t.aborted << "," << t.refused;
    for (int j = 0; j < robot::kNumArmJoints; ++j) os << "," << t.effort[j];
    for (int j = 0; j < robot::kNumArmJoints; ++j) os << "," << t.u_sent[j];
    for (int j = 0; j < robot::kNumArmJoints; ++j) os << "," << t.u_ref[j];
    for (int j = 0; j < robot::kNumArmJoints; ++j) os << "," << t.u_decided[j];
    for (int j = 0; j < dim; ++j) os << "," << (j < t.x.size() ? t.x[j] : 0.0);
    os << "\n";
  }
  return os.str();
}

void RequireModelOfPhase(const core::AutoregressiveModel& model, robot::WashPhase phase,
                         const std::string& file) {
  const auto it = model.metadata().find("phase");
  // A model without a phase washed either phase without a word (hostile input, 2026-12-24);
  // every model robot prepare writes records its phase.
  if (it == model.metadata().end())
    throw std::runtime_error(file + ": the model records no phase (metadata 'phase', written by " +
                             "`assistopt robot prepare`): it cannot be checked to be a " +
                             robot::ToString(phase) + " model");
  if (it->second != robot::ToString(phase))
    throw std::runtime_error(file + ": the model was trained for the " + it->second +
                             " phase (metadata 'phase'), not for " + robot::ToString(phase));
  // Its preprocessing is re-applied at run time: a broken one is named with the file here,
  // not later as "model metadata ..." among several models (hostile input, 2026-12-24).
  try {
    washing::StoredPreprocessConfig(model);
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
}

}  // namespace assistopt::experiments
