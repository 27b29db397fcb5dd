#include "core/training_kernels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

// The order copied below is that of the Eigen build core/internal/eigen_exact_kernels.h names
// (8-float packets with FMA); in any other build the kernels are not used at all.
#include "core/internal/eigen_exact_kernels.h"

namespace assistopt::core::training_kernels {
namespace {

using Index = Eigen::Index;

#if ASSISTOPT_EIGEN_EXACT_KERNELS
static_assert(Eigen::internal::packet_traits<float>::size == 8, "Eigen's AVX float packet");

// Loops over accumulators unrolled early, so that GCC keeps them in registers (without it
// they stayed in a stack array, stored at every FMA: 3x slower, measured).
#define ASSISTOPT_UNROLL _Pragma("GCC unroll 16")

constexpr int kTileCols = 12;  // 12 (24 when split) accumulators of the 32 registers

ASSISTOPT_AVX512 inline __mmask16 RowMask(Index rows) {
  return rows >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << rows) - 1);
}

// C = C + acc (or 0 + acc: Eigen zeroes the destination of `=` and then adds).
#define ASSISTOPT_ADD_TO_C(acc)                                                                  \
  ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) {                                                \
    const __m512 prev = assign ? _mm512_setzero_ps() : _mm512_maskz_loadu_ps(mask, c + j * ldc); \
    _mm512_mask_storeu_ps(c + j * ldc, mask, _mm512_add_ps(acc[j], prev));                       \
  }

// acc[j] += A(rows, k) B(k, j) for k in [k0, k1), one FMA chain per element, in k order.
template <int NC>
ASSISTOPT_AVX512 inline void ChainFma(const float* a, Index lda, const float* b, Index bk, Index bj,
                                      __mmask16 mask, Index k0, Index k1, __m512* acc) {
  for (Index k = k0; k < k1; ++k) {
    const __m512 av = _mm512_maskz_loadu_ps(mask, a + k * lda);
    const float* bk_row = b + k * bk;
    ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) acc[j] =
        _mm512_fmadd_ps(av, _mm512_set1_ps(bk_row[j * bj]), acc[j]);
  }
}

// Up to 16 rows x NC columns for the rows of Eigen's 1- and half-packet panels in its 4-column
// panels, depth [k0, k1), from zero: even and odd k in two chains over the largest multiple of 8,
// their sum, then one chain.
template <int NC>
ASSISTOPT_AVX512 void SplitTile(const float* a, Index lda, const float* b, Index bk, Index bj,
                                float* c, Index ldc, __mmask16 mask, Index k0, Index k1,
                                bool assign) {
  __m512 even[NC], odd[NC];
  ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) even[j] = odd[j] = _mm512_setzero_ps();
  const Index peeled = k0 + ((k1 - k0) & ~Index(7));
  for (Index k = k0; k < peeled; k += 2) {
    const __m512 a0 = _mm512_maskz_loadu_ps(mask, a + k * lda);
    const __m512 a1 = _mm512_maskz_loadu_ps(mask, a + (k + 1) * lda);
    const float* b0 = b + k * bk;
    const float* b1 = b0 + bk;
    ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) {
      even[j] = _mm512_fmadd_ps(a0, _mm512_set1_ps(b0[j * bj]), even[j]);
      odd[j] = _mm512_fmadd_ps(a1, _mm512_set1_ps(b1[j * bj]), odd[j]);
    }
  }
  ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) even[j] = _mm512_add_ps(even[j], odd[j]);
  ChainFma<NC>(a, lda, b, bk, bj, mask, peeled, k1, even);
  ASSISTOPT_ADD_TO_C(even);
}

using TileFn = void (*)(const float*, Index, const float*, Index, Index, float*, Index, __mmask16,
                        Index, Index, bool);

template <int NC>
struct Split {
  static constexpr TileFn fn = SplitTile<NC>;
};

template <template <int> class Kind>
const TileFn* Tiles() {
  static constexpr TileFn table[kTileCols + 1] = {
      nullptr,     Kind<1>::fn, Kind<2>::fn, Kind<3>::fn,  Kind<4>::fn,  Kind<5>::fn, Kind<6>::fn,
      Kind<7>::fn, Kind<8>::fn, Kind<9>::fn, Kind<10>::fn, Kind<11>::fn, Kind<12>::fn};
  return table;
}

// Rows [r0, r1) x columns [j0, j1) of C, depth [k0, k1), with the tiles of one kind.
ASSISTOPT_AVX512 void RunTiles(const TileFn* tiles, const float* a, Index lda, const float* b,
                               Index bk, Index bj, float* c, Index ldc, Index r0, Index r1,
                               Index j0, Index j1, Index k0, Index k1, bool assign) {
  for (Index r = r0; r < r1; r += 16) {
    const __mmask16 mask = RowMask(r1 - r);
    for (Index j = j0; j < j1; j += kTileCols) {
      const int nc = static_cast<int>(std::min<Index>(kTileCols, j1 - j));
      tiles[nc](a + r, lda, b + j * bj, bk, bj, c + r + j * ldc, ldc, mask, k0, k1, assign);
    }
  }
}

