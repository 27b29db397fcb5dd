#include "core/training_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iterator>

#include "core/lstm.h"
#include "core/random.h"

namespace assistopt::core {
namespace {

using Eigen::MatrixXf;

// Values with all mantissa bits busy and both signs, so that any other summation order
// shows in the last bit.
MatrixXf Random(int rows, int cols, Rng& rng) {
  MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Normal());
  return m;
}

bool SameBits(const MatrixXf& a, const MatrixXf& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

class TrainingKernelsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!training_kernels::Available()) GTEST_SKIP() << "no AVX-512 or another Eigen build";
  }
};

struct GemmCase {
  int m, n, k;
};

// The LSTM's products (4H x input x TB, 4H x H x TB - B, ...) and shapes that reach every
// branch: depth blocks of kc, 1- and half-packet rows, single columns after the 4-column
// panels, row blocks of mc.
const GemmCase kGemmCases[] = {
    {156, 39, 600}, {156, 39, 596},  {156, 600, 39}, {156, 7, 600}, {28, 7, 300}, {28, 300, 7},
    {64, 33, 1000}, {132, 33, 2},    {4, 2, 14},     {12, 5, 17},   {20, 6, 8},   {600, 45, 700},
    {1000, 13, 50}, {156, 39, 4000}, {39, 600, 39},  {39, 39, 600}, {7, 600, 39}, {39, 600, 7},
    {7, 7, 600},    {39, 7, 600},    {3, 50, 20},    {46, 37, 301}, {38, 9, 11}};

TEST_F(TrainingKernelsTest, GemmAddIsBitIdenticalToEigensProduct) {
  Rng rng(1);
  for (const GemmCase& g : kGemmCases) {
    SCOPED_TRACE(::testing::Message() << g.m << " x " << g.n << " x " << g.k);
    const MatrixXf a = Random(g.m, g.k, rng);
    const MatrixXf b = Random(g.k, g.n, rng);   // B as it is
    const MatrixXf bt = Random(g.n, g.k, rng);  // B as the transpose of a stored matrix
    const MatrixXf c0 = Random(g.m, g.n, rng);

    MatrixXf eigen = c0, ours = c0;
    eigen.noalias() += a * b;
    ASSERT_TRUE(training_kernels::GemmAdd(g.m, g.n, g.k, a.data(), g.m, b.data(), 1, g.k,
                                          ours.data(), g.m, false));
    EXPECT_TRUE(SameBits(eigen, ours));

    eigen = c0, ours = c0;
    eigen.noalias() += a * bt.transpose();
    ASSERT_TRUE(training_kernels::GemmAdd(g.m, g.n, g.k, a.data(), g.m, bt.data(), g.n, 1,
                                          ours.data(), g.m, false));
    EXPECT_TRUE(SameBits(eigen, ours));

    eigen.noalias() = a * b;
    ours = c0;
    ASSERT_TRUE(training_kernels::GemmAdd(g.m, g.n, g.k, a.data(), g.m, b.data(), 1, g.k,
                                          ours.data(), g.m, true));
    EXPECT_TRUE(SameBits(eigen, ours));
  }
}

// One column or row (Eigen's GEMV), a tiny product (coefficient by coefficient) and a last
// single row (a one-row product would be a GEMV) are Eigen's.
TEST_F(TrainingKernelsTest, GemmAddDeclinesWhatEigenDoesNotComputeWithItsGemmKernel) {
  Rng rng(2);
  const int shapes[][3] = {{156, 1, 40}, {1, 40, 40}, {4, 4, 11}, {45, 37, 301}};
  for (const auto& s : shapes) {
    const MatrixXf a = Random(s[0], s[2], rng), b = Random(s[2], s[1], rng);
    MatrixXf c = MatrixXf::Zero(s[0], s[1]);
    EXPECT_FALSE(training_kernels::GemmAdd(s[0], s[1], s[2], a.data(), s[0], b.data(), 1, s[2],
                                           c.data(), s[0], false));
    EXPECT_TRUE(c.isZero(0.0f));
  }
}

TEST_F(TrainingKernelsTest, GemvAddIsBitIdenticalToEigensPerColumnProducts) {
  Rng rng(3);
  const int shapes[][3] = {{156, 39, 4}, {156, 39, 1}, {28, 7, 3},    {132, 33, 5},
                           {44, 11, 13}, {12, 3, 2},   {600, 150, 4}, {1024, 256, 2}};
  for (const auto& s : shapes) {
    const int m = s[0], k = s[1], n = s[2];
    SCOPED_TRACE(::testing::Message() << m << " x " << k << ", " << n << " columns");
    const MatrixXf a = Random(m, k, rng), x = Random(k, n, rng), c0 = Random(m, n, rng);
    MatrixXf eigen = c0, ours = c0;
    for (int j = 0; j < n; ++j) eigen.col(j).noalias() += a * x.col(j);
    ASSERT_TRUE(training_kernels::GemvAdd(m, k, a.data(), m, x.data(), k, n, ours.data(), m));
    EXPECT_TRUE(SameBits(eigen, ours));
  }
}

