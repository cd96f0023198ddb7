// The policy network, templated on the number type (RTNeural-like): layers with
// compile-time sizes, each with one forward(), over a number-type policy that
// supplies the arithmetic (F32 or Fixed). The topology (SPEC §3) is written once:
//   ARC:  LSTM 12->20 over the window from zero state, h -> Dense 20->200 ReLU
//         -> Dense 200->200 ReLU -> Dense 200->1 tanh
//   DDPG: newest observation -> Dense 12->200 ReLU -> 200->200 ReLU -> 200->1 tanh
// Gates i, f, c, o (Keras): c = f*c + i*tanh(z_c), h = o*tanh(c).
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "arcpilot/fw/activation_f32.hpp"
#include "arcpilot/fw/activation_tables.hpp"
#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/fixed_point.hpp"

// Host builds (x86-64-v3) run the float32 layers as AVX2/FMA kernels; the
// Cortex-M4F and any other build run the scalar loops, which compute the same
// sums bit for bit.
#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define ARCPILOT_NN_AVX2 1
#else
#define ARCPILOT_NN_AVX2 0
#endif

namespace arcpilot::fw {

using Observation = std::array<float, arch::kObsDim>;
using ObsWindow = std::array<Observation, arch::kWindow>;  // [0] oldest .. [kWindow-1] newest

namespace nn {

inline constexpr std::size_t kGateRows = arch::kLstmGates * arch::kLstmUnits;
inline constexpr std::size_t kU = arch::kLstmUnits;
inline constexpr std::size_t kH = arch::kHidden;

// Largest |value| seen at each activation point (float path), for calibration.
struct ActRange {
  std::array<float, kActPointCount> max_abs{};
  void note(ActPoint p, const float* v, std::size_t n) {
    float& m = max_abs[static_cast<std::size_t>(p)];
    for (std::size_t i = 0; i < n; ++i) {
      const float a = v[i] < 0 ? -v[i] : v[i];
      m = a > m ? a : m;
    }
  }
};

// ---------------------------------------------------------------- float32
// Every float32 row sum is one fixed sequence of IEEE operations, whatever the
// machine. A row has n terms w[i] x[i], n % 4 == 0 (a Dense row: W x; an LSTM
// gate row: [Wx Wh] [x; h], n = 12 + 20, or Wx x alone, n = 12, at the first
// step, whose h is zero):
//   p[i mod 8] = fma(w[i], x[i], p[i mod 8]) for i = 0 .. n - 1 in order,
//   from p[k] = +0; the sum is ((p0 + p4) + (p1 + p5)) + ((p2 + p6) + (p3 + p7));
// then the bias is added (and ReLU applied, for the hidden Dense layers).
// p[0..7] is one AVX register per row; the Cortex-M4F's VFMA and x86's FMA
// round once per term, so the host and the image agree exactly.
namespace f32k {

inline float fmac(float a, float b, float c) { return __builtin_fmaf(a, b, c); }

// ReLU with NaN propagating and -0 -> +0.
inline float relu(float v) { return v > 0.0f ? v : (v == v ? 0.0f : v); }

// The reference: one row's p[0..7], plain loops (the Cortex-M4F's kernel).
struct Partials {
  float p[8] = {};

