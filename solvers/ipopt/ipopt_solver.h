// ipopt: a thin TNLP adapter over Ipopt 3.11 (interior point, limited-memory
// Hessian). It honours the box and every inequality constraint c(u) <= 0 the
// objective declares, e.g. the assistance rate as a hard constraint
// p_pred(u) - p_max <= 0 instead of the BCE penalty (a formulation the paper
// does not have). Quiet (no banner, print_level 0).
//
// Linear solver: see IpoptOptions::linear_solver.
//
// Warm start: with warm_start = true, a solve whose dimensions match the
// previous solve's starts from that solve's multipliers (bound and constraint),
// which is what consecutive control steps want. The solver object then holds
// state: use one per control loop.
#pragma once

#include <memory>
#include <string>

#include "core/optimizer.h"

namespace assistopt::solvers {

struct IpoptOptions {
  double tolerance = 1e-8;             // Ipopt `tol`: scaled NLP error
  double constraint_tolerance = 1e-8;  // Ipopt `constr_viol_tol` (absolute)
  double acceptable_tolerance = 1e-6;  // Ipopt `acceptable_tol`
  int lbfgs_memory = 6;                // `limited_memory_max_history`
  // `mu_strategy`: "monotone" (Ipopt's own default, and this adapter's since 2026-12-23) or
  // "adaptive". Adaptive chooses each barrier parameter by a quality-function search, extra
  // linear solves and vector work in every iteration: 1.2 ms against 0.85 ms for a 10-evaluation
  // control step with 14 controls (BM_IpoptSettings, issue 13), with the same tables in the toy
  // game's solver rows (reach, avoid) and within their intervals in the washing ablation.
  std::string mu_strategy = "monotone";
  bool warm_start = false;      // reuse the previous solve's multipliers
  double warm_start_mu = 1e-4;  // `mu_init` on a warm start
  int print_level = 0;          // Ipopt's `print_level`, 0..12
  // Ipopt `mumps_mem_percent`: MUMPS' workspace beyond its own estimate, in percent.
  // Ipopt's default, 1000, allocates (and frees) ten times the estimate at every
  // factorization: a quarter of a 10-iteration solve of a 14-variable problem here. When
  // the workspace is short MUMPS says so and Ipopt raises the percentage and factorizes
  // again, so the iterates are the same (checked: identical results and f_drop).
  int mumps_mem_percent = 5;
  // Ipopt's linear solver: "dense" (the default: LAPACK's Bunch-Kaufman factorization behind
  // MA27's interface, solvers/internal/dense_ma27.h; for KKT systems up to 2000 rows, which a
  // control step's are by far; reentrant, so solves on different threads run at once) or
  // "mumps" (Debian's; sparse, any size, its global state serialises every solve in the
  // process behind one lock).
  std::string linear_solver = "dense";

  bool IsValid(std::string* error) const;
};

std::unique_ptr<core::Optimizer> MakeIpopt(const IpoptOptions& options = {});

}  // namespace assistopt::solvers
