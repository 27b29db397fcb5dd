// `assistopt solvers ...`: what the registry holds, and a quick check that a
// solver name plus options (as a config would write them) builds and runs.
//   assistopt solvers list
//   assistopt solvers check nlopt:slsqp -o ftol_rel=1e-8 -o xtol_rel=0
#include <CLI/CLI.hpp>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/cli.h"
#include "solvers/registry.h"
#include "solvers/testing/problems.h"

namespace assistopt::experiments {
namespace {

void PrintList() {
  for (const auto& info : solvers::RegisteredSolvers()) {
    std::cout << info.name << "  (" << info.backend << ")\n  " << info.description << "\n"
              << "  gradient: " << (info.uses_gradient ? "yes" : "no") << "   constraints: "
              << (info.honours_constraints ? "honoured" : "ignored (reported)")
              << "\n  bounds: " << info.bounds << "\n";
    for (const auto& o : info.options) {
      std::cout << "    " << o.key << " = " << o.default_value << "   " << o.meaning << "\n";
    }
    std::cout << "\n";
  }
}

std::map<std::string, std::string> ParseOptions(const std::vector<std::string>& pairs) {
  std::map<std::string, std::string> options;
  for (const auto& kv : pairs) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("option '" + kv + "' is not key=value");
    }
    options[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return options;
}

// Builds the solver and runs it on Rosenbrock (2 dims) and the constrained problem.
void Check(const std::string& name, const std::vector<std::string>& pairs, int max_evaluations) {
  auto solver = solvers::MakeOptimizer(name, ParseOptions(pairs));
  for (const auto& p :
       {solvers::testing::RosenbrockProblem(2), solvers::testing::AssistanceConstraintProblem()}) {
    Eigen::VectorXd u = p.start;
    const core::Summary s = solver->Minimize(
        *p.function, p.box, {.max_iterations = 0, .max_evaluations = max_evaluations}, &u);
    std::cout << name << " on " << p.name << ": " << core::ToString(s.termination) << " ("
              << s.message << ")\n  f " << s.initial_cost << " -> " << s.final_cost << " (optimum "
              << p.optimal_cost << "), constraint violation " << s.max_constraint_violation << ", "
              << s.iterations << " iterations, " << s.evaluations << " evaluations, "
              << s.seconds * 1e3 << " ms\n";
  }
}

void AddSolversCommands(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("solvers", "the control optimisers of the solver registry");
  cmd->require_subcommand(1);
  cmd->add_subcommand("list", "print every registered solver with its options and defaults")
      ->callback(PrintList);
  auto name = std::make_shared<std::string>();
  auto pairs = std::make_shared<std::vector<std::string>>();
  auto evaluations = std::make_shared<int>(2000);
  CLI::App* check = cmd->add_subcommand(
      "check", "build a solver from a name and options and run it on two test problems");
  check->add_option("name", *name, "registry name, e.g. nlopt:slsqp")->required();
  check->add_option("-o,--option", *pairs, "key=value, repeatable");
  // Bounded: 2^31 with nsgd (no stopping test of its own) ran for hours (hostile input).
  check->add_option("--max-evaluations", *evaluations, "evaluation budget per problem")
      ->check(CLI::Range(1, 1000000));
  check->callback([=] { Check(*name, *pairs, *evaluations); });
}

const bool kRegistered = RegisterCommands("solvers", AddSolversCommands);

}  // namespace
}  // namespace assistopt::experiments
