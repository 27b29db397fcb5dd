// Builds a core::Optimizer from a registry name and string options, so that YAML
// configs and sweeps can name solvers: `none` (no optimisation: the paper's No BP), `nsgd`,
// `nlopt:lbfgs`, `nlopt:mma`, `nlopt:slsqp`, `nlopt:bobyqa`, `nlopt:cobyla`, `ipopt`,
// `ceres:lbfgs`, `cem`.
//
//   auto solver = solvers::MakeOptimizer("nsgd", {{"epsilon", "0.02"}});
//   core::Summary s = solver->Minimize(f, box, budget, &u);
//
// String options are parsed strictly: an unknown solver, an unknown key or a
// value that does not parse or fails the options' IsValid throws
// std::invalid_argument naming it and listing what is valid.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/optimizer.h"

namespace assistopt::solvers {

// One documented option of a solver.
struct OptionDoc {
  std::string key;            // e.g. "epsilon"
  std::string default_value;  // as it would be written in a config, e.g. "0.01"
  std::string meaning;        // one line: meaning, units, source (paper symbol)
};

struct SolverInfo {
  std::string name;                  // registry name, e.g. "nlopt:slsqp"
  std::string description;           // one line
  std::string backend;               // "assistopt", "NLopt 2.7", "Ipopt 3.11", "Ceres 2.1"
  bool uses_gradient = true;         // calls Evaluate with a gradient
  bool honours_constraints = false;  // enforces c(u) <= 0; otherwise only reports it
  std::string bounds;                // how u_min <= u <= u_max is kept
  std::vector<OptionDoc> options;
  bool optimises = true;  // false only for `none`: one evaluation, no budget to use
};

// The solver registered under `name`, configured from `options` (key -> value).
// Throws std::invalid_argument on an unknown name, key or bad value.
std::unique_ptr<core::Optimizer> MakeOptimizer(
    const std::string& name, const std::map<std::string, std::string>& options = {});

// Every registered solver with its option docs, in registry order.
std::vector<SolverInfo> RegisteredSolvers();

// The names of RegisteredSolvers(), in the same order.
std::vector<std::string> RegisteredSolverNames();

}  // namespace assistopt::solvers
