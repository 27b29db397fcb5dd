#include "solvers/registry.h"

#include <functional>
#include <sstream>
#include <stdexcept>

#include "core/no_optimizer.h"
#include "solvers/cem/cem.h"
#include "solvers/ceres/ceres_solver.h"
#include "solvers/internal/option_table.h"
#include "solvers/ipopt/ipopt_solver.h"
#include "solvers/nlopt/nlopt_solver.h"
#include "solvers/nsgd/nsgd.h"

namespace assistopt::solvers {
namespace {

using Options = std::map<std::string, std::string>;
using internal::OptionTable;

const OptionTable<NsgdOptions>& NsgdTable() {
  static const auto* table =
      &(*new OptionTable<NsgdOptions>())
           .Add("epsilon", &NsgdOptions::epsilon,
                "step length epsilon of Algorithm 2 (units of u; not given in the paper)")
           .Add("iterations", &NsgdOptions::iterations,
                "C_iter^test steps; 0 = Budget::max_iterations (paper: 5)")
           .Add("return_best", &NsgdOptions::return_best,
                "return the best evaluated iterate instead of the last (paper: last)")
           .Add("gradient_tolerance", &NsgdOptions::gradient_tolerance,
                "stop (converged) when ||g|| <= this");
  return *table;
}

const OptionTable<NloptOptions>& NloptTable() {
  static const auto* table =
      &(*new OptionTable<NloptOptions>())
           .Add("ftol_rel", &NloptOptions::ftol_rel, "relative function tolerance (0 = off)")
           .Add("ftol_abs", &NloptOptions::ftol_abs, "absolute function tolerance (0 = off)")
           .Add("xtol_rel", &NloptOptions::xtol_rel, "relative step tolerance (0 = off)")
           .Add("initial_step", &NloptOptions::initial_step,
                "derivative-free initial step, units of u (0 = NLopt's choice)")
           .Add("lbfgs_memory", &NloptOptions::lbfgs_memory,
                "stored quasi-Newton updates (0 = NLopt's default)")
           .Add("constraint_tolerance", &NloptOptions::constraint_tolerance,
                "c_i(u) <= tol counts as feasible");
  return *table;
}

const OptionTable<IpoptOptions>& IpoptTable() {
  static const auto* table =
      &(*new OptionTable<IpoptOptions>())
           .Add("tolerance", &IpoptOptions::tolerance, "Ipopt tol (scaled NLP error)")
           .Add("constraint_tolerance", &IpoptOptions::constraint_tolerance,
                "Ipopt constr_viol_tol (absolute)")
           .Add("acceptable_tolerance", &IpoptOptions::acceptable_tolerance, "Ipopt acceptable_tol")
           .Add("lbfgs_memory", &IpoptOptions::lbfgs_memory, "Ipopt limited_memory_max_history")
           .Add("mu_strategy", &IpoptOptions::mu_strategy,
                "Ipopt mu_strategy: adaptive or monotone")
           .Add("warm_start", &IpoptOptions::warm_start,
                "start from the previous solve's multipliers")
           .Add("warm_start_mu", &IpoptOptions::warm_start_mu, "Ipopt mu_init on a warm start")
           .Add("print_level", &IpoptOptions::print_level, "Ipopt print_level, 0..12 (0 = quiet)")
           .Add("mumps_mem_percent", &IpoptOptions::mumps_mem_percent,
                "Ipopt mumps_mem_percent (MUMPS workspace beyond its estimate, %; Ipopt's default "
                "1000)")
           .Add("linear_solver", &IpoptOptions::linear_solver,
                "dense (LAPACK Bunch-Kaufman behind MA27's interface, reentrant) or mumps");
  return *table;
}

const OptionTable<CeresOptions>& CeresTable() {
  static const auto* table =
      &(*new OptionTable<CeresOptions>())
           .Add("lbfgs_rank", &CeresOptions::lbfgs_rank, "max_lbfgs_rank")
           .Add("function_tolerance", &CeresOptions::function_tolerance,
                "relative function change for convergence")
           .Add("gradient_tolerance", &CeresOptions::gradient_tolerance,
                "gradient max-norm (in z) for convergence")
           .Add("parameter_tolerance", &CeresOptions::parameter_tolerance,
                "relative step (in z) for convergence")
           .Add("boundary_margin", &CeresOptions::boundary_margin,
                "a start on a bound is moved this far inside (fraction of half-width)");
  return *table;
}

const OptionTable<CemOptions>& CemTable() {
  static const auto* table =
      &(*new OptionTable<CemOptions>())
           .Add("population", &CemOptions::population, "samples per iteration")
           .Add("elites", &CemOptions::elites, "lowest-cost samples refitted to")
           .Add("iterations", &CemOptions::iterations, "iterations; 0 = Budget::max_iterations")
           .Add("initial_std", &CemOptions::initial_std,
                "initial std as a fraction of the box width")
           .Add("min_std", &CemOptions::min_std,
                "converged when every std is below this (units of u)")
           .Add("smoothing", &CemOptions::smoothing, "momentum of mean and std, in [0, 1)")
           .Add("include_mean", &CemOptions::include_mean, "sample 0 of each iteration is the mean")
           .Add("seed", &CemOptions::seed, "random seed");
  return *table;
}

struct Entry {
  SolverInfo info;
  std::function<std::unique_ptr<core::Optimizer>(const Options&)> make;
};

Entry NloptEntry(NloptAlgorithm algorithm, std::string description, bool gradient,
                 bool constraints) {
  const std::string name = std::string("nlopt:") + ToString(algorithm);
  return {{name, std::move(description), "NLopt 2.7", gradient, constraints,
           "native (NLopt keeps iterates in the box); result clamped", NloptTable().Docs()},
          [name, algorithm](const Options& o) {
            NloptOptions base;
            base.algorithm = algorithm;
            return MakeNlopt(NloptTable().Parse(name, o, base));
          }};
}

const std::vector<Entry>& Entries() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e;
    e.push_back({{"none",
                  "no optimisation (the paper's No BP): the start point, projected into the box",
                  "assistopt",
                  false,
                  false,
                  "projection of the start point",
                  {},
                  /*optimises=*/false},
                 [](const Options& o) -> std::unique_ptr<core::Optimizer> {
                   if (!o.empty())
                     throw std::invalid_argument("solver 'none' takes no options, got '" +
                                                 o.begin()->first + "'");
                   return std::make_unique<core::NoOptimizer>();
                 }});
    e.push_back(
        {{"nsgd", "the paper's Algorithm 2: normalised gradient steps u -= eps g/|g|, clipped",
          "assistopt", true, false, "projection (clip) after every step", NsgdTable().Docs()},
         [](const Options& o) { return MakeNsgd(NsgdTable().Parse("nsgd", o)); }});
    e.push_back(NloptEntry(NloptAlgorithm::kLbfgs, "NLopt L-BFGS (Luksan), bound-constrained", true,
                           false));
    e.push_back(NloptEntry(NloptAlgorithm::kMma,
                           "NLopt MMA (Svanberg), bounds and inequality constraints", true, true));
    e.push_back(NloptEntry(NloptAlgorithm::kSlsqp,
                           "NLopt SLSQP (Kraft), bounds and inequality constraints", true, true));
    e.push_back(NloptEntry(NloptAlgorithm::kBobyqa,
                           "NLopt BOBYQA (Powell), derivative-free, bounds", false, false));
    e.push_back(NloptEntry(NloptAlgorithm::kCobyla,
                           "NLopt COBYLA (Powell), derivative-free, bounds and constraints", false,
                           true));
    e.push_back({{"ipopt",
                  "Ipopt interior point, limited-memory Hessian, bounds and inequality constraints",
                  "Ipopt 3.11", true, true,
                  "native (interior point; bound_relax_factor 1e-8, evaluations projected)",
                  IpoptTable().Docs()},
                 [](const Options& o) { return MakeIpopt(IpoptTable().Parse("ipopt", o)); }});
    e.push_back({{"ceres:lbfgs", "Ceres GradientProblemSolver, L-BFGS line search", "Ceres 2.1",
                  true, false, "smooth change of variables u = c + r sin(z)", CeresTable().Docs()},
                 [](const Options& o) { return MakeCeres(CeresTable().Parse("ceres:lbfgs", o)); }});
    e.push_back({{"cem", "cross-entropy method (sampling, gradient-free), seeded", "assistopt",
                  false, false, "samples clipped to the box", CemTable().Docs()},
                 [](const Options& o) { return MakeCem(CemTable().Parse("cem", o)); }});
    return e;
  }();
  return entries;
}

}  // namespace

std::unique_ptr<core::Optimizer> MakeOptimizer(const std::string& name, const Options& options) {
  for (const auto& entry : Entries()) {
    if (entry.info.name == name) return entry.make(options);
  }
  std::ostringstream os;
  os << "unknown solver '" << name << "' (registered:";
  const auto& entries = Entries();
  for (size_t i = 0; i < entries.size(); ++i) os << (i ? ", " : " ") << entries[i].info.name;
  os << ")";
  throw std::invalid_argument(os.str());
}

std::vector<SolverInfo> RegisteredSolvers() {
  std::vector<SolverInfo> infos;
  for (const auto& entry : Entries()) infos.push_back(entry.info);
  return infos;
}

std::vector<std::string> RegisteredSolverNames() {
  std::vector<std::string> names;
  for (const auto& entry : Entries()) names.push_back(entry.info.name);
  return names;
}

}  // namespace assistopt::solvers
