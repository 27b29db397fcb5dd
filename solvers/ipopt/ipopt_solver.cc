#include "solvers/ipopt/ipopt_solver.h"

#include <algorithm>
#include <cmath>
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "solvers/internal/dense_ma27.h"
#include "solvers/internal/guarded_problem.h"

namespace assistopt::solvers {

bool IpoptOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(tolerance > 0.0)) return fail("tolerance must be > 0");
  if (!(constraint_tolerance > 0.0)) return fail("constraint_tolerance must be > 0");
  if (!(acceptable_tolerance > 0.0)) return fail("acceptable_tolerance must be > 0");
  if (lbfgs_memory < 1) return fail("lbfgs_memory must be >= 1");
  if (mu_strategy != "adaptive" && mu_strategy != "monotone") {
    return fail("mu_strategy must be 'adaptive' or 'monotone'");
  }
  if (!(warm_start_mu > 0.0)) return fail("warm_start_mu must be > 0");
  if (print_level < 0 || print_level > 12) return fail("print_level must be in [0, 12]");
  if (mumps_mem_percent < 0 || mumps_mem_percent > 100000)
    return fail("mumps_mem_percent must be in [0, 100000]");
  if (linear_solver != "dense" && linear_solver != "mumps")
    return fail("linear_solver must be 'dense' or 'mumps'");
  return true;
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr Number kInfinity = 1e20;  // Ipopt's default nlp_*_bound_inf is +-1e19

// Multipliers kept between solves for the warm start.
struct WarmState {
  int n = -1;
  int m = -1;
  std::vector<Number> z_lower, z_upper, lambda;
};

class Nlp final : public Ipopt::TNLP {
 public:
  Nlp(internal::GuardedProblem* guard, WarmState* warm, bool use_warm)
      : guard_(guard), warm_(warm), use_warm_(use_warm) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = guard_->n();
    m = guard_->m();
    nnz_jac_g = n * m;
    nnz_h_lag = 0;  // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    const core::Box& box = guard_->box();
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::max(box.lower[i], -kInfinity);
      x_u[i] = std::min(box.upper[i], kInfinity);
    }
    for (Index j = 0; j < m; ++j) {
      g_l[j] = -kInfinity;
      g_u[j] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy_n(guard_->start().data(), n, x);
    const bool have = use_warm_ && warm_->n == n && warm_->m == m;
    if (init_z) {
      if (!have) return false;
      std::copy_n(warm_->z_lower.data(), n, z_L);
      std::copy_n(warm_->z_upper.data(), n, z_U);
    }
    if (init_lambda) {
      if (!have) return false;
      std::copy_n(warm_->lambda.data(), m, lambda);
    }
    return true;
  }

  bool eval_f(Index /*n*/, const Number* x, bool /*new_x*/, Number& obj_value) override {
    // Value and gradient together: Ipopt asks for the gradient at every accepted
    // point, and the guard's cache then answers eval_grad_f for free.
    gradient_.resize(guard_->n());
    return guard_->Evaluate(x, &obj_value, gradient_.data());
  }

  bool eval_grad_f(Index n, const Number* x, bool /*new_x*/, Number* grad_f) override {
    double cost = 0.0;
    gradient_.resize(n);
    if (!guard_->Evaluate(x, &cost, gradient_.data())) return false;
    std::copy_n(gradient_.data(), n, grad_f);
    return true;
  }

  bool eval_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Number* g) override {
    return guard_->Constraints(x, g, nullptr);
  }

  bool eval_jac_g(Index n, const Number* x, bool /*new_x*/, Index m, Index /*nele_jac*/,
                  Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index j = 0; j < m; ++j) {
        for (Index i = 0; i < n; ++i) {
          iRow[j * n + i] = j;
          jCol[j * n + i] = i;
        }
      }
      return true;
    }
    constraints_.resize(m);
    return guard_->Constraints(x, constraints_.data(), values);
  }

  bool intermediate_callback(Ipopt::AlgorithmMode /*mode*/, Index iter, Number /*obj_value*/,
                             Number /*inf_pr*/, Number /*inf_du*/, Number /*mu*/, Number /*d_norm*/,
                             Number /*regularization_size*/, Number /*alpha_du*/,
                             Number /*alpha_pr*/, Index /*ls_trials*/,
                             const Ipopt::IpoptData* /*ip_data*/,
                             Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    guard_->SetIterations(iter);
    return !guard_->StopRequested();
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* /*x*/,
                         const Number* z_L, const Number* z_U, Index m, const Number* /*g*/,
                         const Number* lambda, Number /*obj_value*/,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    status_ = status;
    // Keep the multipliers of a run that ended at a usable point.
    if (status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT ||
        status == Ipopt::MAXITER_EXCEEDED || status == Ipopt::CPUTIME_EXCEEDED) {
      warm_->n = n;
      warm_->m = m;
      warm_->z_lower.assign(z_L, z_L + n);
      warm_->z_upper.assign(z_U, z_U + n);
      warm_->lambda.assign(lambda, lambda + m);
    }
  }

  Ipopt::SolverReturn status() const { return status_; }

 private:
  internal::GuardedProblem* guard_;
  WarmState* warm_;
  bool use_warm_;
  std::vector<Number> gradient_, constraints_;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
};

