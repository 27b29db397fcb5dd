#include "solvers/internal/dense_ma27.h"

#include <coin/HSLLoader.h>

#include <algorithm>
#include <cstddef>
#include <mutex>

// LAPACK (Fortran ABI; the trailing argument is the hidden length of the CHARACTER argument).
extern "C" {
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info, std::size_t uplo_len);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t uplo_len);
}

namespace assistopt::solvers::internal {
namespace {

// IW's layout after a factorization: [N, offset of the factor in A, the N pivot indices].
constexpr int kIwHeader = 2;

// A's layout: [the NZ input values | the N x N factor, column-major, lower | N of work].
long RealsNeeded(int n, int nz) { return static_cast<long>(nz) + static_cast<long>(n) * n + n; }
int IntegersNeeded(int n) { return n + kIwHeader; }

void ClearInfo(int* info) { std::fill(info, info + 20, 0); }

}  // namespace

extern "C" {

void assistopt_dense_ma27id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  icntl[0] = 6;  // MA27's default units; nothing is printed here either way
  icntl[1] = 6;
  cntl[0] = 0.1;  // MA27's default pivot tolerance (not used by Bunch-Kaufman)
}

void assistopt_dense_ma27ad(int* n, int* nz, const int* irn, const int* icn, int* /*iw*/,
                            int* /*liw*/, int* /*ikeep*/, int* /*iw1*/, int* nsteps, int* /*iflag*/,
                            int* /*icntl*/, double* /*cntl*/, int* info, double* ops) {
  ClearInfo(info);
  if (*n < 1 || *n > kDenseMa27MaxOrder) {
    info[0] = -1;
    info[1] = *n;
    return;
  }
  if (*nz < 0) {
    info[0] = -2;
    info[1] = *nz;
    return;
  }
  for (int k = 0; k < *nz; ++k) {
    if (irn[k] < 1 || irn[k] > *n || icn[k] < 1 || icn[k] > *n) {
      info[0] = 1;  // MA27: entries out of range (it would ignore them; Ipopt calls it an error)
      info[1] += 1;
    }
  }
  const long reals = RealsNeeded(*n, *nz);
  if (reals > 0x7fffffffL) {
    info[0] = -1;
    info[1] = *n;
    return;
  }
  info[4] = static_cast<int>(reals);
  info[5] = IntegersNeeded(*n);
  *nsteps = 1;
  *ops = static_cast<double>(*n) * *n * *n / 3.0;
}

void assistopt_dense_ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la,
                            int* iw, int* liw, int* /*ikeep*/, int* /*nsteps*/, int* maxfrt,
                            int* /*iw1*/, int* /*icntl*/, double* /*cntl*/, int* info) {
  ClearInfo(info);
  const int order = *n;
  if (order < 1 || order > kDenseMa27MaxOrder) {
    info[0] = -1;
    info[1] = order;
    return;
  }
  if (*liw < IntegersNeeded(order)) {
    info[0] = -3;
    info[1] = IntegersNeeded(order);
    return;
  }
  if (*la < RealsNeeded(order, *nz)) {
    info[0] = -4;
    info[1] = static_cast<int>(RealsNeeded(order, *nz));
    return;
  }
  double* factor = a + *nz;
  double* work = factor + static_cast<std::size_t>(order) * order;
  std::fill(factor, factor + static_cast<std::size_t>(order) * order, 0.0);
  for (int k = 0; k < *nz; ++k) {
    int i = irn[k] - 1, j = icn[k] - 1;
    if (i < 0 || i >= order || j < 0 || j >= order) continue;
    if (i < j) std::swap(i, j);  // the lower triangle: row >= column
    factor[i + static_cast<std::size_t>(j) * order] += a[k];
  }
  iw[0] = order;
  iw[1] = *nz;
  int* pivots = iw + kIwHeader;
  int lapack_info = 0;
  const int lwork = order;
  dsytrf_("L", &order, factor, &order, pivots, work, &lwork, &lapack_info, 1);
  *maxfrt = order;
  if (lapack_info < 0) {  // an argument LAPACK refused: a bug here, not in the matrix
    info[0] = -1;
    info[1] = lapack_info;
    return;
  }
  if (lapack_info > 0) {  // D(info, info) is exactly zero
    info[0] = 3;
    info[1] = lapack_info - 1;
    return;
  }
  // Inertia of D: a 1x1 block counts by its sign; a 2x2 block [a b; b c] has one negative
  // eigenvalue when its determinant is negative, two when positive with a negative trace.
  int negative = 0;
  for (int k = 0; k < order; ++k) {
    const double d = factor[k + static_cast<std::size_t>(k) * order];
    if (pivots[k] > 0) {
      if (d < 0.0) ++negative;
      continue;
    }
    const double off = factor[k + 1 + static_cast<std::size_t>(k) * order];
    const double next = factor[k + 1 + static_cast<std::size_t>(k + 1) * order];
    const double det = d * next - off * off;
    if (det < 0.0) {
      negative += 1;
    } else if (d + next < 0.0) {
      negative += 2;
    }
    ++k;  // the block's second row
  }
  info[14] = negative;
}

void assistopt_dense_ma27cd(int* n, double* a, int* /*la*/, int* iw, int* /*liw*/, double* /*w*/,
                            int* /*maxfrt*/, double* rhs, int* /*iw1*/, int* /*nsteps*/,
                            int* /*icntl*/, double* /*cntl*/) {
  const int order = *n, one = 1;
  int lapack_info = 0;
  dsytrs_("L", &order, &one, a + iw[1], &order, iw + kIwHeader, rhs, &order, &lapack_info, 1);
}

}  // extern "C"

void RegisterDenseMa27() {
  static std::once_flag once;
  std::call_once(once, [] {
    LSL_setMA27(&assistopt_dense_ma27ad, &assistopt_dense_ma27bd, &assistopt_dense_ma27cd,
                &assistopt_dense_ma27id);
  });
}

}  // namespace assistopt::solvers::internal