// The chain tiles over several 16-row vectors at once: R vectors (the last one masked) x NC
// columns, each element still one FMA chain from zero in k order, so the sums are those of
// ChainTile bit for bit; only how many chains run side by side changes. One vector of 16 rows
// with 12 columns loads 13 operands per 12 FMAs (its A and 12 broadcasts of B) and ran at 80%
// of the FMA peak on the machine this was measured on (AMD EPYC, two 512-bit FMAs per
// cycle); two vectors share the broadcasts (99%). The matrix-vector products (4 columns)
// had 4 chains per tile, too few to hide the FMA latency; 6 vectors give 24.
constexpr int kMaxChainRows = 6;
constexpr int kMaxChainAccumulators = 24;  // of the 32 registers: the A vectors, a broadcast

constexpr int ChainRows(int nc) {
  return std::max(1, std::min(kMaxChainRows, kMaxChainAccumulators / nc));
}

template <int R, int NC>
ASSISTOPT_AVX512 void ChainRowsTile(const float* a, Index lda, const float* b, Index bk, Index bj,
                                    float* c, Index ldc, __mmask16 last_mask, Index k0, Index k1,
                                    bool assign) {
  __m512 acc[R][NC];
  ASSISTOPT_UNROLL for (int r = 0; r < R; ++r) {
    ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) acc[r][j] = _mm512_setzero_ps();
  }
  for (Index k = k0; k < k1; ++k) {
    __m512 av[R];
    ASSISTOPT_UNROLL for (int r = 0; r + 1 < R; ++r) {
      av[r] = _mm512_loadu_ps(a + k * lda + 16 * r);
      // In a register: GCC otherwise folds the load into each column's FMA (NC loads of the
      // same vector), and FMAs with a 512-bit memory operand ran at half the rate (measured:
      // the 156 x 39 x 4 product 0.43 -> 0.21 us).
      asm("" : "+v"(av[r]));
    }
    av[R - 1] = _mm512_maskz_loadu_ps(last_mask, a + k * lda + 16 * (R - 1));
    const float* bk_row = b + k * bk;
    ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) {
      const __m512 bv = _mm512_set1_ps(bk_row[j * bj]);
      ASSISTOPT_UNROLL for (int r = 0; r < R; ++r) acc[r][j] =
          _mm512_fmadd_ps(av[r], bv, acc[r][j]);
    }
  }
  ASSISTOPT_UNROLL for (int r = 0; r < R; ++r) {
    const __mmask16 mask = r + 1 < R ? static_cast<__mmask16>(0xFFFF) : last_mask;
    float* c_rows = c + 16 * r;
    ASSISTOPT_UNROLL for (int j = 0; j < NC; ++j) {
      const __m512 prev =
          assign ? _mm512_setzero_ps() : _mm512_maskz_loadu_ps(mask, c_rows + j * ldc);
      _mm512_mask_storeu_ps(c_rows + j * ldc, mask, _mm512_add_ps(acc[r][j], prev));
    }
  }
}

template <int R, int NC>
constexpr TileFn ChainRowsFn() {
  if constexpr (R <= ChainRows(NC)) {
    return ChainRowsTile<R, NC>;
  } else {
    return nullptr;
  }
}

template <int R, int... NC>
constexpr std::array<TileFn, kTileCols + 1> ChainRowsTable(std::integer_sequence<int, NC...>) {
  return {nullptr, ChainRowsFn<R, NC + 1>()...};
}

// [R][NC]: R vectors of rows, NC columns (null where R exceeds ChainRows(NC)).
template <int... R>
constexpr std::array<std::array<TileFn, kTileCols + 1>, kMaxChainRows + 1> ChainRowsTables(
    std::integer_sequence<int, R...>) {
  return {std::array<TileFn, kTileCols + 1>{},
          ChainRowsTable<R + 1>(std::make_integer_sequence<int, kTileCols>())...};
}

constexpr auto kChainRowsTiles = ChainRowsTables(std::make_integer_sequence<int, kMaxChainRows>());

// Rows [r0, r1) x columns [j0, j1) of C, depth [k0, k1), in chain tiles of up to
// ChainRows(columns) vectors of rows.
ASSISTOPT_AVX512 void RunChainTiles(const float* a, Index lda, const float* b, Index bk, Index bj,
                                    float* c, Index ldc, Index r0, Index r1, Index j0, Index j1,
                                    Index k0, Index k1, bool assign) {
  for (Index j = j0; j < j1; j += kTileCols) {
    const int nc = static_cast<int>(std::min<Index>(kTileCols, j1 - j));
    const Index step = 16 * ChainRows(nc);
    for (Index r = r0; r < r1; r += step) {
      const Index rows = std::min(step, r1 - r);
      const int vectors = static_cast<int>((rows + 15) / 16);
      const __mmask16 last_mask = RowMask(rows - 16 * (vectors - 1));
      kChainRowsTiles[vectors][nc](a + r, lda, b + j * bj, bk, bj, c + r + j * ldc, ldc, last_mask,
                                   k0, k1, assign);
    }
  }
}

// 8 floats into both halves (AVX-512F only, no DQ; the zero-masked forms because GCC 12 warns
// inside the plain ones, PR 105593).
ASSISTOPT_AVX512 inline __m512 Broadcast256(const float* p) {
  const __m256d v = _mm256_loadu_pd(reinterpret_cast<const double*>(p));
  return _mm512_castpd_ps(_mm512_maskz_broadcast_f64x4(0xFF, v));
}

