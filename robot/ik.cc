#include "robot/ik.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "core/message.h"
#include "core/random.h"

namespace assistopt::robot {
namespace {

Eigen::Vector3d RotationError(const Eigen::Matrix3d& r, const Eigen::Matrix3d& target) {
  const Eigen::AngleAxisd aa(r * target.transpose());
  return aa.angle() * aa.axis();
}

// Residual [w_p (p - p*); w_o log(R R*^T)] with the analytic Jacobian
// [w_p J_lin; w_o J_ang] (exact for the rotation part at zero error).
class ToolPoseCost final : public ceres::SizedCostFunction<6, kArmDof> {
 public:
  ToolPoseCost(const Pr2Model& model, Arm arm, const Eigen::Isometry3d& target, const IkOptions& o)
      : model_(model),
        arm_(arm),
        target_(target),
        wp_(o.position_weight),
        wo_(o.orientation_weight) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const ArmVector q = Eigen::Map<const ArmVector>(parameters[0]);
    if (!q.allFinite()) return false;
    const Eigen::Isometry3d t = model_.ForwardKinematics(arm_, q);
    Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
    r.head<3>() = wp_ * (t.translation() - target_.translation());
    r.tail<3>() = wo_ * RotationError(t.linear(), target_.linear());
    if (jacobians && jacobians[0]) {
      const ArmJacobian j = model_.Jacobian(arm_, q);
      Eigen::Map<Eigen::Matrix<double, 6, kArmDof, Eigen::RowMajor>> jac(jacobians[0]);
      jac.topRows<3>() = wp_ * j.topRows<3>();
      jac.bottomRows<3>() = wo_ * j.bottomRows<3>();
    }
    return true;
  }

 private:
  const Pr2Model& model_;
  Arm arm_;
  Eigen::Isometry3d target_;
  double wp_, wo_;
};

}  // namespace

const char* ToString(IkStatus status) {
  return status == IkStatus::kSuccess ? "success" : "unreachable";
}

bool IkOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(position_weight > 0))
    return fail("position_weight = " + core::NumberText(position_weight) + " must be > 0");
  if (!(orientation_weight >= 0))
    return fail("orientation_weight = " + core::NumberText(orientation_weight) + " must be >= 0");
  if (!(position_tolerance > 0))
    return fail("position_tolerance = " + core::NumberText(position_tolerance) + " must be > 0");
  if (!(orientation_tolerance > 0))
    return fail("orientation_tolerance = " + core::NumberText(orientation_tolerance) +
                " must be > 0");
  if (max_iterations < 1)
    return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
  if (!(warm_start_weight >= 0 && warm_start_weight <= 10))
    return fail("warm_start_weight = " + core::NumberText(warm_start_weight) +
                " is outside [0, 10]");
  if (max_restarts < 0)
    return fail("max_restarts = " + std::to_string(max_restarts) + " must be >= 0");
  return true;
}

IkResult SolveIk(const Pr2Model& model, Arm arm, const Eigen::Isometry3d& target,
                 const ArmVector& warm_start, const IkOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("IkOptions: " + error);
  if (!target.matrix().allFinite())
    throw std::invalid_argument("SolveIk: target pose is not finite");
  if (!warm_start.allFinite()) throw std::invalid_argument("SolveIk: warm start is not finite");
  const auto t0 = std::chrono::steady_clock::now();
  const JointLimits& lim = model.limits(arm);
  core::Rng rng(options.seed);

  IkResult best;
  double best_score = std::numeric_limits<double>::infinity();
  ArmVector start = model.ClampPosition(arm, warm_start);
  for (int attempt = 0; attempt <= options.max_restarts; ++attempt) {
    if (attempt > 0) {
      for (int i = 0; i < kArmDof; ++i) {
        start[i] =
            lim.continuous[i] ? rng.Uniform(-M_PI, M_PI) : rng.Uniform(lim.lower[i], lim.upper[i]);
      }
    }
    double q[kArmDof];
    for (int i = 0; i < kArmDof; ++i) q[i] = start[i];
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    // The tool-pose cost with the position limits (continuous joints unbounded).
    auto pose_problem = [&](ceres::Problem* problem) {
      problem->AddResidualBlock(new ToolPoseCost(model, arm, target, options), nullptr, q);
      for (int i = 0; i < kArmDof; ++i) {
        if (lim.continuous[i]) continue;
        problem->SetParameterLowerBound(q, i, lim.lower[i]);
        problem->SetParameterUpperBound(q, i, lim.upper[i]);
      }
    };
    ceres::Problem problem(problem_options);
    pose_problem(&problem);
    if (options.warm_start_weight > 0) {
      // The prior is on the caller's warm start (also for random restarts: a restart
      // may find another branch, but the nearest point of that branch).
      problem.AddResidualBlock(
          new ceres::NormalPrior(
              options.warm_start_weight * ceres::Matrix::Identity(kArmDof, kArmDof),
              ceres::Vector(model.ClampPosition(arm, warm_start))),
          nullptr, q);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-14;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-12;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (options.warm_start_weight > 0) {
      // The prior chose the branch; a second solve without it, from there, meets the
      // tolerance (with it the pose is off by about w^2 |q - q_warm| / |J|).
      ceres::Problem polish(problem_options);
      pose_problem(&polish);
      ceres::Solver::Summary polished;
      ceres::Solve(so, &polish, &polished);
      best.iterations += static_cast<int>(polished.iterations.size());
    }

    ArmVector sol = Eigen::Map<ArmVector>(q);
    sol = model.ClampPosition(arm, model.UnwrapNear(arm, sol, warm_start));
    const Eigen::Isometry3d t = model.ForwardKinematics(arm, sol);
    const double pe = (t.translation() - target.translation()).norm();
    const double oe = RotationError(t.linear(), target.linear()).norm();
    const double score =
        pe / options.position_tolerance +
        (options.orientation_weight > 0 ? oe / options.orientation_tolerance : 0.0);
    best.iterations += static_cast<int>(summary.iterations.size());
    best.starts = attempt + 1;
    if (score < best_score) {
      best_score = score;
      best.q = sol;
      best.position_error = pe;
      best.orientation_error = oe;
    }
    const bool ok = pe <= options.position_tolerance &&
                    (options.orientation_weight == 0 || oe <= options.orientation_tolerance);
    if (ok) {
      best.status = IkStatus::kSuccess;
      break;
    }
  }
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (best.status != IkStatus::kSuccess) {
    best.message = std::string(ArmName(arm)) + " arm: target unreachable after " +
                   std::to_string(best.starts) + " starts (best position error " +
                   core::NumberText(best.position_error) + " m, orientation error " +
                   core::NumberText(best.orientation_error) + " rad)";
  } else {
    best.message = "converged";
  }
  return best;
}

}  // namespace assistopt::robot