  // Terms First .. First + N - 1 of the row, from w and x.
  template <std::size_t N, std::size_t First = 0>
  void add(const float* __restrict w, const float* __restrict x) {
    static_assert(N % 4 == 0 && First % 4 == 0);
    if constexpr (First % 8 == 0) {
      constexpr std::size_t kMain = N / 8 * 8;
      for (std::size_t i = 0; i < kMain; i += 8) {
        p[0] = fmac(w[i], x[i], p[0]);
        p[1] = fmac(w[i + 1], x[i + 1], p[1]);
        p[2] = fmac(w[i + 2], x[i + 2], p[2]);
        p[3] = fmac(w[i + 3], x[i + 3], p[3]);
        p[4] = fmac(w[i + 4], x[i + 4], p[4]);
        p[5] = fmac(w[i + 5], x[i + 5], p[5]);
        p[6] = fmac(w[i + 6], x[i + 6], p[6]);
        p[7] = fmac(w[i + 7], x[i + 7], p[7]);
      }
      if constexpr (N % 8 != 0) {
        p[0] = fmac(w[kMain], x[kMain], p[0]);
        p[1] = fmac(w[kMain + 1], x[kMain + 1], p[1]);
        p[2] = fmac(w[kMain + 2], x[kMain + 2], p[2]);
        p[3] = fmac(w[kMain + 3], x[kMain + 3], p[3]);
      }
    } else {
      static_assert(N <= 32, "short segments only");
#pragma GCC unroll 32
      for (std::size_t i = 0; i < N; ++i) p[(First + i) % 8] = fmac(w[i], x[i], p[(First + i) % 8]);
    }
  }
  float sum() const { return ((p[0] + p[4]) + (p[1] + p[5])) + ((p[2] + p[6]) + (p[3] + p[7])); }
};

// y = act(W x + b), W row-major [Out][In].
template <std::size_t In, std::size_t Out, bool Relu>
void dense_scalar(const float* __restrict w, const float* __restrict b, const float* __restrict x,
                  float* __restrict y) {
  for (std::size_t j = 0; j < Out; ++j) {
    Partials a;
    a.add<In>(w + j * In, x);
    const float v = a.sum() + b[j];
    y[j] = Relu ? relu(v) : v;
  }
}

// z = [Wx Wh] [x; h] + b over the gate rows, Wx [G][D] and Wh [G][U]; `first`: h is zero.
template <std::size_t D, std::size_t U, std::size_t G>
void gates_scalar(const float* __restrict wx, const float* __restrict wh, const float* __restrict b,
                  const float* __restrict x, const float* __restrict h, bool first, float* __restrict z) {
  for (std::size_t j = 0; j < G; ++j) {
    Partials a;
    a.add<D>(wx + j * D, x);
    if (!first) a.add<U, D>(wh + j * U, h);
    z[j] = a.sum() + b[j];
  }
}

#if ARCPILOT_NN_AVX2
// The same sums for Rows consecutive rows at once: row k's p[0..7] in one
// register, each 8-term piece of x loaded once for all rows. Loads are
// unaligned: tensors are 16-byte aligned (parse_blob), rows of 12 or 20 terms
// only 16.
template <std::size_t Rows>
struct RowPartials {
  static_assert(Rows == 8 || Rows == 1);
  __m256 p[Rows];

  RowPartials() {
    for (auto& v : p) v = _mm256_setzero_ps();
  }

  // Terms 0 .. N - 1 (Wx x, or a Dense row); the last four, when N % 8 == 4,
  // go to p[0..3] alone.
  template <std::size_t N>
  [[gnu::always_inline]] void add(const float* __restrict r, const float* __restrict x) {
    static_assert(N % 4 == 0);
    constexpr std::size_t kMain = N / 8 * 8;
    add_pieces<N>(r, x, 0, kMain);
    if constexpr (N % 8 != 0) {
      const __m128 xv = _mm_loadu_ps(x + kMain);
      for (std::size_t k = 0; k < Rows; ++k) {
        const __m128 lo = _mm_fmadd_ps(_mm_loadu_ps(r + k * N + kMain), xv, _mm256_castps256_ps128(p[k]));
        p[k] = _mm256_insertf128_ps(p[k], lo, 0);
      }
    }
  }

  // The whole row [Wx Wh] [x; h] with D % 8 == 4: the piece that straddles
  // the two (Wx's last four terms beside Wh's first four) comes from `joined`,
  // [rows][8] copied at bind, so that every load is one piece.
  template <std::size_t D, std::size_t U>
  [[gnu::always_inline]] void add_joined(const float* __restrict wx, const float* __restrict joined,
                                         const float* __restrict wh, const float* __restrict x,
                                         const float* __restrict h) {
    static_assert(D % 8 == 4 && (D + U) % 8 == 0);
    constexpr std::size_t kMainX = D / 8 * 8;
    add_pieces<D>(wx, x, 0, kMainX);
    const __m256 xh = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(x + kMainX)), _mm_loadu_ps(h), 1);
    for (std::size_t k = 0; k < Rows; ++k) p[k] = _mm256_fmadd_ps(_mm256_load_ps(joined + 8 * k), xh, p[k]);
    add_pieces<U>(wh, h, 4, U);
  }