// a * b rounded on its own: GCC contracts `sum + a * b` into an FMA wherever it can, and
// Eigen's compiled tail (below) does not, so the product is kept out of its sight.
inline float Product(float a, float b) {
  float p = a * b;
  asm("" : "+x"(p));
  return p;
}

// Eigen's end of one row of the row-major GEMV from its full-packet sum: the last elements
// as a product and an add each (GCC vectorises Eigen's scalar tail across the rows of a
// block, without FMA: measured), or for the odd last row a half packet (4 FMAs from zero)
// and predux's tree.
inline float FinishRow(float sum, const float* a_row, const float* x, Index from, Index to,
                       bool lone_row) {
  if (lone_row) {
    float h[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    if (from + 4 <= to) {
      for (int l = 0; l < 4; ++l) h[l] = std::fma(a_row[from + l], x[from + l], 0.0f);
      from += 4;
    }
    sum += (h[0] + h[2]) + (h[1] + h[3]);
  }
  for (Index j = from; j < to; ++j) sum = sum + Product(a_row[j], x[j]);
  return 0.0f + sum;  // Eigen zeroes the destination, then adds
}

// The same for 8 lanes: a * b rounded, then the add (no FMA), as in Eigen's compiled tail.
ASSISTOPT_AVX512 inline __m256 Product(__m256 a, __m256 b) {
  __m256 p = _mm256_mul_ps(a, b);
  asm("" : "+x"(p));
  return p;
}

ASSISTOPT_AVX512 inline __m512 Product(__m512 a, __m512 b) {
  __m512 p = _mm512_mul_ps(a, b);
  asm("" : "+v"(p));
  return p;
}

// Eigen's row-major GEMV reduces each output's 8 lanes x0..x7 in predux's tree
// ((x0 + x4) + (x2 + x6)) + ((x1 + x5) + (x3 + x7)). An accumulator holds one output for two
// right-hand sides (x0's lanes in the lower 256 bits, x1's in the upper), and the tree runs for
// 8 of them at once in three steps. The first, for two accumulators x and y: [s_x | s_y], s =
// the sums of the 128-bit lanes 0 + 1 (x0's) and 2 + 3 (x1's).
ASSISTOPT_AVX512 inline __m512 LaneSums(__m512 x, __m512 y) {
  return _mm512_add_ps(_mm512_maskz_shuffle_f32x4(0xFFFF, x, y, _MM_SHUFFLE(2, 0, 2, 0)),
                       _mm512_maskz_shuffle_f32x4(0xFFFF, x, y, _MM_SHUFFLE(3, 1, 3, 1)));
}
// Its second step, within each 128-bit lane.
ASSISTOPT_AVX512 inline __m512 PairSums(__m512 x, __m512 y) {
  return _mm512_add_ps(_mm512_shuffle_ps(x, y, _MM_SHUFFLE(1, 0, 1, 0)),
                       _mm512_shuffle_ps(x, y, _MM_SHUFFLE(3, 2, 3, 2)));
}

// Outputs i0 .. i0 + NQ - 1 of A^T x (column i of A is row i of A^T) for NP pairs of
// right-hand sides x0[p], x1[p] at once (the A packets loaded once for all), each pair
// interleaved packet by packet in pair[p] (8 floats of x0, 8 of x1), into c0[p] and c1[p]
// (c1 null: x1 is a copy of x0 and its results are dropped).
template <int NQ, int NP>
ASSISTOPT_AVX512 void TransposedBlock(const float* a, Index lda, Index k, const float* const* pair,
                                      const float* const* x0, const float* const* x1, int i0,
                                      int lone, float* const* c0, float* const* c1) {
  const Index packets = k / 8, tail = k - 8 * packets;  // tail 0 or 4
  __m512 acc[NP][NQ];
  ASSISTOPT_UNROLL for (int pp = 0; pp < NP; ++pp) {
    ASSISTOPT_UNROLL for (int q = 0; q < NQ; ++q) acc[pp][q] = _mm512_setzero_ps();
  }
  for (Index p = 0; p < packets; ++p) {
    __m512 xv[NP];
    ASSISTOPT_UNROLL for (int pp = 0; pp < NP; ++pp) xv[pp] = _mm512_loadu_ps(pair[pp] + 16 * p);
    ASSISTOPT_UNROLL for (int q = 0; q < NQ; ++q) {
      const __m512 av = Broadcast256(a + (i0 + q) * lda + 8 * p);
      ASSISTOPT_UNROLL for (int pp = 0; pp < NP; ++pp) {
        acc[pp][q] = _mm512_fmadd_ps(av, xv[pp], acc[pp][q]);
      }
    }
  }
  __m128 tail_rows[2][4];  // per 4 outputs, element t of the tail of each (transposed)
  ASSISTOPT_UNROLL for (int h = 0; h < 2; ++h) {
    ASSISTOPT_UNROLL for (int q = 0; q < 4; ++q) {
      tail_rows[h][q] = tail > 0 && 4 * h + q < NQ
                            ? _mm_loadu_ps(a + (i0 + 4 * h + q) * lda + 8 * packets)
                            : _mm_setzero_ps();
    }
    _MM_TRANSPOSE4_PS(tail_rows[h][0], tail_rows[h][1], tail_rows[h][2], tail_rows[h][3]);
  }
  __m512 tail_a[4];  // element t of the tails in the result's lane order (below)
  ASSISTOPT_UNROLL for (int t = 0; t < 4; ++t) {
    const __m256 lo =
        _mm256_insertf128_ps(_mm256_castps128_ps256(tail_rows[0][t]), tail_rows[0][t], 1);
    const __m256 hi =
        _mm256_insertf128_ps(_mm256_castps128_ps256(tail_rows[1][t]), tail_rows[1][t], 1);
    tail_a[t] = _mm512_castpd_ps(_mm512_maskz_insertf64x4(
        0xFF, _mm512_castpd256_pd512(_mm256_castps_pd(lo)), _mm256_castps_pd(hi), 1));
  }
  for (int pp = 0; pp < NP; ++pp) {
    // Reduce8's tree for all 8 outputs of both right-hand sides in 512-bit registers: the same
    // additions of the same lanes, two 256-bit halves at a time. Result lanes: outputs 0-3 of
    // x0, 0-3 of x1, 4-7 of x0, 4-7 of x1.
    const __m512 zero = _mm512_setzero_ps();
    __m512 q[8];
    ASSISTOPT_UNROLL for (int j = 0; j < 8; ++j) q[j] = j < NQ ? acc[pp][j] : zero;
    const __m512 low = PairSums(LaneSums(q[0], q[2]), LaneSums(q[1], q[3]));   // [q0 | q1]
    const __m512 high = PairSums(LaneSums(q[4], q[6]), LaneSums(q[5], q[7]));  // of 4-7
    const __m512 p0 = _mm512_maskz_shuffle_f32x4(0xFFFF, low, high, _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 p1 = _mm512_maskz_shuffle_f32x4(0xFFFF, low, high, _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 full = _mm512_add_ps(_mm512_shuffle_ps(p0, p1, _MM_SHUFFLE(2, 0, 2, 0)),
                                      _mm512_shuffle_ps(p0, p1, _MM_SHUFFLE(3, 1, 3, 1)));
    __m512 sum = full;
    if (tail > 0) {
      ASSISTOPT_UNROLL for (int t = 0; t < 4; ++t) {
        // x0's element in lanes 0-3 and 8-11, x1's in 4-7 and 12-15
        const __m512 xt = _mm512_mask_blend_ps(0xF0F0, _mm512_set1_ps(x0[pp][8 * packets + t]),
                                               _mm512_set1_ps(x1[pp][8 * packets + t]));
        sum = _mm512_add_ps(sum, Product(tail_a[t], xt));
      }
    }
    sum = _mm512_add_ps(zero, sum);  // Eigen zeroes the destination, then adds
    alignas(64) float lanes[16], full_lanes[16];
    _mm512_store_ps(lanes, sum);
    _mm512_store_ps(full_lanes, full);
    ASSISTOPT_UNROLL for (int j = 0; j < NQ; ++j) {
      const int i = i0 + j, lane = j / 4 * 8 + j % 4;
      if (i == lone) {
        c0[pp][i] = FinishRow(full_lanes[lane], a + i * lda, x0[pp], 8 * packets, k, true);
        if (c1[pp])
          c1[pp][i] = FinishRow(full_lanes[lane + 4], a + i * lda, x1[pp], 8 * packets, k, true);
      } else {
        c0[pp][i] = lanes[lane];
        if (c1[pp]) c1[pp][i] = lanes[lane + 4];
      }
    }
  }
}

using BlockFn = void (*)(const float*, Index, Index, const float* const*, const float* const*,
                         const float* const*, int, int, float* const*, float* const*);
template <int NP>
constexpr BlockFn kTransposedBlocks[9] = {nullptr,
                                          TransposedBlock<1, NP>,
                                          TransposedBlock<2, NP>,
                                          TransposedBlock<3, NP>,
                                          TransposedBlock<4, NP>,
                                          TransposedBlock<5, NP>,
                                          TransposedBlock<6, NP>,
                                          TransposedBlock<7, NP>,
                                          TransposedBlock<8, NP>};
#endif  // ASSISTOPT_EIGEN_EXACT_KERNELS

}  // namespace

bool Available() { return internal::EigenExactKernelsAvailable(); }

#if ASSISTOPT_EIGEN_EXACT_KERNELS
namespace {

using Blocking = Eigen::internal::gemm_blocking_space<Eigen::ColMajor, float, float, Eigen::Dynamic,
                                                      Eigen::Dynamic, Eigen::Dynamic, 1, false>;

// Whether Eigen computes an m x n x k product with its GEMM kernel (gebp): not a single row
// or column (GEMV) and not below its coefficient-based threshold (20 = m + n + k).
bool EigenRunsGebp(Index m, Index n, Index k) {
  return m > 1 && n > 1 && m + n + k >= EIGEN_GEMM_TO_COEFFBASED_THRESHOLD;
}

// Whether column j of an n-column product falls in gebp's 4-column panels, with column
// blocks of nc.
bool InPanel(Index j, Index n, Index nc) {
  const Index j2 = j / nc * nc;
  return j - j2 < (std::min<Index>(j2 + nc, n) - j2) / 4 * 4;
}

// The last rows of a row block that gebp takes one at a time (its "swapped" kernel) are left
// to Eigen as a product of those rows alone. Eigen sums them the same way there only when
// that product's blocking cuts the depth and the columns alike; checked here.
bool ScalarRowsAgree(Index scalar_rows, Index n, Index k, Index kc, Index nc) {
  if (scalar_rows == 1 || !EigenRunsGebp(scalar_rows, n, k)) return false;
  Blocking sub(scalar_rows, n, k, 1, true);
  if (sub.kc() != kc) return false;
  const Index sub_nc = std::min<Index>(n, sub.nc());
  for (Index j = 0; j < n; ++j)
    if (InPanel(j, n, nc) != InPanel(j, n, sub_nc)) return false;
  return true;
}

// C(rows) = C + A(rows) B by Eigen itself, for those scalar rows.
void EigenRows(Index rows, Index n, Index k, const float* a, Index lda, const float* b, Index bk,
               Index bj, float* c, Index ldc, bool assign) {
  using Stride = Eigen::OuterStride<>;
  const Eigen::Map<const Eigen::MatrixXf, 0, Stride> a_rows(a, rows, k, Stride(lda));
  Eigen::Map<Eigen::MatrixXf, 0, Stride> c_rows(c, rows, n, Stride(ldc));
  if (assign) c_rows.setZero();
  if (bk == 1) {
    c_rows.noalias() += a_rows * Eigen::Map<const Eigen::MatrixXf, 0, Stride>(b, k, n, Stride(bj));
  } else {  // B is the transpose of a stored matrix (bj == 1), as in dW = dA x^T
    c_rows.noalias() +=
        a_rows * Eigen::Map<const Eigen::MatrixXf, 0, Stride>(b, n, k, Stride(bk)).transpose();
  }
}

}  // namespace
#endif

bool GemmAdd(int m, int n, int k, const float* a, Index lda, const float* b, Index b_k_stride,
             Index b_j_stride, float* c, Index ldc, bool assign) {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  if (k <= 0 || !EigenRunsGebp(m, n, k)) return false;
  if (b_k_stride != 1 && b_j_stride != 1) return false;
  // The blocking Eigen's GEMM asks for these sizes (generic_product_impl::scaleAndAddTo).
  Blocking blocking(m, n, k, 1, true);
  const Index kc = blocking.kc();
  const Index mc = std::min<Index>(m, blocking.mc());
  const Index nc = std::min<Index>(n, blocking.nc());
  for (Index i2 = 0; i2 < m; i2 += mc) {
    const Index scalar_rows = (std::min<Index>(i2 + mc, m) - i2) % 4;
    if (scalar_rows > 0 && !ScalarRowsAgree(scalar_rows, n, k, kc, nc)) return false;
  }
  const TileFn* split = Tiles<Split>();
  for (Index i2 = 0; i2 < m; i2 += mc) {
    const Index rows = std::min<Index>(i2 + mc, m) - i2;
    // gebp's row panels: 3 then 2 packets of 8 (one chain), then 1 and half packets, then
    // rows one at a time.
    const Index p3 = rows / 24 * 24;
    const Index p2 = p3 + (rows - p3) / 16 * 16;
    const Index packet_rows = rows / 4 * 4;
    for (Index k2 = 0; k2 < k; k2 += kc) {
      const Index k_end = std::min<Index>(k2 + kc, k);
      const bool first = assign && k2 == 0;
      for (Index j2 = 0; j2 < n; j2 += nc) {
        const Index j_end = std::min<Index>(j2 + nc, n);
        const Index panels_end = j2 + (j_end - j2) / 4 * 4;
        RunChainTiles(a, lda, b, b_k_stride, b_j_stride, c, ldc, i2, i2 + p2, j2, j_end, k2, k_end,
                      first);
        if (p2 < packet_rows) {
          RunTiles(split, a, lda, b, b_k_stride, b_j_stride, c, ldc, i2 + p2, i2 + packet_rows, j2,
                   panels_end, k2, k_end, first);
          RunChainTiles(a, lda, b, b_k_stride, b_j_stride, c, ldc, i2 + p2, i2 + packet_rows,
                        panels_end, j_end, k2, k_end, first);
        }
      }
    }
    if (packet_rows < rows) {
      EigenRows(rows - packet_rows, n, k, a + i2 + packet_rows, lda, b, b_k_stride, b_j_stride,
                c + i2 + packet_rows, ldc, assign);
    }
  }
  return true;
#else
  (void)m, (void)n, (void)k, (void)a, (void)lda, (void)b, (void)b_k_stride, (void)b_j_stride,
      (void)c, (void)ldc, (void)assign;
  return false;
#endif
}

bool GemvAdd(int m, int k, const float* a, Index lda, const float* x, Index ldx, int n, float* c,
             Index ldc) {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  // One row: Eigen's dot product. Rows past the last multiple of 4 are Eigen's scalar loop,
  // which GCC compiled differently from one chain of FMAs (measured); not copied.
  if (m < 2 || m % 4 != 0 || k <= 0) return false;
  // Eigen's column blocks (general_matrix_vector_product<ColMajor>::run).
  const Index block_cols = k < 128 ? k : (lda * Index(sizeof(float)) < 32000 ? 16 : 4);
  for (Index j2 = 0; j2 < k; j2 += block_cols) {
    RunChainTiles(a, lda, x, 1, ldx, c, ldc, 0, m, 0, n, j2, std::min<Index>(j2 + block_cols, k),
                  false);
  }
  return true;
#else
  (void)m, (void)k, (void)a, (void)lda, (void)x, (void)ldx, (void)n, (void)c, (void)ldc;
  return false;
#endif
}

bool GemvTransposed(int k, int m, const float* a, Index lda, const float* x, Index ldx, int n,
                    float* c, Index ldc) {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  if (m < 2 || k % 4 != 0) return false;  // one row: Eigen's dot product; k: its scalar tail
  const Index packets = k / 8;
  thread_local std::vector<float> pairs;  // two interleaved pairs of right-hand sides
  pairs.resize(static_cast<size_t>(32 * std::max<Index>(packets, 1)));
  const int lone = m % 2 == 1 ? m - 1 : -1;  // Eigen's rows go by 8, 4, 2, then one
  for (int r = 0; r < n; r += 4) {           // up to 4 right-hand sides as 2 pairs
    const int np = r + 2 < n ? 2 : 1;
    const float* pair[2];
    const float *x0[2], *x1[2];
    float *c0[2], *c1[2];
    for (int pp = 0; pp < np; ++pp) {
      const int r0 = r + 2 * pp;
      x0[pp] = x + r0 * ldx;
      x1[pp] = r0 + 1 < n ? x0[pp] + ldx : x0[pp];
      c0[pp] = c + r0 * ldc;
      c1[pp] = r0 + 1 < n ? c0[pp] + ldc : nullptr;
      float* buffer = pairs.data() + 16 * packets * pp;
      // Fixed-size copies GCC inlines (std::copy called memmove for each 8 floats: 1.3% of a
      // training step under perf).
      for (Index p = 0; p < packets; ++p) {
        std::memcpy(buffer + 16 * p, x0[pp] + 8 * p, 8 * sizeof(float));
        std::memcpy(buffer + 16 * p + 8, x1[pp] + 8 * p, 8 * sizeof(float));
      }
      pair[pp] = buffer;
    }
    for (int i0 = 0; i0 < m; i0 += 8) {
      const int nq = std::min(8, m - i0);
      (np == 2 ? kTransposedBlocks<2> : kTransposedBlocks<1>)[nq](a, lda, k, pair, x0, x1, i0, lone,
                                                                  c0, c1);
    }
  }
  return true;
#else
  (void)k, (void)m, (void)a, (void)lda, (void)x, (void)ldx, (void)n, (void)c, (void)ldc;
  return false;
#endif
}

#if ASSISTOPT_EIGEN_EXACT_KERNELS
// GCC 12 reports -Wmaybe-uninitialized inside its own avx512fintrin.h (the unmasked intrinsics'
// _mm512_undefined_ps(), PR 105593): a false positive, silenced for these functions only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace {

// Eigen's pmin / pmax for Packet8f in this build swap their operands (to propagate NaN as
// std::min / std::max do); the same here, so NaN comes out of the same side.
ASSISTOPT_AVX512 inline __m512 EigenMin(__m512 a, __m512 b) { return _mm512_min_ps(b, a); }
ASSISTOPT_AVX512 inline __m512 EigenMax(__m512 a, __m512 b) { return _mm512_max_ps(b, a); }

// Eigen 3.4's pldexp_generic: a * 2^e as four exact power-of-two factors, e clamped to +-278.
ASSISTOPT_AVX512 inline __m512 EigenLdexp(__m512 a, __m512 exponent) {
  const __m512 max_exponent = _mm512_set1_ps(278.0f);
  const __m512 min_exponent = _mm512_sub_ps(_mm512_setzero_ps(), max_exponent);  // pnegate
  const __m512i bias = _mm512_set1_epi32(127);
  const __m512i e = _mm512_cvttps_epi32(EigenMin(EigenMax(exponent, min_exponent), max_exponent));
  __m512i b = _mm512_srai_epi32(e, 2);
  __m512 c = _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_add_epi32(b, bias), 23));
  __m512 out = _mm512_mul_ps(_mm512_mul_ps(_mm512_mul_ps(a, c), c), c);
  b = _mm512_sub_epi32(_mm512_sub_epi32(_mm512_sub_epi32(e, b), b), b);
  c = _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_add_epi32(b, bias), 23));
  return _mm512_mul_ps(out, c);
}

