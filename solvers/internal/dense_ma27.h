// A dense symmetric-indefinite linear solver for Ipopt behind MA27's interface.
//
// Why: Debian's Ipopt 3.11 ships MUMPS as its only linear solver, and for the control step's
// KKT systems (a few dozen rows) MUMPS' fixed costs dominate a solve: per factorization it
// walks its own instance structure by string comparisons (MUMPS 5.5's save/restore
// bookkeeping: ~30% of a solve in perf), and it keeps global Fortran state, so every solve in
// the process had to be serialised. Ipopt's linear-solver loader accepts MA27 routines at run
// time (HSLLoader.h: LSL_setMA27); these are MA27's four entry points implemented over
// LAPACK's Bunch-Kaufman factorization (dsytrf / dsytrs), which keeps every byte of its state
// in the arrays Ipopt passes (reentrant: solves may run on many threads at once).
//
// Contract kept (Ipopt's Ma27TSolverInterface reads exactly these): the matrix arrives as
// 1-based triplets of one triangle, duplicates summed; INFO(1) = 0 on success, -3 / -4 with
// the needed LIW / LA in INFO(2) when a workspace is short, 3 for a singular matrix (an exact
// zero pivot, as MA27 with its default CNTL(3) = 0); INFO(15) = the number of negative
// eigenvalues (from D's 1x1 and 2x2 blocks, Sylvester's law of inertia). Pivot tolerance
// CNTL(1) has no counterpart in Bunch-Kaufman's fixed threshold and is ignored. Dense:
// order N <= kDenseMa27MaxOrder (refused with INFO(1) = -1 above it).
#pragma once

namespace assistopt::solvers::internal {

inline constexpr int kDenseMa27MaxOrder = 2000;

// Hands the routines to Ipopt's loader (once per process; later calls do nothing). After it,
// Ipopt's `linear_solver ma27` uses them.
void RegisterDenseMa27();

// The entry points themselves (MA27's Fortran calling convention), for the tests.
extern "C" {
void assistopt_dense_ma27id(int* icntl, double* cntl);
void assistopt_dense_ma27ad(int* n, int* nz, const int* irn, const int* icn, int* iw, int* liw,
                            int* ikeep, int* iw1, int* nsteps, int* iflag, int* icntl, double* cntl,
                            int* info, double* ops);
void assistopt_dense_ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la,
                            int* iw, int* liw, int* ikeep, int* nsteps, int* maxfrt, int* iw1,
                            int* icntl, double* cntl, int* info);
void assistopt_dense_ma27cd(int* n, double* a, int* la, int* iw, int* liw, double* w, int* maxfrt,
                            double* rhs, int* iw1, int* nsteps, int* icntl, double* cntl);
}

}  // namespace assistopt::solvers::internal