TEST_F(TrainingKernelsTest, GemvTransposedIsBitIdenticalToEigensPerColumnProducts) {
  Rng rng(4);
  // k = 4 H; odd H gives Eigen's lone last row, H = 1 and 2 its shortest paths.
  const int shapes[][3] = {{156, 39, 4}, {156, 39, 1}, {28, 7, 3},  {132, 33, 5}, {12, 3, 2},
                           {8, 2, 4},    {64, 16, 7},  {44, 11, 4}, {36, 9, 1},   {1024, 256, 3}};
  for (const auto& s : shapes) {
    const int k = s[0], m = s[1], n = s[2];
    SCOPED_TRACE(::testing::Message() << k << " x " << m << ", " << n << " columns");
    const MatrixXf a = Random(k, m, rng), x = Random(k, n, rng);
    MatrixXf eigen(m, n), ours = Random(m, n, rng);
    for (int j = 0; j < n; ++j) eigen.col(j).noalias() = a.transpose() * x.col(j);
    ASSERT_TRUE(
        training_kernels::GemvTransposed(k, m, a.data(), k, x.data(), k, n, ours.data(), m));
    EXPECT_TRUE(SameBits(eigen, ours));
  }
}

TEST_F(TrainingKernelsTest, GemvsDeclineRowsEigenDoesNotComputeInPackets) {
  const MatrixXf a = MatrixXf::Ones(4, 1), x = MatrixXf::Ones(4, 2);
  MatrixXf c = MatrixXf::Zero(1, 2);
  EXPECT_FALSE(training_kernels::GemvTransposed(4, 1, a.data(), 4, x.data(), 4, 2, c.data(), 1));
  EXPECT_FALSE(training_kernels::GemvAdd(1, 4, a.data(), 1, x.data(), 4, 2, c.data(), 1));
  EXPECT_TRUE(c.isZero(0.0f));
  // Nor rows past a multiple of 4 (Eigen's scalar rows: the head's V h in the control pass).
  const MatrixXf v = MatrixXf::Ones(39, 39), h = MatrixXf::Ones(39, 1);
  MatrixXf y = MatrixXf::Zero(39, 1);
  EXPECT_FALSE(training_kernels::GemvAdd(39, 39, v.data(), 39, h.data(), 39, 1, y.data(), 39));
  EXPECT_TRUE(y.isZero(0.0f));
}

// The whole float forward and backward with the kernels and with Eigen alone: the same bits
// in every activation and gradient (toy and washing dims, odd and even hidden sizes, one
// step, one sequence).
TEST_F(TrainingKernelsTest, FloatLstmPassesAreBitIdenticalWithAndWithoutTheKernels) {
  struct Shape {
    int input, hidden, steps, batch;
  };
  const Shape shapes[] = {{39, 39, 150, 4}, {7, 39, 60, 3}, {7, 7, 40, 4},
                          {39, 16, 20, 2},  {12, 33, 1, 5}, {39, 39, 30, 1}};
  Rng rng(5);
  for (const Shape& sh : shapes) {
    SCOPED_TRACE(::testing::Message() << sh.input << " in, " << sh.hidden << " hidden, " << sh.steps
                                      << " x " << sh.batch);
    BasicLstmWeights<float> w(LstmShape{sh.input, sh.hidden, sh.input});
    w.InitializeUniform(rng);
    const int tb = sh.steps * sh.batch;
    const MatrixXf x = Random(sh.input, tb, rng), dy = Random(sh.input, tb, rng);
    BasicLstmBatchWorkspace<float> eigen_ws, kernel_ws;
    eigen_ws.order_kernels = false;
    Eigen::VectorXf eigen_grad = Eigen::VectorXf::Zero(w.flat().size()), kernel_grad = eigen_grad;
    LstmForward(w, x, sh.steps, sh.batch, &eigen_ws);
    LstmForward(w, x, sh.steps, sh.batch, &kernel_ws);
    LstmBackward(w, x, dy, &eigen_ws, &eigen_grad, nullptr);
    LstmBackward(w, x, dy, &kernel_ws, &kernel_grad, nullptr);
    EXPECT_TRUE(SameBits(eigen_ws.output, kernel_ws.output));
    EXPECT_TRUE(SameBits(eigen_ws.d_gates, kernel_ws.d_gates));
    EXPECT_TRUE(SameBits(eigen_grad, kernel_grad));
  }
}