// Eigen 3.4's pexp_float (GenericPacketMathFunctions.h) on 16 lanes: the same operations in the
// same order as its Packet8f version (pmadd is an FMA in this build, pfloor a round down).
ASSISTOPT_AVX512 inline __m512 EigenExp(__m512 x_in) {
  const __m512 x = EigenMax(EigenMin(x_in, _mm512_set1_ps(88.723f)), _mm512_set1_ps(-88.723f));
  const __m512 m = _mm512_roundscale_ps(
      _mm512_fmadd_ps(x, _mm512_set1_ps(1.44269504088896341f), _mm512_set1_ps(0.5f)),
      _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fmadd_ps(m, _mm512_set1_ps(-0.693359375f), x);
  r = _mm512_fmadd_ps(m, _mm512_set1_ps(2.12194440e-4f), r);
  const __m512 r2 = _mm512_mul_ps(r, r);
  const __m512 r3 = _mm512_mul_ps(r2, r);
  __m512 y = _mm512_fmadd_ps(_mm512_set1_ps(1.9875691500E-4f), r, _mm512_set1_ps(1.3981999507E-3f));
  __m512 y1 =
      _mm512_fmadd_ps(_mm512_set1_ps(4.1665795894E-2f), r, _mm512_set1_ps(1.6666665459E-1f));
  const __m512 y2 = _mm512_add_ps(r, _mm512_set1_ps(1.0f));
  y = _mm512_fmadd_ps(y, r, _mm512_set1_ps(8.3334519073E-3f));
  y1 = _mm512_fmadd_ps(y1, r, _mm512_set1_ps(5.0000001201E-1f));
  y = _mm512_fmadd_ps(y, r3, y1);
  y = _mm512_fmadd_ps(y, r2, y2);
  return EigenMax(EigenLdexp(y, m), x_in);
}

// ActivateGates' two expressions (lstm.cc), packet and scalar: (1 + exp(-z))^-1 and
// FastTanh's 1 - 2 / (exp(2 z) + 1). pnegate is 0 - z in this build.
struct SigmoidOp {
  ASSISTOPT_AVX512 static __m512 Packet(__m512 z) {
    const __m512 one = _mm512_set1_ps(1.0f);
    return _mm512_div_ps(one, _mm512_add_ps(one, EigenExp(_mm512_sub_ps(_mm512_setzero_ps(), z))));
  }
  static float Scalar(float z) { return 1.0f / (1.0f + std::exp(-z)); }
};
struct TanhOp {
  ASSISTOPT_AVX512 static __m512 Packet(__m512 z) {
    const __m512 one = _mm512_set1_ps(1.0f), two = _mm512_set1_ps(2.0f);
    return _mm512_sub_ps(one,
                         _mm512_div_ps(two, _mm512_add_ps(EigenExp(_mm512_mul_ps(two, z)), one)));
  }
  static float Scalar(float z) { return 1.0f - 2.0f / (std::exp(2.0f * z) + 1.0f); }
};

// One assignment `rows [r0, r0 + n) of the step's columns = Op(...)` as Eigen's slice-vectorised
// traversal runs it with 8-float packets: per column, the elements before the first 32-byte
// boundary (first_aligned) and after the last full packet by the scalar expression, the rest by
// the packet one; the start moves by (8 - stride % 8) % 8 from one column to the next. The
// packet elements are computed 16 at a time here; each element is on its own, so only which
// path it takes matters.
template <typename Op>
ASSISTOPT_AVX512 void ActivateRows(float* first, Index n, Index stride, int columns) {
  const auto address = reinterpret_cast<std::uintptr_t>(first);
  Index start = std::min<Index>(static_cast<Index>((8 - (address / sizeof(float)) % 8) % 8), n);
  const Index step = (8 - stride % 8) % 8;
  for (int col = 0; col < columns; ++col) {
    float* p = first + col * stride;
    const Index end = start + ((n - start) & ~Index(7));
    for (Index i = start; i < end; i += 16) {
      const __mmask16 mask = RowMask(end - i);
      _mm512_mask_storeu_ps(p + i, mask, Op::Packet(_mm512_maskz_loadu_ps(mask, p + i)));
    }
    for (Index i = 0; i < start; ++i) p[i] = Op::Scalar(p[i]);
    for (Index i = end; i < n; ++i) p[i] = Op::Scalar(p[i]);
    start = std::min<Index>((start + step) % 8, n);
  }
}

// CellBackwardEigen's expressions (lstm.cc) for 16 rows of one column, with the contractions GCC
// made in them in this build (read from its code): 1 - x^2 as one fnmadd, d_c's last product and
// sum as one FMA, every other product rounded on its own, left to right.
ASSISTOPT_AVX512 inline void CellBackwardRows(Index h, Index k, __mmask16 mask, const float* a,
                                              const float* c_prev, const float* tanh_c,
                                              const float* d_hidden, const float* d_h_next,
                                              float* d_h, float* d_c, float* d_c_next, float* da) {
  const __m512 one = _mm512_set1_ps(1.0f);
  const __m512 i = _mm512_maskz_loadu_ps(mask, a + k);
  const __m512 f = _mm512_maskz_loadu_ps(mask, a + h + k);
  const __m512 g = _mm512_maskz_loadu_ps(mask, a + 2 * h + k);
  const __m512 o = _mm512_maskz_loadu_ps(mask, a + 3 * h + k);
  const __m512 tc = _mm512_maskz_loadu_ps(mask, tanh_c + k);
  const __m512 dh = _mm512_add_ps(_mm512_maskz_loadu_ps(mask, d_hidden + k),
                                  _mm512_maskz_loadu_ps(mask, d_h_next + k));
  _mm512_mask_storeu_ps(d_h + k, mask, dh);
  const __m512 dc = _mm512_fmadd_ps(_mm512_mul_ps(dh, o), _mm512_fnmadd_ps(tc, tc, one),
                                    _mm512_maskz_loadu_ps(mask, d_c_next + k));
  _mm512_mask_storeu_ps(d_c + k, mask, dc);
  const __m512 d_o = _mm512_mul_ps(_mm512_mul_ps(_mm512_mul_ps(dh, tc), o), _mm512_sub_ps(one, o));
  const __m512 d_i = _mm512_mul_ps(_mm512_mul_ps(_mm512_mul_ps(dc, g), i), _mm512_sub_ps(one, i));
  const __m512 d_g = _mm512_mul_ps(_mm512_mul_ps(dc, i), _mm512_fnmadd_ps(g, g, one));
  _mm512_mask_storeu_ps(da + 3 * h + k, mask, d_o);
  _mm512_mask_storeu_ps(da + k, mask, d_i);
  _mm512_mask_storeu_ps(da + 2 * h + k, mask, d_g);
  if (c_prev) {
    const __m512 d_f =
        _mm512_mul_ps(_mm512_mul_ps(_mm512_mul_ps(dc, _mm512_maskz_loadu_ps(mask, c_prev + k)), f),
                      _mm512_sub_ps(one, f));
    _mm512_mask_storeu_ps(da + h + k, mask, d_f);
    _mm512_mask_storeu_ps(d_c_next + k, mask, _mm512_mul_ps(dc, f));
  } else {
    _mm512_mask_storeu_ps(da + h + k, mask, _mm512_setzero_ps());
  }
}

// CellForward's body (below).
ASSISTOPT_AVX512 void CellForwardColumns(int h, int batch, const float* gates, const float* c_prev,
                                         float* c, float* tanh_c, float* hidden) {
  const Index hh = h, stride = 4 * hh;
  for (int b = 0; b < batch; ++b) {
    const float* a = gates + b * stride;
    for (Index k = 0; k < hh; k += 16) {
      const __mmask16 mask = RowMask(hh - k);
      const __m512 i = _mm512_maskz_loadu_ps(mask, a + k);
      const __m512 g = _mm512_maskz_loadu_ps(mask, a + 2 * hh + k);
      // f c_prev + i g as GCC contracted it (checked on every element): f c_prev rounded, i g
      // fused into the sum
      const __m512 cell =
          c_prev ? _mm512_fmadd_ps(i, g,
                                   Product(_mm512_maskz_loadu_ps(mask, a + hh + k),
                                           _mm512_maskz_loadu_ps(mask, c_prev + b * hh + k)))
                 : _mm512_mul_ps(i, g);
      _mm512_mask_storeu_ps(c + b * hh + k, mask, cell);
      _mm512_mask_storeu_ps(tanh_c + b * hh + k, mask, cell);
    }
  }
  // tanh_c's destination and source are contiguous: Eigen's linear traversal, one split over the
  // whole H x B block (the slice traversal's split for one column of that length).
  ActivateRows<TanhOp>(tanh_c, hh * batch, hh * batch, 1);
  for (int b = 0; b < batch; ++b) {
    const float* o = gates + b * stride + 3 * hh;
    for (Index k = 0; k < hh; k += 16) {
      const __mmask16 mask = RowMask(hh - k);
      _mm512_mask_storeu_ps(hidden + b * hh + k, mask,
                            _mm512_mul_ps(_mm512_maskz_loadu_ps(mask, o + k),
                                          _mm512_maskz_loadu_ps(mask, tanh_c + b * hh + k)));
    }
  }
}

}  // namespace
#pragma GCC diagnostic pop
#endif

