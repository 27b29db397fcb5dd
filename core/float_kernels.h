// Float kernels shared by the inference step (core/inference_lstm.h) and the control
// objective's float pass (core/float_control_pass.h).
//
// A FloatPanel is a matrix stored once, on 64-byte boundaries, in the layout its kernel reads:
// for the AVX2 / AVX-512 kernels in panels of 80 rows stored column after column (each
// register block then reads one contiguous stream), rows padded by the caller to a multiple
// of 16; for the Eigen kernel plain column-major. Product keeps one accumulator register per
// 8 (AVX2) or 16 (AVX-512) rows while the columns stream by; a block of fewer than four
// registers splits the columns over several accumulator sets, so that a short block (the
// 16 rows of a transposed input block) is not one chain of `cols` dependent FMAs.
//
// AVX-512 is compiled for these functions only (`target` attributes, chosen at run time by
// CPUID): the project builds with -mno-avx512f because GCC 12 warns inside Eigen's AVX-512
// code.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace assistopt::core {

// kAuto: the fastest this build and CPU have.
enum class InferenceKernel { kAuto, kEigen, kAvx2, kAvx512 };
const char* ToString(InferenceKernel kernel);  // "auto", "eigen", "avx2", "avx512"

bool CpuHas(InferenceKernel kernel);
// kAuto -> the fastest kernel this build and CPU have; a kernel they lack throws
// std::invalid_argument naming `who` and the kernel.
InferenceKernel ResolveKernel(InferenceKernel kernel, const char* who);

// n rounded up to a multiple of 16: the rows of a FloatPanel holding n rows, and so the size
// of the output buffer a Product with it writes.
inline int PaddedRows(int n) { return (n + 15) / 16 * 16; }

// sigma(z) = (1 + tanh(z / 2)) / 2: halves the i, f and o rows of `gates` (rows ordered as
// the LSTM's i, f, g, o, `hidden` each; a matrix or the bias), so that one tanh pass over
// every gate gives tanh for g and 2 sigma - 1 for the others.
template <class Gates>
void HalveSigmoidGateRows(int hidden, Gates& gates) {
  gates.topRows(2 * hidden) *= 0.5f;
  gates.middleRows(3 * hidden, hidden) *= 0.5f;
}

class FloatPanel {
 public:
  // Stores `m` with its rows zero-padded to PaddedRows(m.rows()) (the vector kernels' blocks).
  void Assign(const Eigen::MatrixXf& m, InferenceKernel kernel);
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  const float* data() const { return data_.get(); }

 private:
  int rows_ = 0, cols_ = 0;
  std::unique_ptr<float[], void (*)(float*)> data_{nullptr, [](float*) {}};
};

// out[0, rows) += A x[0, cols), with the kernel the panel was assigned for.
void Product(InferenceKernel kernel, const FloatPanel& a, const float* x, float* out);

// v[k] = tanh(v[k]) for k < n: exp by range reduction and a degree-5 polynomial, the
// reciprocal by rcp + one Newton step (relative error ~1e-7 in the vector kernels).
void Tanh(InferenceKernel kernel, float* v, int n);

}  // namespace assistopt::core
