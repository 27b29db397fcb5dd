// AVX-512 product kernels for the float training passes (issue 13) that add every sum in
// the order Eigen 3.4 adds it in this build (AVX2 + FMA packets): the same FMAs from the
// same zero, the same partial sums, the same reduction trees. A float sum depends on its
// order, and the committed results were trained by Eigen's products, so a kernel that
// summed in any other order would change the trained weights; these do not (tested bit
// for bit against Eigen, and a training run gives the same bytes). The same holds for the two
// element-wise steps at the end (ActivateGates, CellBackward): Eigen's own operations on the
// same values, 16 lanes at a time. Which of Eigen's products GCC fused into FMAs there was read
// from GCC 12's code; a compiler that contracts them otherwise makes Eigen's results differ from
// these (and from the committed models), and core_training_kernels_test says so.
//
// What the order is, as read from Eigen 3.4's GeneralBlockPanelKernel.h and
// GeneralMatrixVector.h:
//  - GEMM: the depth is cut into Eigen's blocks of kc (its cache heuristic, asked here);
//    each block's sum is added to C. Inside a block, rows in panels of 3 or 2 packets of 8
//    sum in one chain; rows in 1- and half-packet panels sum even and odd k apart (over
//    the first multiple of 8), then add the two, then the rest, for the columns in panels
//    of 4 (the last columns one at a time sum in one chain).
//  - Column-major GEMV: one chain per row over column blocks of all columns (16 or 4 from
//    128 columns), each added to the result.
//  - Row-major GEMV (A^T x): per row 8-lane chains over the packets, Eigen's reduction
//    tree, then the last 4 elements by scalar FMAs; an odd last row takes them as a half
//    packet with its own tree.
// AVX-512 only changes how many of those independent chains run side by side.
#pragma once

#include <Eigen/Core>

namespace assistopt::core::training_kernels {

// True when the kernels reproduce this build's Eigen (compiled for AVX2 + FMA without
// AVX-512) and the CPU has AVX-512F. Otherwise callers use Eigen's products.
bool Available();

// C = C + A B (assign: C = 0 + A B, Eigen's `=`), C m x n column-major (ldc), A m x k
// column-major (lda), B(k, j) = b[k * b_k_stride + j * b_j_stride]; Eigen's GEMM order.
// The last rows of a row block that is not a multiple of 4 (gebp's one-row kernel) are
// computed by Eigen as a product of those rows alone, where that gives the same sums (the
// same depth and column blocking; checked). Returns false, touching nothing, where it
// would not, where Eigen would not use its GEMM kernel at all (one row or column: GEMV;
// m + n + k < 20: coefficient by coefficient), or when neither stride of B is 1: the
// caller then runs Eigen's product.
bool GemmAdd(int m, int n, int k, const float* a, Eigen::Index lda, const float* b,
             Eigen::Index b_k_stride, Eigen::Index b_j_stride, float* c, Eigen::Index ldc,
             bool assign);

// c.col(j) += A x.col(j) for the n columns of x (x k x n, ldx; A m x k, lda; c ldc):
// Eigen's column-major GEMV order, one product per column as Eigen computes it. False (and
// nothing done) for m not a multiple of 4 (Eigen's scalar rows; 4 H always is).
bool GemvAdd(int m, int k, const float* a, Eigen::Index lda, const float* x, Eigen::Index ldx,
             int n, float* c, Eigen::Index ldc);

// c.col(j) = A^T x.col(j) (A k x m, lda; x k x n, ldx; c m x n, ldc): Eigen's row-major
// GEMV order. False (and nothing done) for m = 1 (Eigen's dot product) or k not a multiple
// of 4 (4 H in the LSTM always is: for other tails GCC compiled Eigen's scalar loop into a
// mix of FMAs and separate products that depends on the row; not copied).
bool GemvTransposed(int k, int m, const float* a, Eigen::Index lda, const float* x,
                    Eigen::Index ldx, int n, float* c, Eigen::Index ldc);

// The gate activations of one step's B columns in place (gates 4H x B, leading dimension 4H):
// sigma on rows [0, 2H) and [3H, 4H), tanh as 1 - 2 / (exp(2 z) + 1) on [2H, 3H), with the bits
// of LstmForward's Eigen expressions in this build: Eigen's packet exp where its slice traversal
// uses 8-float packets, libm's expf on the elements before each column's first 32-byte boundary
// and after its last full packet (the split follows the addresses, as Eigen's does). False (and
// nothing done) where the kernels are not this build's.
bool ActivateGates(int h, int batch, float* gates);

// The cell of one step's B columns from the activated gates (4H x B, leading dimension 4H), with
// LstmForward's bits in this build: c = f c_prev + i g (i g at t = 0: c_prev null), tanh_c =
// 1 - 2 / (exp(2 c) + 1) split between Eigen's packet exp and libm's expf as ActivateGates,
// hidden = o tanh_c; c, tanh_c and hidden H x B, contiguous. False (and nothing done) where the
// kernels are not this build's.
bool CellForward(int h, int batch, const float* gates, const float* c_prev, float* c, float* tanh_c,
                 float* hidden);

// The element-wise backward of one step's B columns (LstmBackward's CellBackwardEigen) with its
// bits in this build: d_h = d_hidden + d_h_next, d_c = d_h o (1 - tanh_c^2) + d_c_next, the
// gradient w.r.t. the four pre-activations (the forget rows 0 when c_prev is null), and
// d_c_next = d_c f (untouched when c_prev is null). Gates and d_gates: 4H x B (leading dimension
// 4H); the rest H x B, contiguous. False (and nothing done) where the kernels are not this
// build's.
bool CellBackward(int h, int batch, const float* gates, const float* c_prev, const float* tanh_c,
                  const float* d_hidden, const float* d_h_next, float* d_h, float* d_c,
                  float* d_c_next, float* d_gates);

}  // namespace assistopt::core::training_kernels