bool CellBackward(int h, int batch, const float* gates, const float* c_prev, const float* tanh_c,
                  const float* d_hidden, const float* d_h_next, float* d_h, float* d_c,
                  float* d_c_next, float* d_gates) {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  if (h <= 0 || batch <= 0) return false;
  const Index hh = h, stride = 4 * hh;
  for (int b = 0; b < batch; ++b) {
    const Index col = b * hh;
    for (Index k = 0; k < hh; k += 16) {
      CellBackwardRows(hh, k, RowMask(hh - k), gates + b * stride, c_prev ? c_prev + col : nullptr,
                       tanh_c + col, d_hidden + col, d_h_next + col, d_h + col, d_c + col,
                       d_c_next + col, d_gates + b * stride);
    }
  }
  return true;
#else
  (void)h, (void)batch, (void)gates, (void)c_prev, (void)tanh_c, (void)d_hidden, (void)d_h_next,
      (void)d_h, (void)d_c, (void)d_c_next, (void)d_gates;
  return false;
#endif
}

bool CellForward(int h, int batch, const float* gates, const float* c_prev, float* c, float* tanh_c,
                 float* hidden) {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  if (h <= 0 || batch <= 0 || reinterpret_cast<std::uintptr_t>(tanh_c) % sizeof(float) != 0)
    return false;
  CellForwardColumns(h, batch, gates, c_prev, c, tanh_c, hidden);
  return true;
#else
  (void)h, (void)batch, (void)gates, (void)c_prev, (void)c, (void)tanh_c, (void)hidden;
  return false;
#endif
}

bool ActivateGates(int h, int batch, float* gates) {
#if ASSISTOPT_EIGEN_EXACT_KERNELS
  // Eigen falls back to its coefficient loop for a pointer not aligned on a float; never here.
  if (h <= 0 || batch <= 0 || reinterpret_cast<std::uintptr_t>(gates) % sizeof(float) != 0)
    return false;
  const Index stride = 4 * static_cast<Index>(h);
  ActivateRows<SigmoidOp>(gates, 2 * h, stride, batch);      // i, f
  ActivateRows<TanhOp>(gates + 2 * h, h, stride, batch);     // g
  ActivateRows<SigmoidOp>(gates + 3 * h, h, stride, batch);  // o
  return true;
#else
  (void)h, (void)batch, (void)gates;
  return false;
#endif
}

}  // namespace assistopt::core::training_kernels