  // Terms from .. to - 1 (eight at a time) of rows N terms apart.
  template <std::size_t N>
  [[gnu::always_inline]] void add_pieces(const float* __restrict r, const float* __restrict x, std::size_t from,
                                         std::size_t to) {
    for (std::size_t i = from; i < to; i += 8) {
      const __m256 xv = _mm256_loadu_ps(x + i);
      for (std::size_t k = 0; k < Rows; ++k) p[k] = _mm256_fmadd_ps(_mm256_loadu_ps(r + k * N + i), xv, p[k]);
    }
  }

  // The eight row sums, lane k = row k (Rows == 8): the pairings of sum(),
  // two rows per register at each level, then the lanes put back in order.
  [[gnu::always_inline]] __m256 sums8() const {
    __m256 s[4];  // rows 2m, 2m + 1: {p0 + p4, p1 + p5, p2 + p6, p3 + p7} each
    for (std::size_t m = 0; m < 4; ++m) {
      const __m256 a = p[2 * m], b = p[2 * m + 1];
      s[m] = _mm256_add_ps(_mm256_permute2f128_ps(a, b, 0x20), _mm256_permute2f128_ps(a, b, 0x31));
    }
    // {s0 + s1, s2 + s3} of rows (0, 2 | 1, 3) and (4, 6 | 5, 7).
    const __m256 t0 = _mm256_add_ps(_mm256_shuffle_ps(s[0], s[1], _MM_SHUFFLE(2, 0, 2, 0)),
                                    _mm256_shuffle_ps(s[0], s[1], _MM_SHUFFLE(3, 1, 3, 1)));
    const __m256 t1 = _mm256_add_ps(_mm256_shuffle_ps(s[2], s[3], _MM_SHUFFLE(2, 0, 2, 0)),
                                    _mm256_shuffle_ps(s[2], s[3], _MM_SHUFFLE(3, 1, 3, 1)));
    // Lanes: rows 0, 2, 4, 6 | 1, 3, 5, 7.
    const __m256 u = _mm256_add_ps(_mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(2, 0, 2, 0)),
                                   _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 1, 3, 1)));
    return _mm256_permutevar8x32_ps(u, _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7));
  }

  float sum1() const {  // Rows == 1
    const __m128 s = _mm_add_ps(_mm256_castps256_ps128(p[0]), _mm256_extractf128_ps(p[0], 1));
    return (s[0] + s[1]) + (s[2] + s[3]);
  }
};

// ReLU eight lanes at a time, as relu(): v > 0 ? v : (v is NaN ? v : +0).
inline __m256 relu8(__m256 v) {
  const __m256 keep = _mm256_or_ps(_mm256_cmp_ps(v, _mm256_setzero_ps(), _CMP_GT_OQ), _mm256_cmp_ps(v, v, _CMP_UNORD_Q));
  return _mm256_and_ps(v, keep);
}

template <std::size_t In, std::size_t Out, bool Relu>
void dense_avx2(const float* __restrict w, const float* __restrict b, const float* __restrict x, float* __restrict y) {
  if constexpr (Out % 8 == 0) {
    for (std::size_t j = 0; j < Out; j += 8) {
      RowPartials<8> a;
      a.template add<In>(w + j * In, x);
      const __m256 v = _mm256_add_ps(a.sums8(), _mm256_loadu_ps(b + j));
      _mm256_storeu_ps(y + j, Relu ? relu8(v) : v);
    }
  } else {
    for (std::size_t j = 0; j < Out; ++j) {
      RowPartials<1> a;
      a.template add<In>(w + j * In, x);
      const float v = a.sum1() + b[j];
      y[j] = Relu ? relu(v) : v;
    }
  }
}

// `joined` [G][8]: row j's Wx[j][D - 4 .. D - 1] then Wh[j][0 .. 3] (Lstm binds it).
template <std::size_t D, std::size_t U, std::size_t G>
void gates_avx2(const float* __restrict wx, const float* __restrict wh, const float* __restrict joined,
                const float* __restrict b, const float* __restrict x, const float* __restrict h, bool first,
                float* __restrict z) {
  static_assert(G % 8 == 0);
  for (std::size_t j = 0; j < G; j += 8) {
    RowPartials<8> a;
    if (first) {
      a.template add<D>(wx + j * D, x);
    } else {
      a.template add_joined<D, U>(wx + j * D, joined + j * 8, wh + j * U, x, h);
    }
    _mm256_storeu_ps(z + j, _mm256_add_ps(a.sums8(), _mm256_loadu_ps(b + j)));
  }
}
#endif

}  // namespace f32k

