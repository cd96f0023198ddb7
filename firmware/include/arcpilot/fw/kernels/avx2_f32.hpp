// Float32 layer kernels for x86-64-v3 (AVX2, FMA), <immintrin.h> only: the sums
// and activations of scalar_f32.hpp bit for bit, eight rows or lanes at a time.
#pragma once

#if !defined(__AVX2__) || !defined(__FMA__)
#error "kernels/avx2_f32.hpp needs AVX2 and FMA (-march=x86-64-v3)"
#endif

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/activation_f32.hpp"
#include "arcpilot/fw/kernels/scalar_f32.hpp"

namespace arcpilot::fw::kernels::avx2 {

// The documented row sums for Rows consecutive rows at once: row k's p[0..7]
// in one register, each 8-term piece of x loaded once for all rows. Loads are
// unaligned: tensors are 16-byte aligned (parse_blob), rows of 12 or 20 terms
// only 16.
template <std::size_t Rows>
struct RowPartials {
  static_assert(Rows == 8 || Rows == 1);
  __m256 p[Rows]{};  // zeros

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

  // The eight row sums, lane k = row k (Rows == 8): the pairings of
  // Partials::sum, two rows per register at each level, then the lanes put
  // back in order.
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

  float sum1() const {  // Rows == 1: s = {p0 + p4, ..}, then (s0 + s1) + (s2 + s3)
    const __m128 s = _mm_add_ps(_mm256_castps256_ps128(p[0]), _mm256_extractf128_ps(p[0], 1));
    const __m128 t = _mm_add_ps(s, _mm_movehdup_ps(s));  // s0 + s1, _, s2 + s3, _
    return _mm_cvtss_f32(_mm_add_ss(t, _mm_movehl_ps(t, t)));
  }
};

// ReLU eight lanes at a time, as scalar::relu: v > 0 ? v : (v is NaN ? v : +0).
inline __m256 relu8(__m256 v) {
  const __m256 keep =
      _mm256_or_ps(_mm256_cmp_ps(v, _mm256_setzero_ps(), _CMP_GT_OQ), _mm256_cmp_ps(v, v, _CMP_UNORD_Q));
  return _mm256_and_ps(v, keep);
}

template <std::size_t In, std::size_t Out, bool Relu>
void dense_f32(const float* __restrict w, const float* __restrict b, const float* __restrict x, float* __restrict y) {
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
      y[j] = Relu ? scalar::relu(v) : v;
    }
  }
}

// The gate rows' straddling pieces: row j's Wx[j][D - 4 .. D - 1] then
// Wh[j][0 .. 3], copied from the blob at bind.
template <std::size_t D, std::size_t U, std::size_t G>
struct GateCacheF32 {
  static_assert(D % 8 == 4 && U >= 4);
  alignas(32) float joined[G][8] = {};
  void bind(const float* wx, const float* wh) {
    for (std::size_t j = 0; j < G; ++j) {
      for (std::size_t k = 0; k < 4; ++k) {
        joined[j][k] = wx[j * D + D - 4 + k];
        joined[j][4 + k] = wh[j * U + k];
      }
    }
  }
};

template <std::size_t D, std::size_t U, std::size_t G>
void gates_f32(const float* __restrict wx, const float* __restrict wh, const GateCacheF32<D, U, G>& cache,
               const float* __restrict b, const float* __restrict x, const float* __restrict h, bool first,
               float* __restrict z) {
  static_assert(G % 8 == 0);
  for (std::size_t j = 0; j < G; j += 8) {
    RowPartials<8> a;
    if (first) {
      a.template add<D>(wx + j * D, x);
    } else {
      a.template add_joined<D, U>(wx + j * D, &cache.joined[j][0], wh + j * U, x, h);
    }
    _mm256_storeu_ps(z + j, _mm256_add_ps(a.sums8(), _mm256_loadu_ps(b + j)));
  }
}

