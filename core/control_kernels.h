// The element-wise step of the double LSTM cell (ControlObjective's rollout and LstmStep) in
// AVX-512 with the bits of its Eigen expressions in this build (AVX2 + FMA, 4-double packets),
// as core/training_kernels.h does for the float training pass: Eigen 3.4's pexp_double and its
// AVX pldexp on 8 lanes where Eigen's linear traversal uses packets, libm's exp on the elements
// before the first 32-byte boundary and after the last full packet (so the split follows each
// destination's address, as Eigen's does), and the products with the contractions GCC 12 made
// in them. Another compiler that contracts otherwise fails core_control_kernels_test.
#pragma once

namespace assistopt::core::control_kernels {

// True when the kernels reproduce this build's Eigen and the CPU has AVX-512F.
bool Available();

// One step from the pre-activations `gates` (4H, order i, f, g, o; activated in place):
//   gates[0, 2H) = sigma, gates[2H, 3H) = tanh as 1 - 2 / (exp(2 z) + 1), gates[3H, 4H) = sigma;
//   cell = f c_prev + i g; tanh_cell = tanh(cell); hidden = o tanh_cell.
// False (and nothing done) where Available() is false.
bool CellStep(int h, double* gates, const double* c_prev, double* cell, double* tanh_cell,
              double* hidden);

}  // namespace assistopt::core::control_kernels