// LstmForward's gate activations (lstm.cc's ActivateGates, the same expressions compiled with
// the same flags) against the kernel, on buffers at every offset from a 64-byte boundary: Eigen
// takes each column's elements before its first 32-byte boundary and after its last full
// packet through libm's expf and the rest through its packet exp, so the split follows the
// address; and on values that reach the exp's clamps, denormals, infinities and NaN.
TEST_F(TrainingKernelsTest, ActivateGatesIsBitIdenticalToEigensExpressionsAtEveryAlignment) {
  Rng rng(13);
  const float specials[] = {0.0f,    -0.0f,  88.0f,   -88.0f, 88.8f,  -88.8f,   100.0f,
                            -100.0f, 1e-40f, -1e-40f, 1e30f,  -1e30f, INFINITY, -INFINITY,
                            NAN,     -NAN,   44.4f,   -44.4f, 0.5f,   -0.5f};
  for (const int h : {39, 7, 16, 33, 1}) {
    for (const int batch : {1, 3, 4}) {
      const int n = 4 * h * batch;
      for (int offset = 0; offset < 16; ++offset) {
        SCOPED_TRACE(::testing::Message()
                     << "hidden " << h << ", batch " << batch << ", offset " << offset);
        alignas(64) static float eigen_buffer[4 * 39 * 4 + 16], kernel_buffer[4 * 39 * 4 + 16];
        float* e = eigen_buffer + offset;
        float* k = kernel_buffer + offset;
        for (int i = 0; i < n; ++i) {
          e[i] = i % 7 == 3 ? specials[(i / 7) % std::size(specials)]
                            : static_cast<float>(6.0 * rng.Normal());
        }
        std::memcpy(k, e, sizeof(float) * n);
        Eigen::Map<MatrixXf> a(e, 4 * h, batch);
        a.topRows(2 * h) = (1.0f + (-a.topRows(2 * h).array()).exp()).inverse().matrix();
        a.middleRows(2 * h, h) = FastTanh(a.middleRows(2 * h, h).array()).matrix();
        a.bottomRows(h) = (1.0f + (-a.bottomRows(h).array()).exp()).inverse().matrix();
        ASSERT_TRUE(training_kernels::ActivateGates(h, batch, k));
        EXPECT_EQ(std::memcmp(e, k, sizeof(float) * n), 0);
      }
    }
  }
}

// LstmForward's cell (c = f c_prev + i g, tanh_c, h = o tanh_c: lstm.cc's expressions) against
// the kernel, with the cell buffers at every offset from a 64-byte boundary: tanh_c takes
// Eigen's linear traversal, so its exp split follows that buffer's address.
TEST_F(TrainingKernelsTest, CellForwardIsBitIdenticalToEigensExpressionsAtEveryAlignment) {
  Rng rng(17);
  for (const int h : {39, 7, 16, 33}) {
    for (const int batch : {1, 3, 4}) {
      for (const bool first_step : {false, true}) {
        for (int offset = 0; offset < 16; ++offset) {
          SCOPED_TRACE(::testing::Message() << "hidden " << h << ", batch " << batch << ", offset "
                                            << offset << (first_step ? ", t = 0" : ""));
          const int n = h * batch;
          MatrixXf gates(4 * h, batch);
          for (Eigen::Index i = 0; i < gates.size(); ++i)
            gates.data()[i] = static_cast<float>(rng.Uniform(0.0, 1.0));
          const MatrixXf c_prev = Random(h, batch, rng);
          alignas(64) static float buffers[6][176];  // rows of 176 floats: each 64-byte aligned
          float* ec = buffers[0] + offset;
          float* etc = buffers[1] + offset;
          float* eh = buffers[2] + offset;
          float* kc = buffers[3] + offset;
          float* ktc = buffers[4] + offset;
          float* kh = buffers[5] + offset;
          Eigen::Map<MatrixXf> c(ec, h, batch), tc(etc, h, batch), hid(eh, h, batch);
          if (first_step) {
            c.array() = gates.topRows(h).array() * gates.middleRows(2 * h, h).array();
          } else {
            c.array() = gates.middleRows(h, h).array() * c_prev.array() +
                        gates.topRows(h).array() * gates.middleRows(2 * h, h).array();
          }
          tc.array() = FastTanh(c.array());
          hid.array() = gates.bottomRows(h).array() * tc.array();
          ASSERT_TRUE(training_kernels::CellForward(
              h, batch, gates.data(), first_step ? nullptr : c_prev.data(), kc, ktc, kh));
          EXPECT_EQ(std::memcmp(ec, kc, sizeof(float) * n), 0);
          EXPECT_EQ(std::memcmp(etc, ktc, sizeof(float) * n), 0);
          EXPECT_EQ(std::memcmp(eh, kh, sizeof(float) * n), 0);
        }
      }
    }
  }
}

}  // namespace
}  // namespace assistopt::core
