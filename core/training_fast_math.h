// The element-wise part of a float training step, fused and through the inference path's
// vector tanh (core/float_kernels.h): the opt-in Precision::kFloatFast of the trainer.
//
// Why opt-in: the default float pass keeps the bits of the committed models (its products run
// through core/training_kernels.h in Eigen's own summation order, and its activations are
// Eigen's, whose exp is a packet polynomial for full packets and libm's expf for the rest).
// These functions compute sigma(z) = (1 + tanh(z / 2)) / 2 and tanh with one polynomial exp
// and rcp + Newton (relative error ~1e-7 per value), so a model trained with them has other
// bits. The backward is the same algebra as LstmBackward's, one pass per column instead of one
// Eigen expression per gate.
//
// Layout as in BasicLstmBatchWorkspace: each column of `gates` holds one sequence's 4H
// pre-activations (order i, f, g, o) and the B columns of a step are contiguous; the cell,
// tanh-cell and hidden blocks of a step are H x B, contiguous.
#pragma once

#include "core/float_kernels.h"

namespace assistopt::core::training_fast_math {

// Forward of one step for B columns: gates (4H x B) from pre-activations to activations in
// place; c = f * c_prev + i * g (c_prev null at t = 0), tanh_c = tanh(c), hidden = o * tanh_c.
// `kernel`: kAuto (the fastest this CPU has, AVX-512 where it runs) or kEigen / kAvx2 for
// the portable loops (the tests compare the two).
void CellForward(int hidden, int batch, float* gates, const float* c_prev, float* c, float* tanh_c,
                 float* h_out, InferenceKernel kernel = InferenceKernel::kAuto);

// Backward of one step for B columns, from the activations of the forward pass:
//   d_h = d_hidden + d_h_next (written to d_h),
//   d_c = d_h o (1 - tanh_c^2) + d_c_next,
//   d_gates = the gradient w.r.t. the four pre-activations (the forget rows 0 when c_prev is
//   null), d_c_next = d_c f (for the step before; untouched when c_prev is null).
void CellBackward(int hidden, int batch, const float* gates, const float* c_prev,
                  const float* tanh_c, const float* d_hidden, const float* d_h_next, float* d_h,
                  float* d_c_next, float* d_gates, InferenceKernel kernel = InferenceKernel::kAuto);

// Adam with bias correction in one pass over the n weights (c1, c2: 1 - beta^step):
//   m = b1 m + (1 - b1) g,  v = b2 v + (1 - b2) g^2,  w -= lr (m / c1) / (sqrt(v / c2) + eps).
void AdamUpdate(int n, float lr, float b1, float b2, float c1, float c2, float eps, const float* g,
                float* m, float* v, float* w, InferenceKernel kernel = InferenceKernel::kAuto);

}  // namespace assistopt::core::training_fast_math