struct F32 {
  using value = float;
  using weight = float;
  static constexpr NumberType kType = NumberType::kF32;
  struct DenseQ {
    void set(const QFormats&, arch::Tensor, arch::Tensor, ActPoint, ActPoint) {}
  };
  struct LstmQ {
    void set(const QFormats&) {}
#if ARCPILOT_NN_AVX2
    // The gate rows' straddling pieces (see gates_avx2), copied from the blob.
    alignas(32) float joined[kGateRows][8] = {};
    void bind(const weight* wx, const weight* wh) {
      for (std::size_t j = 0; j < kGateRows; ++j) {
        for (std::size_t k = 0; k < 4; ++k) {
          joined[j][k] = wx[j * arch::kObsDim + arch::kObsDim - 4 + k];
          joined[j][4 + k] = wh[j * kU + k];
        }
      }
    }
#else
    void bind(const weight*, const weight*) {}
#endif
  };

  static void input(const Observation& o, value* x, const LstmQ&) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = o[i];
  }
  static void input(const Observation& o, value* x, const DenseQ&) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = o[i];
  }

  template <std::size_t In, std::size_t Out, bool Relu>
  static void dense(const weight* w, const weight* b, const DenseQ&, const value* x, value* y) {
#if ARCPILOT_NN_AVX2
    f32k::dense_avx2<In, Out, Relu>(w, b, x, y);
#else
    f32k::dense_scalar<In, Out, Relu>(w, b, x, y);
#endif
  }

  // z = [Wx Wh] [x; h] + b, one row sum per gate; `first` = h is zero (Wx x alone).
  static void gates(const weight* wx, const weight* wh, const weight* b, const LstmQ& q, const value* x,
                    const value* h, bool first, value* z) {
#if ARCPILOT_NN_AVX2
    f32k::gates_avx2<arch::kObsDim, kU, kGateRows>(wx, wh, &q.joined[0][0], b, x, h, first, z);
#else
    (void)q;
    f32k::gates_scalar<arch::kObsDim, kU, kGateRows>(wx, wh, b, x, h, first, z);
#endif
  }

  // In place: z (gate pre-activations) -> gate values; then c and h updated.
  static void cell(value* z, value* c, value* h, bool first, const LstmQ&) {
    // sigmoid(x) = 0.5 + 0.5 tanh(x / 2)
    act::tanh_affine(z, z, 2 * kU, 0.5f, 0.5f, 0.5f);
    act::tanh_affine(z + 2 * kU, z + 2 * kU, kU, 1.0f, 1.0f, 0.0f);
    act::tanh_affine(z + 3 * kU, z + 3 * kU, kU, 0.5f, 0.5f, 0.5f);
    for (std::size_t j = 0; j < kU; ++j) {
      const float fc = first ? 0.0f : z[kU + j] * c[j];
      c[j] = fc + z[j] * z[2 * kU + j];
    }
    float tc[kU];
    act::tanh_affine(c, tc, kU, 1.0f, 1.0f, 0.0f);
    for (std::size_t j = 0; j < kU; ++j) h[j] = z[3 * kU + j] * tc[j];
  }

  static float output(value pre, const DenseQ&) { return act::tanh_f32(pre); }
};

// ---------------------------------------------------------------- fixed point
struct Fixed {
  using value = std::int16_t;
  using weight = std::int16_t;
  static constexpr NumberType kType = NumberType::kFixed;