core::Termination Map(Ipopt::ApplicationReturnStatus status, std::string* message) {
  using core::Termination;
  switch (status) {
    case Ipopt::Solve_Succeeded:
      *message = "Ipopt: optimal solution found";
      return Termination::kConverged;
    case Ipopt::Solved_To_Acceptable_Level:
      *message = "Ipopt: solved to acceptable level";
      return Termination::kConverged;
    case Ipopt::Feasible_Point_Found:
      *message = "Ipopt: feasible point found";
      return Termination::kConverged;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      *message = "Ipopt: search direction becomes too small";
      return Termination::kConverged;
    case Ipopt::Infeasible_Problem_Detected:
      *message = "Ipopt: infeasible problem detected";
      return Termination::kInfeasible;
    case Ipopt::Diverging_Iterates:
      *message = "Ipopt: diverging iterates";
      return Termination::kNumericalFailure;
    case Ipopt::User_Requested_Stop:
      *message = "Ipopt: user requested stop";
      return Termination::kBackendFailure;
    case Ipopt::Maximum_Iterations_Exceeded:
      *message = "Ipopt: maximum iterations exceeded";
      return Termination::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      *message = "Ipopt: maximum CPU time exceeded";
      return Termination::kTimeLimit;
    case Ipopt::Restoration_Failed:
      *message = "Ipopt: restoration failed";
      return Termination::kBackendFailure;
    case Ipopt::Error_In_Step_Computation:
      *message = "Ipopt: error in step computation";
      return Termination::kBackendFailure;
    case Ipopt::Invalid_Number_Detected:
      *message = "Ipopt: invalid number detected";
      return Termination::kNumericalFailure;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      *message = "Ipopt: not enough degrees of freedom";
      return Termination::kBackendFailure;
    case Ipopt::Invalid_Problem_Definition:
      *message = "Ipopt: invalid problem definition";
      return Termination::kBackendFailure;
    case Ipopt::Invalid_Option:
      *message = "Ipopt: invalid option";
      return Termination::kBackendFailure;
    default:
      *message = "Ipopt: return status " + std::to_string(static_cast<int>(status));
      return Termination::kBackendFailure;
  }
}

// Ipopt's linear solver MUMPS keeps global Fortran state: two solves at once crash
// ("PB allocation in DMUMPS_LOAD_INIT"). The adapter serialises every MUMPS solve, and every
// application's creation and destruction, through this one process-wide lock, so callers may
// use Ipopt from any number of threads (each with its own IpoptSolver) without knowing the
// quirk. Solves with the dense solver (reentrant) run without it.
std::mutex& IpoptLock() {
  static std::mutex lock;
  return lock;
}

class IpoptSolver final : public core::Optimizer {
 public:
  explicit IpoptSolver(const IpoptOptions& options) : options_(options) {
    std::string error;
    if (!options_.IsValid(&error)) throw std::invalid_argument("ipopt: " + error);
    const std::lock_guard<std::mutex> hold(IpoptLock());
    app_ = IpoptApplicationFactory();
    auto o = app_->Options();
    o->SetStringValue("sb", "yes");
    o->SetIntegerValue("print_level", options_.print_level);
    if (app_->Initialize("") != Ipopt::Solve_Succeeded) {  // "" = read no ipopt.opt
      throw std::runtime_error("ipopt: IpoptApplication::Initialize failed");
    }
    o->SetStringValue("hessian_approximation", "limited-memory");
    o->SetIntegerValue("limited_memory_max_history", options_.lbfgs_memory);
    o->SetNumericValue("tol", options_.tolerance);
    o->SetNumericValue("constr_viol_tol", options_.constraint_tolerance);
    o->SetNumericValue("acceptable_tol", options_.acceptable_tolerance);
    o->SetStringValue("mu_strategy", options_.mu_strategy);
    if (options_.linear_solver == "dense") {
      internal::RegisterDenseMa27();
      o->SetStringValue("linear_solver", "ma27");  // the dense routines, through the loader
    } else {
      o->SetStringValue("linear_solver", "mumps");
      o->SetIntegerValue("mumps_mem_percent", options_.mumps_mem_percent);
    }
    o->SetNumericValue("nlp_lower_bound_inf", -0.5 * kInfinity);
    o->SetNumericValue("nlp_upper_bound_inf", 0.5 * kInfinity);
  }

  ~IpoptSolver() override {
    const std::lock_guard<std::mutex> hold(IpoptLock());  // frees MUMPS' state too
    app_ = nullptr;
  }

  std::string Name() const override { return "ipopt"; }

  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget& budget, Eigen::VectorXd* u) override {
    internal::GuardedProblem guard("ipopt", f, box, budget, u,
                                   {.needs_gradient = true,
                                    .honours_constraints = true,
                                    .needs_constraint_jacobian = true,
                                    .on_iteration = iteration_callback()});
    auto o = app_->Options();
    o->SetIntegerValue("max_iter", budget.max_iterations > 0 ? budget.max_iterations : 3000);
    o->SetNumericValue("max_cpu_time", budget.max_seconds > 0.0 ? budget.max_seconds : 1e6);
    const bool warm = options_.warm_start && warm_.n == guard.n() && warm_.m == guard.m();
    o->SetStringValue("warm_start_init_point", warm ? "yes" : "no");
    o->SetNumericValue("mu_init", warm ? options_.warm_start_mu : 0.1);

    Ipopt::SmartPtr<Nlp> nlp = new Nlp(&guard, &warm_, warm);
    Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
    std::string message;
    try {
      std::unique_lock<std::mutex> hold(IpoptLock(), std::defer_lock);
      if (options_.linear_solver == "mumps") hold.lock();
      status = app_->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
    } catch (const std::exception& e) {
      message = std::string("Ipopt threw: ") + e.what();
    } catch (...) {
      message = "Ipopt threw an unknown exception";
    }
    std::string mapped;
    core::Termination termination = Map(status, &mapped);
    if (message.empty()) message = mapped;
    return guard.Finish(termination, message, u);
  }

 private:
  IpoptOptions options_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  WarmState warm_;
};

}  // namespace

std::unique_ptr<core::Optimizer> MakeIpopt(const IpoptOptions& options) {
  return std::make_unique<IpoptSolver>(options);
}

}  // namespace assistopt::solvers