// act::tanh_f32 lane by lane. F8 and F4 give act::exp_poly its arithmetic.
struct F8 {
  __m256 v;
};
struct F4 {
  __m128 v;
};
inline F8 splat(F8, float c) { return {_mm256_set1_ps(c)}; }
inline F4 splat(F4, float c) { return {_mm_set1_ps(c)}; }
inline F8 operator+(F8 a, F8 b) { return {_mm256_add_ps(a.v, b.v)}; }
inline F4 operator+(F4 a, F4 b) { return {_mm_add_ps(a.v, b.v)}; }
inline F8 operator-(F8 a, F8 b) { return {_mm256_sub_ps(a.v, b.v)}; }
inline F4 operator-(F4 a, F4 b) { return {_mm_sub_ps(a.v, b.v)}; }
inline F8 operator*(F8 a, F8 b) { return {_mm256_mul_ps(a.v, b.v)}; }
inline F4 operator*(F4 a, F4 b) { return {_mm_mul_ps(a.v, b.v)}; }
inline F8 operator/(F8 a, F8 b) { return {_mm256_div_ps(a.v, b.v)}; }
inline F4 operator/(F4 a, F4 b) { return {_mm_div_ps(a.v, b.v)}; }
inline F8 operator+(F8 a, float c) { return a + splat(a, c); }
inline F4 operator+(F4 a, float c) { return a + splat(a, c); }
inline F8 operator*(F8 a, float c) { return a * splat(a, c); }
inline F4 operator*(F4 a, float c) { return a * splat(a, c); }
// min(c, a) keeps a NaN a; max(t, c) turns a NaN t into c (MINPS, MAXPS).
inline F8 min_keep_nan(F8 c, F8 a) { return {_mm256_min_ps(c.v, a.v)}; }
inline F4 min_keep_nan(F4 c, F4 a) { return {_mm_min_ps(c.v, a.v)}; }
inline F8 max_drop_nan(F8 t, F8 c) { return {_mm256_max_ps(t.v, c.v)}; }
inline F4 max_drop_nan(F4 t, F4 c) { return {_mm_max_ps(t.v, c.v)}; }
inline F8 bits_and(F8 a, F8 b) { return {_mm256_and_ps(a.v, b.v)}; }
inline F4 bits_and(F4 a, F4 b) { return {_mm_and_ps(a.v, b.v)}; }
inline F8 bits_or(F8 a, F8 b) { return {_mm256_or_ps(a.v, b.v)}; }
inline F4 bits_or(F4 a, F4 b) { return {_mm_or_ps(a.v, b.v)}; }
inline F8 bits_andnot(F8 a, F8 b) { return {_mm256_andnot_ps(a.v, b.v)}; }  // ~a & b
inline F4 bits_andnot(F4 a, F4 b) { return {_mm_andnot_ps(a.v, b.v)}; }
// n = (int) t, truncating; nf = (float) n; returns 2^-n, n in [0, 26].
inline F8 exp2_neg(F8 t, F8& nf) {
  const __m256i n = _mm256_cvttps_epi32(t.v);
  nf.v = _mm256_cvtepi32_ps(n);
  return {_mm256_castsi256_ps(_mm256_slli_epi32(_mm256_sub_epi32(_mm256_set1_epi32(127), n), 23))};
}
inline F4 exp2_neg(F4 t, F4& nf) {
  const __m128i n = _mm_cvttps_epi32(t.v);
  nf.v = _mm_cvtepi32_ps(n);
  return {_mm_castsi128_ps(_mm_slli_epi32(_mm_sub_epi32(_mm_set1_epi32(127), n), 23))};
}

template <class V>
inline V tanh_lanes(V x) {
  const V sign_bit = splat(x, -0.0f);
  const V sign = bits_and(x, sign_bit);
  V a = bits_andnot(sign_bit, x);
  a = min_keep_nan(splat(x, 9.0f), a);  // a > 9 ? 9 : a
  const V y = a * -2.0f;
  V t = a * 2.88539008f;
  t = max_drop_nan(t, splat(x, 0.0f));  // t >= 0 ? t : 0
  V nf{};
  const V scale = exp2_neg(t + 0.5f, nf);
  const V r = (y + nf * 0.693145751953125f) + nf * 1.428606820309417e-6f;
  const V p = act::exp_poly(r);
  const V e = p * scale;
  const V one = splat(x, 1.0f);
  return bits_or((one - e) / (one + e), sign);
}

// Inlined so that the affine constants fold (as * 1 does) into the cell.
template <std::size_t N>
[[gnu::always_inline]] inline void tanh_affine(const float* in, float* out, float k, float s, float o) {
  constexpr std::size_t kN8 = N / 8 * 8, kN4 = N / 4 * 4;
  for (std::size_t i = 0; i < kN8; i += 8) {
    const F8 v = tanh_lanes(F8{_mm256_loadu_ps(in + i)} * k) * s + o;
    _mm256_storeu_ps(out + i, v.v);
  }
  if constexpr (kN4 > kN8) {
    const F4 v = tanh_lanes(F4{_mm_loadu_ps(in + kN8)} * k) * s + o;
    _mm_storeu_ps(out + kN8, v.v);
  }
  for (std::size_t i = kN4; i < N; ++i) out[i] = act::tanh_f32(k * in[i]) * s + o;
}

}  // namespace arcpilot::fw::kernels::avx2