  // y = requant(W x + b): the bias joins the exact sum at the larger fraction.
  struct DenseQ {
    int in = 0, out = 0;    // input and output fractions
    int sum = 0;            // fraction of the combined sum
    int sum_mul_log2 = 0;   // W x is multiplied by 2^this to reach `sum`
    int bias_mul_log2 = 0;  // b likewise
    void set(const QFormats& q, arch::Tensor w, arch::Tensor b, ActPoint x, ActPoint y) {
      in = q.act[static_cast<std::size_t>(x)];
      out = q.act[static_cast<std::size_t>(y)];
      const int fw = q.weight[static_cast<std::size_t>(w)] + in;
      const int fb = q.weight[static_cast<std::size_t>(b)];
      sum = fw > fb ? fw : fb;
      sum_mul_log2 = sum - fw;
      bias_mul_log2 = sum - fb;
    }
  };
  struct LstmQ {
    int in = 0, hidden = 0, pre = 0, cell = 0;
    int sum = 0, x_mul_log2 = 0, h_mul_log2 = 0, b_mul_log2 = 0;
    void bind(const weight*, const weight*) {}
    void set(const QFormats& q) {
      in = q.act[static_cast<std::size_t>(ActPoint::kInput)];
      hidden = q.act[static_cast<std::size_t>(ActPoint::kHidden)];
      pre = q.act[static_cast<std::size_t>(ActPoint::kGatePre)];
      cell = q.act[static_cast<std::size_t>(ActPoint::kCell)];
      const int fx = q.weight[static_cast<std::size_t>(arch::Tensor::kLstmWx)] + in;
      const int fh = q.weight[static_cast<std::size_t>(arch::Tensor::kLstmWh)] + hidden;
      const int fb = q.weight[static_cast<std::size_t>(arch::Tensor::kLstmB)];
      sum = fx > fh ? (fx > fb ? fx : fb) : (fh > fb ? fh : fb);
      x_mul_log2 = sum - fx;
      h_mul_log2 = sum - fh;
      b_mul_log2 = sum - fb;
    }
  };

  static void input(const Observation& o, value* x, const LstmQ& q) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = fx::from_float(o[i], q.in);
  }
  static void input(const Observation& o, value* x, const DenseQ& q) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = fx::from_float(o[i], q.in);
  }

  template <std::size_t In, std::size_t Out, bool Relu>
  static void dense(const weight* w, const weight* b, const DenseQ& q, const value* x, value* y) {
    std::int64_t acc[Out];
    fx::matvec_exact<In, Out>(w, x, acc);
    fx::requantize_sums<Out, Relu>(acc, q.sum_mul_log2, nullptr, 0, b, q.bias_mul_log2, q.sum, q.out, y);
  }

  static void gates(const weight* wx, const weight* wh, const weight* b, const LstmQ& q, const value* x,
                    const value* h, bool first, value* z) {
    std::int64_t sx[kGateRows];
    std::int64_t sh[kGateRows];
    fx::matvec_exact<arch::kObsDim, kGateRows>(wx, x, sx);
    if (!first) fx::matvec_exact<kU, kGateRows>(wh, h, sh);
    fx::requantize_sums<kGateRows, false>(sx, q.x_mul_log2, first ? nullptr : sh, q.h_mul_log2, b, q.b_mul_log2,
                                          q.sum, q.pre, z);
  }

  static void cell(value* z, value* c, value* h, bool first, const LstmQ& q) {
    act::activate_q15<2 * kU, true>(z, z, q.pre);
    act::activate_q15<kU, false>(z + 2 * kU, z + 2 * kU, q.pre);
    act::activate_q15<kU, true>(z + 3 * kU, z + 3 * kU, q.pre);
#if defined(__SSE2__)
    cell_update_sse2(z, c, h, first, q);
#else
    // f*c has fraction 15 + cell, i*g has 30: align f*c up to 30 (cell <= 15).
    const std::int64_t mc = std::int64_t{1} << (15 - q.cell);
    for (std::size_t j = 0; j < kU; ++j) {
      const std::int64_t fc = first ? 0 : std::int64_t{z[kU + j]} * c[j] * mc;
      c[j] = fx::requantize(fc + std::int64_t{z[j]} * z[2 * kU + j], 30, q.cell);
    }
    std::int16_t tc[kU];
    act::activate_q15<kU, false>(c, tc, q.cell);
    for (std::size_t j = 0; j < kU; ++j) {
      const std::int64_t oh = std::int64_t{z[3 * kU + j]} * tc[j];
      h[j] = fx::requantize(oh, 30, q.hidden);
    }
#endif
  }

