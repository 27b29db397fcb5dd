#include "robot/washing/references.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace assistopt::robot::washing {
namespace {

Eigen::Isometry3d Pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = p;
  t.linear() = r;
  return t;
}

int Offset(Arm arm) { return 7 * static_cast<int>(arm); }

}  // namespace

bool ReferenceOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "ReferenceOptions: " + m;
    return false;
  };
  // Lengths on the scale of the sink (1e308 m was accepted: hostile input, 2026-12-24).
  if (!(below_spout > 0 && below_spout <= 1)) return fail("below_spout must be in (0, 1] m");
  if (!(sponge_face > 0 && sponge_face <= 0.5)) return fail("sponge_face must be in (0, 0.5] m");
  if (!(press >= -0.05 && press <= 0.05)) return fail("press must be in [-0.05, 0.05] m");
  if (redetect_every < 0 || redetect_every > 100000)
    return fail("redetect_every must be in [0, 100000] steps");
  if (approach_steps < 0 || approach_steps > 50) return fail("approach_steps must be in [0, 50]");
  if (!(approach_height >= 0 && approach_height <= 0.5))
    return fail("approach_height must be in [0, 0.5] m");
  if (faucet_move_steps < 1 || faucet_move_steps > 20)
    return fail("faucet_move_steps must be in [1, 20]");
  return ik.IsValid(error);
}

PhaseReferences::PhaseReferences(const Pr2Model& model, WashPhase phase, const JointState& start,
                                 const ObjectBox& box, int steps, const ReferenceOptions& options)
    : model_(&model), phase_(phase), steps_(steps), options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (steps < 1) throw std::invalid_argument("PhaseReferences: steps must be >= 1");
  const auto b = box.ToArray();
  bool finite = start.position.allFinite();
  for (double v : b) finite = finite && std::isfinite(v);
  if (!finite) throw std::invalid_argument("PhaseReferences: non-finite start state or box");
  s_obj_ref_ = b;
  box0_ = BoxPose(box);
  const core::Layout layout = core::Layout::Washing();
  refs_ = core::ControlReferences::None(layout);
  for (int i = 0; i < 10; ++i) {
    refs_.s[layout.s_obj().begin + i] = b[i];
    refs_.s_mask[layout.s_obj().begin + i] = true;
  }
  refs_.p = 0.0;
  optimized_ref_ = start.arm_position(optimized_arm());
  fixed_.assign(steps, start.arm_position(fixed_arm()));
}

PhaseReferences PhaseReferences::Rinse(const Pr2Model& model, const JointState& start,
                                       const ObjectBox& box, const SinkGeometry& sink, int steps,
                                       const ReferenceOptions& options) {
  PhaseReferences r(model, WashPhase::kRinse, start, box, steps, options);
  // Right hand: the dish centre under the spout, level, yawed as at the start.
  const ArmVector right0 = start.arm_position(Arm::kRight);
  const Eigen::Isometry3d tool_to_box =
      model.ForwardKinematics(Arm::kRight, right0).inverse() * r.box0_;
  const Eigen::Vector3d bx = r.box0_.linear().col(0);
  const double yaw0 = std::atan2(bx.y(), bx.x());
  const Eigen::Isometry3d box_target =
      Pose(sink.spout - Eigen::Vector3d(0, 0, options.below_spout),
           Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  r.target_point_ = sink.spout;
  r.SolveTarget(box_target * tool_to_box.inverse());
  // Left hand: the faucet trajectory of the initial trajectory (RunRinse), step by step.
  const FaucetPlan plan = PlanFaucet(model, start.arm_position(Arm::kLeft), sink, steps,
                                     options.faucet_move_steps, options.ik);
  r.fixed_ = plan.targets;
  r.faucet_on_step_ = plan.on_step;
  r.faucet_off_step_ = plan.off_step;
  r.ik_failures_ += plan.ik_failures;
  r.Update(0);
  return r;
}

PhaseReferences PhaseReferences::Scrub(const Pr2Model& model, const JointState& start,
                                       const ObjectBox& box, DirtSource dirt, int steps,
                                       const ReferenceOptions& options) {
  PhaseReferences r(model, WashPhase::kScrub, start, box, steps, options);
  r.dirt_ = std::move(dirt);
  r.Update(0);
  return r;
}

PhaseReferences PhaseReferences::Scrub(const Pr2Model& model, const JointState& start,
                                       const ObjectBox& box, const Eigen::Vector3d& dirt, int steps,
                                       const ReferenceOptions& options) {
  ReferenceOptions o = options;
  o.redetect_every = 0;
  return Scrub(
      model, start, box, [dirt]() -> std::optional<Eigen::Vector3d> { return dirt; }, steps, o);
}

void PhaseReferences::SolveTarget(const Eigen::Isometry3d& target) {
  tool_target_ = target;
  IkOptions ik = options_.ik;
  ik.seed = options_.ik.seed + static_cast<unsigned long long>(detections_);
  last_ik_ = SolveIk(*model_, optimized_arm(), target, optimized_ref_, ik);
  if (!last_ik_.ok()) ++ik_failures_;
  optimized_ref_ = last_ik_.q;
  has_target_ = true;
}

void PhaseReferences::Detect() {
  std::optional<Eigen::Vector3d> d = dirt_ ? dirt_() : std::nullopt;
  if (!d || !d->allFinite()) {
    ++missed_detections_;
    return;
  }
  ++detections_;
  if (target_point_ && has_target_ && (*target_point_ - *d).norm() < 1e-9) return;
  target_point_ = *d;
  const Eigen::Vector3d n = box0_.linear().col(2);
  const Eigen::Matrix3d sponge_down =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Isometry3d press =
      Pose(*d + n * (options_.sponge_face - options_.press), box0_.linear() * sponge_down);
  if (!has_approach_ && options_.approach_steps > 0) {
    // The approach first, warm-started at the start angles; the press then warm-starts there.
    SolveTarget(Pose(press.translation() + n * options_.approach_height, press.linear()));
    approach_ref_ = optimized_ref_;
    has_approach_ = true;
  }
  SolveTarget(press);
}

const core::ControlReferences& PhaseReferences::Update(int k) {
  if (phase_ == WashPhase::kScrub) {
    const bool due = k == 0 || (options_.redetect_every > 0 && k % options_.redetect_every == 0);
    if (due && k != last_detection_step_) {  // once per step, however often Update is called
      last_detection_step_ = k;
      Detect();
    }
  }
  // u_ref is indexed within u: 14 joints, right 0..6, left 7..13.
  const int opt = Offset(optimized_arm()), fix = Offset(fixed_arm());
  refs_.u.segment<kArmDof>(opt) = approaching(k) ? approach_ref_ : optimized_ref_;
  refs_.u_mask.segment<kArmDof>(opt).setConstant(has_target_);
  refs_.u.segment<kArmDof>(fix) = FixedTarget(k + 1);
  refs_.u_mask.segment<kArmDof>(fix).setConstant(true);
  return refs_;
}

const ArmVector& PhaseReferences::FixedTarget(int k) const {
  return fixed_[std::clamp(k, 0, steps_ - 1)];
}

std::optional<bool> PhaseReferences::FaucetAt(int k) const {
  if (phase_ != WashPhase::kRinse) return std::nullopt;
  if (k == faucet_on_step_ || k == faucet_on_step_ + 1) return true;
  if (k == faucet_off_step_ || k == faucet_off_step_ + 1) return false;
  return std::nullopt;
}

}  // namespace assistopt::robot::washing
