// Time per solve of every registered solver on the 39-dim washing objective
// (core::ControlObjective over a randomly initialised AutoregressiveModel,
// Layout::Washing(), hidden 39, seed 1; u = 14 joint angles per horizon step),
// at equal evaluation budgets, and nsgd (Algorithm 2, C_iter = 5) at H = 1, 5, 10.
//   assistopt_bench --benchmark_filter='Solve|Nsgd' --benchmark_min_time=0.1
// The numbers in solvers/README.md come from this file.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/control_objective.h"
#include "core/model.h"
#include "core/random.h"
#include "solvers/registry.h"

namespace assistopt {
namespace {

using SolverOptions = std::map<std::string, std::string>;

// A control step's objective: the model after a short random history, s_obj
// references set (as in the paper), u references at zero, p_ref = 0.
struct WashingScene {
  core::AutoregressiveModel model;
  std::unique_ptr<core::ControlObjective> objective;
  core::Box box;

  explicit WashingScene(int horizon, bool p_constraint = false)
      : model(core::Layout::Washing(), core::Normalizer(core::Layout::Washing().dim()), 39, 1) {
    const core::Layout& layout = model.layout();
    core::Rng rng(2);
    core::LstmState state = model.InitialState();
    Eigen::VectorXd x(layout.dim()), next;
    for (int t = 0; t < 5; ++t) {
      for (int i = 0; i < layout.dim(); ++i) x[i] = 0.5 * rng.Normal();
      x[layout.p_index()] = 0.0;
      core::LstmState out;
      model.Step(state, x, &out, &next);
      state = out;
    }
    core::ControlObjectiveOptions options;
    options.horizon = horizon;
    options.delta_window = false;
    options.p_constraint = p_constraint;
    options.p_max = 0.3;
    objective = std::make_unique<core::ControlObjective>(model, options);
    core::ControlReferences refs = core::ControlReferences::None(layout);
    for (int i = layout.s_obj().begin; i < layout.s_obj().end(); ++i) {
      refs.s[i] = 0.3;
      refs.s_mask[i] = true;
    }
    refs.u.setZero();
    refs.u_mask.setConstant(true);
    Eigen::VectorXd s(layout.s_dim());
    for (int i = 0; i < s.size(); ++i) s[i] = 0.5 * rng.Normal();
    objective->Reset(state, s, 0.0, refs);
    const int n = objective->NumParameters();
    box = {Eigen::VectorXd::Constant(n, -1.0), Eigen::VectorXd::Constant(n, 1.0)};
  }
};

void Solve(benchmark::State& state, const std::string& solver_name, const core::Budget& budget,
           int horizon, const SolverOptions& options = {}) {
  const WashingScene scene(horizon);
  auto solver = solvers::MakeOptimizer(solver_name, options);
  Eigen::VectorXd u;
  core::Summary s;
  double evaluations = 0, improvement = 0;
  for (auto _ : state) {
    u = Eigen::VectorXd::Constant(scene.objective->NumParameters(), 0.1);
    s = solver->Minimize(*scene.objective, scene.box, budget, &u);
    evaluations += s.evaluations;
    improvement += s.initial_cost - s.final_cost;
    benchmark::DoNotOptimize(u.data());
  }
  const double runs = static_cast<double>(state.iterations());
  state.counters["evals"] = evaluations / runs;
  state.counters["f_drop"] = improvement / runs;
  state.SetLabel(core::ToString(s.termination));
}

// Every registered solver at equal budgets of 10 and 50 objective evaluations (H = 1).
const bool kRegistered = [] {
  for (const auto& name : solvers::RegisteredSolverNames()) {
    for (const int evaluations : {10, 50}) {
      const core::Budget budget{.max_iterations = 0, .max_evaluations = evaluations};
      benchmark::RegisterBenchmark(
          ("BM_Solve/" + name + "/evals:" + std::to_string(evaluations)).c_str(),
          [name, budget](benchmark::State& st) { Solve(st, name, budget, 1); })
          ->Unit(benchmark::kMicrosecond);
    }
  }
  // Ipopt's settings against its per-solve cost (issue 13), 10 evaluations: the adapter's
  // default (the dense linear solver, the monotone barrier update), MUMPS with the adapter's
  // workspace (5 %) and with Ipopt's own (1000 %), and the adaptive barrier update (the
  // adapter's default until 2026-12-23: more linear solves per iteration, other iterates).
  const std::vector<std::pair<std::string, SolverOptions>> ipopt_settings = {
      {"default", {}},
      {"mumps", {{"linear_solver", "mumps"}}},
      {"mumps_mem_percent:1000", {{"linear_solver", "mumps"}, {"mumps_mem_percent", "1000"}}},
      {"adaptive", {{"mu_strategy", "adaptive"}}}};
  for (const auto& [label, options] : ipopt_settings) {
    benchmark::RegisterBenchmark(("BM_IpoptSettings/" + label).c_str(), [options = options](
                                                                            benchmark::State& st) {
      Solve(st, "ipopt", core::Budget{.max_iterations = 0, .max_evaluations = 10}, 1, options);
    })->Unit(benchmark::kMicrosecond);
  }
  // The paper's solver with its own budget, C_iter^test = 5, over horizons H = 1, 5, 10.
  for (const int horizon : {1, 5, 10}) {
    benchmark::RegisterBenchmark(("BM_NsgdHorizon/H:" + std::to_string(horizon)).c_str(),
                                 [horizon](benchmark::State& st) {
                                   Solve(st, "nsgd", core::Budget{.max_iterations = 5}, horizon);
                                 })
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace assistopt