#if defined(__SSE2__)
  // The same integers as the portable loops, four units at a time in int32.
  // With k = 15 - cell, c = sat16(floor((f*c * 2^k + i*g + 2^(14+k)) / 2^(15+k)))
  // = sat16(floor((f*c + floor(i*g / 2^k) + 2^14) / 2^15)) (nested floors; the
  // dropped terms are multiples of 2^k). The gates bound the terms: i, f, o are
  // sigmoids in [1, 32767], g and tanh(c) in [-32767, 32767], c any int16, so
  // |f*c| <= 32767 * 32768, |i*g| <= 32767^2 and the sum plus 2^14 stays below
  // 2^31; |o * tanh(c)| + 2^(29 - hidden) < 2^30 + 2^29. PACKSSDW is sat16.
  static void cell_update_sse2(const value* z, value* c, value* h, bool first, const LstmQ& q) {
    typedef std::int16_t v8hi __attribute__((vector_size(16)));
    typedef std::int32_t v4si __attribute__((vector_size(16)));
    typedef std::int64_t v2di __attribute__((vector_size(16)));
    static_assert(kU % 4 == 0);
    const auto load4 = [](const value* p) {
      std::int64_t t;
      __builtin_memcpy(&t, p, sizeof t);
      return reinterpret_cast<v8hi>(v2di{t, 0});
    };
    const auto store4 = [](value* p, v4si v) {
      const std::int64_t t = reinterpret_cast<v2di>(__builtin_ia32_packssdw128(v, v))[0];
      __builtin_memcpy(p, &t, sizeof t);
    };
    // a[k] * b[k] as int32 for the four low lanes: PMADDWD of (a, 0) and (b, 0) pairs.
    const auto mul4 = [](v8hi a, v8hi b) {
      const v8hi ilv = {0, 8, 1, 9, 2, 10, 3, 11};
      return __builtin_ia32_pmaddwd128(__builtin_shuffle(a, v8hi{}, ilv), __builtin_shuffle(b, v8hi{}, ilv));
    };
    const int k = 15 - q.cell;
    for (std::size_t j = 0; j < kU; j += 4) {
      const v4si fc = first ? v4si{} : mul4(load4(z + kU + j), load4(c + j));
      const v4si ig = mul4(load4(z + j), load4(z + 2 * kU + j));
      store4(c + j, (fc + (ig >> k) + (1 << 14)) >> 15);
    }
    alignas(16) value tc[kU];
    act::activate_q15<kU, false>(c, tc, q.cell);
    const int r = 30 - q.hidden;
    const std::int32_t half = std::int32_t{1} << (r - 1);
    for (std::size_t j = 0; j < kU; j += 4) store4(h + j, (mul4(load4(z + 3 * kU + j), load4(tc + j)) + half) >> r);
  }
#endif


  static float output(value pre, const DenseQ& q) { return fx::to_float(act::tanh_q15(pre, q.out), 15); }
};

// ---------------------------------------------------------------- layers
template <class NT, std::size_t In, std::size_t Out, bool Relu>
struct Dense {
  const typename NT::weight* w = nullptr;  // [Out][In]
  const typename NT::weight* b = nullptr;  // [Out]
  typename NT::DenseQ q{};
  void forward(const typename NT::value* x, typename NT::value* y) const { NT::template dense<In, Out, Relu>(w, b, q, x, y); }
};

template <class NT>
struct Lstm {
  const typename NT::weight* wx = nullptr;  // [80][12]
  const typename NT::weight* wh = nullptr;  // [80][20]
  const typename NT::weight* b = nullptr;   // [80]
  typename NT::LstmQ q{};
  // One step: (x_t, h, c) -> (h, c); z is scratch of kGateRows values.
  void forward(const typename NT::value* x, typename NT::value* h, typename NT::value* c, bool first,
               typename NT::value* z, ActRange* rec = nullptr) const {
    NT::gates(wx, wh, b, q, x, h, first, z);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) rec->note(ActPoint::kGatePre, z, kGateRows);
    }
    NT::cell(z, c, h, first, q);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) {
        rec->note(ActPoint::kInput, x, arch::kObsDim);
        rec->note(ActPoint::kCell, c, kU);
        rec->note(ActPoint::kHidden, h, kU);
      }
    }
  }
};

template <class NT>
struct Scratch {
  using V = typename NT::value;
  alignas(16) V x[arch::kObsDim];
  alignas(16) V z[kGateRows];
  alignas(16) V c[kU];
  alignas(16) V h[kU];
  alignas(16) V y1[kH];
  alignas(16) V y2[kH];
  V out[1];
};

template <class NT>
class PolicyNet {
 public:
  using W = typename NT::weight;
  static constexpr std::size_t kTensorAlign = 16;

  // Points the layers at the tensors of a blob that parse_blob accepted (with
  // info.number_type == NT::kType); `blob` must outlive the net. The kernels
  // read the tensors as 16-byte aligned typed arrays in place: parse_blob
  // rejects a tensor whose address is not a multiple of 16, and bind checks it
  // again (false, net unchanged) rather than trust its caller.
  bool bind(const BlobInfo& info, std::span<const std::uint8_t> blob) {
    for (std::size_t k = 0; k < arch::kTensorCount; ++k) {
      const TensorRef& r = info.tensors[k];
      if (r.count == 0) continue;
      if (r.offset > blob.size() || (blob.size() - r.offset) / sizeof(W) < r.count) return false;
      if (reinterpret_cast<std::uintptr_t>(blob.data() + r.offset) % kTensorAlign != 0) return false;
    }
    algorithm_ = info.algorithm;
    const auto t = [&](arch::Tensor k) {
      const void* p = blob.data() + info.tensors[static_cast<std::size_t>(k)].offset;
      return static_cast<const W*>(__builtin_assume_aligned(p, kTensorAlign));
    };
    lstm_.wx = t(arch::Tensor::kLstmWx);
    lstm_.wh = t(arch::Tensor::kLstmWh);
    lstm_.b = t(arch::Tensor::kLstmB);
    lstm_.q.set(info.q);
    const bool arc = algorithm_ == arch::Algorithm::kArc;
    if (arc) lstm_.q.bind(lstm_.wx, lstm_.wh);  // DDPG blobs have no LSTM tensors
    d1_arc_.w = d1_ddpg_.w = t(arch::Tensor::kDense1W);
    d1_arc_.b = d1_ddpg_.b = t(arch::Tensor::kDense1B);
    d1_arc_.q.set(info.q, arch::Tensor::kDense1W, arch::Tensor::kDense1B, arc ? ActPoint::kHidden : ActPoint::kInput,
                  ActPoint::kDense1);
    d1_ddpg_.q = d1_arc_.q;
    d2_.w = t(arch::Tensor::kDense2W);
    d2_.b = t(arch::Tensor::kDense2B);
    d2_.q.set(info.q, arch::Tensor::kDense2W, arch::Tensor::kDense2B, ActPoint::kDense1, ActPoint::kDense2);
    d3_.w = t(arch::Tensor::kDense3W);
    d3_.b = t(arch::Tensor::kDense3B);
    d3_.q.set(info.q, arch::Tensor::kDense3W, arch::Tensor::kDense3B, ActPoint::kDense2, ActPoint::kOutPre);
    return true;
  }

  // a_n in [-1, 1]; `rec` (float path only) records activation ranges.
  float forward(const ObsWindow& window, Scratch<NT>& s, ActRange* rec = nullptr) const {
    const typename NT::value* head_in = s.h;
    if (algorithm_ == arch::Algorithm::kArc) {
      for (std::size_t t = 0; t < arch::kWindow; ++t) {
        NT::input(window[t], s.x, lstm_.q);
        lstm_.forward(s.x, s.h, s.c, t == 0, s.z, rec);
      }
      d1_arc_.forward(s.h, s.y1);
    } else {
      NT::input(window[arch::kWindow - 1], s.x, d1_ddpg_.q);
      head_in = s.x;
      d1_ddpg_.forward(head_in, s.y1);
      if constexpr (NT::kType == NumberType::kF32) {
        if (rec != nullptr) rec->note(ActPoint::kInput, s.x, arch::kObsDim);
      }
    }
    d2_.forward(s.y1, s.y2);
    d3_.forward(s.y2, s.out);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) {
        rec->note(ActPoint::kDense1, s.y1, kH);
        rec->note(ActPoint::kDense2, s.y2, kH);
        rec->note(ActPoint::kOutPre, s.out, 1);
      }
    }
    return NT::output(s.out[0], d3_.q);
  }

 private:
  arch::Algorithm algorithm_ = arch::Algorithm::kArc;
  Lstm<NT> lstm_{};
  Dense<NT, kU, kH, true> d1_arc_{};
  Dense<NT, arch::kObsDim, kH, true> d1_ddpg_{};
  Dense<NT, kH, kH, true> d2_{};
  Dense<NT, kH, 1, false> d3_{};
};

}  // namespace nn
}  // namespace arcpilot::fw
