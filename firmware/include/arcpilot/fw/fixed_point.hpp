// Fixed-point arithmetic of the policy: int16 values with a number of fractional
// bits (Q format), exact int64 sums, one rounding (half up) per requantisation,
// saturation to int16. No float except the two conversions, both exact.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__ARM_FEATURE_DSP)
#include <arm_acle.h>
#endif

namespace arcpilot::fw::fx {

constexpr std::int16_t sat16(std::int64_t v) {
  return static_cast<std::int16_t>(v > 32767 ? 32767 : (v < -32768 ? -32768 : v));
}

// v * 2^-right, rounded half up (right > 0), or v * 2^-right exactly (right <= 0).
// Callers keep |v| * 2^-right below 2^63 (see the Q-format rules).
constexpr std::int64_t shift_round(std::int64_t v, int right) {
  if (right > 0) return (v + (std::int64_t{1} << (right - 1))) >> right;  // arithmetic shift (C++20)
  return v * (std::int64_t{1} << -right);
}

constexpr std::int16_t requantize(std::int64_t v, int from_frac, int to_frac) {
  return sat16(shift_round(v, from_frac - to_frac));
}

// x * 2^frac rounded half away from zero, saturated; NaN maps to 0. Exact: the
// scaling is by a power of two, truncation and the remainder are exact in float.
inline std::int16_t from_float(float x, int frac) {
  if (x != x) return 0;
  const float y = x * static_cast<float>(std::int32_t{1} << frac);
  if (y >= 32767.0f) return 32767;
  if (y <= -32768.0f) return -32768;
  std::int32_t t = static_cast<std::int32_t>(y);
  const float r = y - static_cast<float>(t);
  if (r >= 0.5f) ++t;
  if (r <= -0.5f) --t;
  return sat16(t);
}

// Exact: an int16 and a power of two are both representable in float.
inline float to_float(std::int16_t v, int frac) {
  return static_cast<float>(v) * (1.0f / static_cast<float>(std::int32_t{1} << frac));
}

// y[j] = sum_i W[j][i] * x[i], exactly (the int64 sum; every kernel below
// returns the same integers). W is row-major [Out][In], any alignment of 2.
//
// Portable kernel: x is split as 256 * hi + lo with hi in [-128, 127] and lo
// in [0, 255]. Then |W * hi| <= 2^22 and |W * lo| <= 32768 * 255, so for
// In <= 256 both partial sums (and any sum of a subset of their terms) stay
// below 256 * 2^22 = 2^30 and 256 * 32768 * 255 < 2^31: they fit int32, and
// the int64 result 256 * hi_sum + lo_sum is exact.
template <std::size_t In, std::size_t Out>
void matvec_exact_portable(const std::int16_t* __restrict w, const std::int16_t* __restrict x,
                           std::int64_t* __restrict y) {
  static_assert(In <= 256, "int32 headroom of the split sums");
  std::int16_t hi[In];
  std::int16_t lo[In];
  for (std::size_t i = 0; i < In; ++i) {
    hi[i] = static_cast<std::int16_t>(x[i] >> 8);
    lo[i] = static_cast<std::int16_t>(x[i] & 0xFF);
  }
  constexpr std::size_t kBlocked = Out / 4 * 4;
  for (std::size_t j = 0; j < kBlocked; j += 4) {
    const std::int16_t* r = w + j * In;
    std::int32_t h0 = 0, h1 = 0, h2 = 0, h3 = 0, l0 = 0, l1 = 0, l2 = 0, l3 = 0;
    for (std::size_t i = 0; i < In; ++i) {
      const std::int32_t xh = hi[i];
      const std::int32_t xl = lo[i];
      h0 += r[i] * xh;
      l0 += r[i] * xl;
      h1 += r[In + i] * xh;
      l1 += r[In + i] * xl;
      h2 += r[2 * In + i] * xh;
      l2 += r[2 * In + i] * xl;
      h3 += r[3 * In + i] * xh;
      l3 += r[3 * In + i] * xl;
    }
    y[j] = std::int64_t{h0} * 256 + l0;
    y[j + 1] = std::int64_t{h1} * 256 + l1;
    y[j + 2] = std::int64_t{h2} * 256 + l2;
    y[j + 3] = std::int64_t{h3} * 256 + l3;
  }
  for (std::size_t j = kBlocked; j < Out; ++j) {
    const std::int16_t* r = w + j * In;
    std::int32_t h = 0, l = 0;
    for (std::size_t i = 0; i < In; ++i) {
      h += r[i] * std::int32_t{hi[i]};
      l += r[i] * std::int32_t{lo[i]};
    }
    y[j] = std::int64_t{h} * 256 + l;
  }
}

#if defined(__SSE2__)
// x86 (SSE2, the x86-64 baseline): the same split, eight terms per PMADDWD,
// four rows sharing each x chunk. Each int32 lane of a row's accumulator sums
// a subset of that row's hi (or lo) terms, so the bounds above hold for every
// lane and every sum of lanes. GCC vector types rather than <emmintrin.h>:
// the intrinsics' casts cost GCC 12 a register copy per accumulation.
namespace sse2 {
typedef std::int32_t v4si __attribute__((vector_size(16)));
typedef std::int16_t v8hi __attribute__((vector_size(16)));
typedef std::int64_t v2di __attribute__((vector_size(16)));
typedef std::int16_t v8hi_u __attribute__((vector_size(16), aligned(2), may_alias));
// Chunk c of a row: 8 terms, or the last 4 (upper lanes zero) when In % 8 == 4.
template <std::size_t In>
inline v8hi chunk(const std::int16_t* r, std::size_t c) {
  if (In % 8 != 0 && c == In / 8) {
    // One 64-bit load (MOVQ); building the vector in memory would stall store forwarding.
    std::int64_t t;
    __builtin_memcpy(&t, r + 8 * c, sizeof t);
    return reinterpret_cast<v8hi>(v2di{t, 0});
  }
  return *static_cast<const v8hi_u*>(static_cast<const void*>(r + 8 * c));
}
inline v4si madd(v8hi a, v8hi b) { return __builtin_ia32_pmaddwd128(a, b); }
// {sum(a), sum(b), sum(c), sum(d)}.
inline v4si hsum4(v4si a, v4si b, v4si c, v4si d) {
  const v4si ab = __builtin_shuffle(a, b, v4si{0, 4, 1, 5}) + __builtin_shuffle(a, b, v4si{2, 6, 3, 7});
  const v4si cd = __builtin_shuffle(c, d, v4si{0, 4, 1, 5}) + __builtin_shuffle(c, d, v4si{2, 6, 3, 7});
  return __builtin_shuffle(ab, cd, v4si{0, 1, 4, 5}) + __builtin_shuffle(ab, cd, v4si{2, 3, 6, 7});
}
// y[0..3] = 256 * h + l in int64. SSE2 has no 32 -> 64 bit sign extension:
// each value is interleaved with its sign mask.
inline void store_combined(v4si h, v4si l, std::int64_t* y) {
  const v4si zero = {};
  const v4si hm = h < zero, lm = l < zero;
  const v2di lo2 = (reinterpret_cast<v2di>(__builtin_shuffle(h, hm, v4si{0, 4, 1, 5})) << 8) +
                   reinterpret_cast<v2di>(__builtin_shuffle(l, lm, v4si{0, 4, 1, 5}));
  const v2di hi2 = (reinterpret_cast<v2di>(__builtin_shuffle(h, hm, v4si{2, 6, 3, 7})) << 8) +
                   reinterpret_cast<v2di>(__builtin_shuffle(l, lm, v4si{2, 6, 3, 7}));
  __builtin_memcpy(y, &lo2, sizeof lo2);
  __builtin_memcpy(y + 2, &hi2, sizeof hi2);
}
}  // namespace sse2

template <std::size_t In, std::size_t Out>
void matvec_exact_sse2(const std::int16_t* __restrict w, const std::int16_t* __restrict x,
                       std::int64_t* __restrict y) {
  using sse2::v4si;
  using sse2::v8hi;
  static_assert(In <= 256, "int32 headroom of the split sums");
  static_assert(In % 4 == 0, "rows are read in chunks of 8 and 4 terms");
  constexpr std::size_t kChunks = (In + 7) / 8;
  v8hi xh[kChunks], xl[kChunks];
  for (std::size_t c = 0; c < kChunks; ++c) {
    const v8hi v = sse2::chunk<In>(x, c);
    xh[c] = v >> 8;
    xl[c] = v & 0xFF;
  }
  constexpr std::size_t kBlocked = Out / 4 * 4;
  for (std::size_t j = 0; j < kBlocked; j += 4) {
    const std::int16_t* r = w + j * In;
    v4si h0 = {}, h1 = {}, h2 = {}, h3 = {}, l0 = {}, l1 = {}, l2 = {}, l3 = {};
#pragma GCC unroll 5
    for (std::size_t c = 0; c < kChunks; ++c) {
      const v8hi w0 = sse2::chunk<In>(r, c), w1 = sse2::chunk<In>(r + In, c);
      const v8hi w2 = sse2::chunk<In>(r + 2 * In, c), w3 = sse2::chunk<In>(r + 3 * In, c);
      h0 += sse2::madd(w0, xh[c]);
      l0 += sse2::madd(w0, xl[c]);
      h1 += sse2::madd(w1, xh[c]);
      l1 += sse2::madd(w1, xl[c]);
      h2 += sse2::madd(w2, xh[c]);
      l2 += sse2::madd(w2, xl[c]);
      h3 += sse2::madd(w3, xh[c]);
      l3 += sse2::madd(w3, xl[c]);
    }
    sse2::store_combined(sse2::hsum4(h0, h1, h2, h3), sse2::hsum4(l0, l1, l2, l3), y + j);
  }
  for (std::size_t j = kBlocked; j < Out; ++j) {
    const std::int16_t* r = w + j * In;
    v4si h = {}, l = {};
    for (std::size_t c = 0; c < kChunks; ++c) {
      const v8hi wv = sse2::chunk<In>(r, c);
      h += sse2::madd(wv, xh[c]);
      l += sse2::madd(wv, xl[c]);
    }
    y[j] = std::int64_t{(h[0] + h[1]) + (h[2] + h[3])} * 256 + ((l[0] + l[1]) + (l[2] + l[3]));
  }
}
#endif

#if defined(__AVX2__)
// x86-64-v3 (AVX2): the SSE2 kernel at twice the width, sixteen terms per
// VPMADDWD. Same split, same bounds: each int32 lane (and each sum of lanes
// in hsum4) of a row's accumulator sums a subset of that row's hi (or lo) terms.
namespace avx2 {
typedef std::int32_t v8si __attribute__((vector_size(32)));
typedef std::int16_t v16hi __attribute__((vector_size(32)));
typedef std::int64_t v4di __attribute__((vector_size(32)));
typedef std::int16_t v16hi_u __attribute__((vector_size(32), aligned(2), may_alias));
typedef std::int16_t v8hi_u __attribute__((vector_size(16), aligned(2), may_alias));
using sse2::v4si;
using sse2::v8hi;
// Chunk c of a row: 16 terms, or the In % 16 (4, 8 or 12) of the last chunk
// with the upper lanes zero (VEX loads of 64 or 128 bits zero the rest).
// Unless Exact (the row is the matrix's last), a 4- or 12-term tail is read
// as 16 terms in one load instead of one or two narrower ones: the terms past
// the row belong to the next row (when they fit in one: 16 - tail <= In) and
// meet x's zero lanes, so they add 0.
template <std::size_t In, bool Exact>
inline v16hi chunk(const std::int16_t* r, std::size_t c) {
  constexpr std::size_t kTail = In % 16;
  constexpr bool kOverRead = !Exact && kTail != 8 && 16 - kTail <= In;
  if (kTail != 0 && c == In / 16 && !kOverRead) {
    const std::int16_t* p = r + 16 * c;
    v8hi a = {}, b = {};
    if constexpr (kTail == 4) {
      a = sse2::chunk<4>(p, 0);
    } else {
      a = *static_cast<const v8hi_u*>(static_cast<const void*>(p));
      if constexpr (kTail == 12) b = sse2::chunk<4>(p + 8, 0);
    }
    return __builtin_shufflevector(a, b, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  }
  return *static_cast<const v16hi_u*>(static_cast<const void*>(r + 16 * c));
}
inline v8si madd(v16hi a, v16hi b) { return __builtin_ia32_pmaddwd256(a, b); }
// {sum(a), sum(b), sum(c), sum(d)}: unpacks rather than VPHADDD (3 uops
// each; the 20-input layers ran about 4 % faster so).
inline v4si hsum4(v8si a, v8si b, v8si c, v8si d) {
  const v8si ab = __builtin_shufflevector(a, b, 0, 8, 1, 9, 4, 12, 5, 13) + __builtin_shufflevector(a, b, 2, 10, 3, 11, 6, 14, 7, 15);
  const v8si cd = __builtin_shufflevector(c, d, 0, 8, 1, 9, 4, 12, 5, 13) + __builtin_shufflevector(c, d, 2, 10, 3, 11, 6, 14, 7, 15);
  const v4di abq = reinterpret_cast<v4di>(ab), cdq = reinterpret_cast<v4di>(cd);
  const v8si s = reinterpret_cast<v8si>(__builtin_shufflevector(abq, cdq, 0, 4, 2, 6)) +
                 reinterpret_cast<v8si>(__builtin_shufflevector(abq, cdq, 1, 5, 3, 7));  // a b c d | a b c d
  return __builtin_shufflevector(s, s, 0, 1, 2, 3) + __builtin_shufflevector(s, s, 4, 5, 6, 7);
}
inline std::int32_t hsum(v8si a) {
  const v4si s = __builtin_shufflevector(a, a, 0, 1, 2, 3) + __builtin_shufflevector(a, a, 4, 5, 6, 7);
  return (s[0] + s[1]) + (s[2] + s[3]);
}
// y[0..3] = 256 * h + l in int64 (VPMOVSXDQ; GCC 12 splits __builtin_convertvector in four).
inline void store_combined(v4si h, v4si l, std::int64_t* y) {
  const v4di r = (reinterpret_cast<v4di>(__builtin_ia32_pmovsxdq256(h)) << 8) +
                 reinterpret_cast<v4di>(__builtin_ia32_pmovsxdq256(l));
  __builtin_memcpy(y, &r, sizeof r);
}
// Rows r[0 .. 4 * In) into y[0..3]; Exact when the block holds the matrix's last row.
template <std::size_t In, bool Exact>
inline void block4(const std::int16_t* r, const v16hi* xh, const v16hi* xl, std::int64_t* y) {
  v8si h0 = {}, h1 = {}, h2 = {}, h3 = {}, l0 = {}, l1 = {}, l2 = {}, l3 = {};
#pragma GCC unroll 13
  for (std::size_t c = 0; c < (In + 15) / 16; ++c) {
    v16hi w0 = chunk<In, false>(r, c), w1 = chunk<In, false>(r + In, c);
    v16hi w2 = chunk<In, false>(r + 2 * In, c), w3 = chunk<In, Exact>(r + 3 * In, c);
    // Keeps each chunk in a register: GCC would fold it into both VPMADDWDs as a
    // memory operand, loading it twice (10 loads per 8 VPMADDWD instead of 6;
    // the 200x200 layer ran about 20 % slower so).
    __asm__("" : "+x"(w0), "+x"(w1), "+x"(w2), "+x"(w3));
    h0 += madd(w0, xh[c]);
    l0 += madd(w0, xl[c]);
    h1 += madd(w1, xh[c]);
    l1 += madd(w1, xl[c]);
    h2 += madd(w2, xh[c]);
    l2 += madd(w2, xl[c]);
    h3 += madd(w3, xh[c]);
    l3 += madd(w3, xl[c]);
  }
  store_combined(hsum4(h0, h1, h2, h3), hsum4(l0, l1, l2, l3), y);
}
}  // namespace avx2

template <std::size_t In, std::size_t Out>
void matvec_exact_avx2(const std::int16_t* __restrict w, const std::int16_t* __restrict x,
                       std::int64_t* __restrict y) {
  using avx2::v16hi;
  using avx2::v8si;
  static_assert(In <= 256, "int32 headroom of the split sums");
  static_assert(In % 4 == 0, "rows are read in chunks of 16, 8 and 4 terms");
  constexpr std::size_t kChunks = (In + 15) / 16;
  v16hi xh[kChunks], xl[kChunks];
  for (std::size_t c = 0; c < kChunks; ++c) {
    const v16hi v = avx2::chunk<In, true>(x, c);
    xh[c] = v >> 8;
    xl[c] = v & 0xFF;
  }
  constexpr std::size_t kBlocked = Out / 4 * 4;
  // The matrix's last row sits in the last block when Out % 4 == 0, else in the scalar rows.
  constexpr bool kLastInBlock = kBlocked == Out && Out >= 4;
  constexpr std::size_t kFollowed = kLastInBlock ? Out - 4 : kBlocked;  // blocks with a row after them
  for (std::size_t j = 0; j < kFollowed; j += 4) avx2::block4<In, false>(w + j * In, xh, xl, y + j);
  if constexpr (kLastInBlock) avx2::block4<In, true>(w + kFollowed * In, xh, xl, y + kFollowed);
  for (std::size_t j = kBlocked; j < Out; ++j) {
    const std::int16_t* r = w + j * In;
    v8si h = {}, l = {};
    for (std::size_t c = 0; c < kChunks; ++c) {
      const v16hi wv = avx2::chunk<In, true>(r, c);
      h += avx2::madd(wv, xh[c]);
      l += avx2::madd(wv, xl[c]);
    }
    y[j] = std::int64_t{avx2::hsum(h)} * 256 + avx2::hsum(l);
  }
}
#endif

#if defined(__ARM_FEATURE_DSP)
// Cortex-M4: SMLALD adds two int16 x int16 products to an int64 accumulator
// exactly (no split needed), two terms per instruction; four rows share each
// load of x. In is even for every layer, rows start 4-byte aligned (In * 2
// bytes from a 16-byte aligned tensor) and the core allows unaligned LDR anyway.
template <std::size_t In, std::size_t Out>
void matvec_exact_smlald(const std::int16_t* __restrict w, const std::int16_t* __restrict x,
                         std::int64_t* __restrict y) {
  static_assert(In % 2 == 0);
  const auto pair = [](const std::int16_t* p) {
    std::int32_t v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
  };
  constexpr std::size_t kBlocked = Out / 4 * 4;
  for (std::size_t j = 0; j < kBlocked; j += 4) {
    const std::int16_t* r = w + j * In;
    std::int64_t a0 = 0, a1 = 0, a2 = 0, a3 = 0;
    for (std::size_t i = 0; i < In; i += 2) {
      const std::int32_t xv = pair(x + i);
      a0 = __smlald(pair(r + i), xv, a0);
      a1 = __smlald(pair(r + In + i), xv, a1);
      a2 = __smlald(pair(r + 2 * In + i), xv, a2);
      a3 = __smlald(pair(r + 3 * In + i), xv, a3);
    }
    y[j] = a0;
    y[j + 1] = a1;
    y[j + 2] = a2;
    y[j + 3] = a3;
  }
  for (std::size_t j = kBlocked; j < Out; ++j) {
    std::int64_t a = 0;
    for (std::size_t i = 0; i < In; i += 2) a = __smlald(pair(w + j * In + i), pair(x + i), a);
    y[j] = a;
  }
}
#endif

// A layer's requantisation: y[j] = relu?(requantize(a[j] * 2^ka + a2[j] * 2^ka2
// + b[j] * 2^kb, from, to)) for j < N, a2 optional (nullptr: zero). Shifts >= 0;
// callers keep every sum below 2^62 (the Q-format rules).
template <std::size_t N, bool Relu>
void requantize_sums_portable(const std::int64_t* a, int ka, const std::int64_t* a2, int ka2, const std::int16_t* b,
                              int kb, int from_frac, int to_frac, std::int16_t* y) {
  for (std::size_t j = 0; j < N; ++j) {
    const std::int64_t v = a[j] * (std::int64_t{1} << ka) + (a2 != nullptr ? a2[j] * (std::int64_t{1} << ka2) : 0) +
                           b[j] * (std::int64_t{1} << kb);
    const std::int16_t q = requantize(v, from_frac, to_frac);
    y[j] = Relu ? (q > 0 ? q : std::int16_t{0}) : q;
  }
}

#if defined(__SSE2__)
namespace sse2 {
typedef std::uint64_t v2du __attribute__((vector_size(16)));
typedef std::int64_t v2di_u __attribute__((vector_size(16), aligned(8), may_alias));
inline v2di load2(const std::int64_t* p) { return *static_cast<const v2di_u*>(static_cast<const void*>(p)); }
// Four int16 as int64 pairs {b0, b1}, {b2, b3} (sign masks interleaved).
inline void widen4(const std::int16_t* p, v2di& b01, v2di& b23) {
  std::int64_t t;
  __builtin_memcpy(&t, p, sizeof t);
  const v8hi v = reinterpret_cast<v8hi>(v2di{t, 0});
  const v4si w = reinterpret_cast<v4si>(__builtin_shuffle(v, v8hi{} > v, v8hi{0, 8, 1, 9, 2, 10, 3, 11}));
  const v4si m = v4si{} > w;
  b01 = reinterpret_cast<v2di>(__builtin_shuffle(w, m, v4si{0, 4, 1, 5}));
  b23 = reinterpret_cast<v2di>(__builtin_shuffle(w, m, v4si{2, 6, 3, 7}));
}
// v >> r, arithmetic, 1 <= r <= 63 (SSE2 shifts 64-bit lanes logically only):
// with u = v + 2^63 (the sign bit flipped), floor(v / 2^r) = (u >> r) - 2^(63 - r).
inline v2di sra(v2di v, int r) {
  constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
  const v2du u = reinterpret_cast<v2du>(v) ^ kSign;
  return reinterpret_cast<v2di>((u >> r) - (v2du{kSign, kSign} >> r));
}
// Four int64 to int16, saturating: a value outside int32 (high word not the
// low word's sign) becomes INT32_MIN or INT32_MAX by its sign, then PACKSSDW.
inline v8hi sat16x4(v2di s01, v2di s23) {
  const v4si x01 = reinterpret_cast<v4si>(s01), x23 = reinterpret_cast<v4si>(s23);
  const v4si lo = __builtin_shuffle(x01, x23, v4si{0, 2, 4, 6});
  const v4si hi = __builtin_shuffle(x01, x23, v4si{1, 3, 5, 7});
  const v4si fits = hi == (lo >> 31);
  const v4si sat = (hi >> 31) ^ 0x7FFFFFFF;
  const v4si r = (lo & fits) | (sat & ~fits);
  return reinterpret_cast<v8hi>(__builtin_ia32_packssdw128(r, r));
}
}  // namespace sse2

template <std::size_t N, bool Relu>
void requantize_sums_sse2(const std::int64_t* a, int ka, const std::int64_t* a2, int ka2, const std::int16_t* b, int kb,
                          int from_frac, int to_frac, std::int16_t* y) {
  using sse2::v2di;
  using sse2::v8hi;
  const int right = from_frac - to_frac;
  if (right < 1 || right > 62 || N % 4 != 0) {
    requantize_sums_portable<N, Relu>(a, ka, a2, ka2, b, kb, from_frac, to_frac, y);
    return;
  }
  const std::int64_t half = std::int64_t{1} << (right - 1);
  for (std::size_t j = 0; j < N; j += 4) {
    v2di s01 = sse2::load2(a + j) << ka, s23 = sse2::load2(a + j + 2) << ka;
    if (a2 != nullptr) {
      s01 += sse2::load2(a2 + j) << ka2;
      s23 += sse2::load2(a2 + j + 2) << ka2;
    }
    v2di b01, b23;
    sse2::widen4(b + j, b01, b23);
    s01 = sse2::sra(s01 + (b01 << kb) + half, right);
    s23 = sse2::sra(s23 + (b23 << kb) + half, right);
    v8hi r = sse2::sat16x4(s01, s23);
    if (Relu) r = r > v8hi{} ? r : v8hi{};
    const std::int64_t out = reinterpret_cast<v2di>(r)[0];
    __builtin_memcpy(y + j, &out, sizeof out);
  }
}
#endif

#if defined(__AVX2__)
namespace avx2 {
typedef std::uint64_t v4du __attribute__((vector_size(32)));
typedef float v8sf __attribute__((vector_size(32)));
typedef std::int64_t v4di_u __attribute__((vector_size(32), aligned(8), may_alias));
inline v4di load4(const std::int64_t* p) { return *static_cast<const v4di_u*>(static_cast<const void*>(p)); }
// Four int16 sign-extended to int64 (VPMOVSXWQ).
inline v4di widen4(const std::int16_t* p) { return reinterpret_cast<v4di>(__builtin_ia32_pmovsxwq256(sse2::chunk<4>(p, 0))); }
// v >> r, arithmetic, 1 <= r <= 63 (AVX2 has no 64-bit arithmetic shift): as sse2::sra.
inline v4di sra(v4di v, int r) {
  constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
  const v4du u = reinterpret_cast<v4du>(v) ^ kSign;
  return reinterpret_cast<v4di>((u >> r) - ((v4du{} + kSign) >> r));
}
// Eight int64 to int16, saturating, as sse2::sat16x4: a value outside int32
// becomes INT32_MIN or INT32_MAX by its sign, then PACKSSDW. The dwords are
// gathered in lane order (VSHUFPS; GCC 12 makes six instructions of the
// equivalent __builtin_shufflevector), so the packed words need one VPERMD.
inline v8hi sat16x8(v4di s0, v4di s1) {
  const v8sf x0 = reinterpret_cast<v8sf>(s0), x1 = reinterpret_cast<v8sf>(s1);
  const v8si lo = reinterpret_cast<v8si>(__builtin_ia32_shufps256(x0, x1, 0x88));  // values 0 1 4 5 | 2 3 6 7
  const v8si hi = reinterpret_cast<v8si>(__builtin_ia32_shufps256(x0, x1, 0xDD));
  const v8si fits = hi == (lo >> 31);
  const v8si sat = (hi >> 31) ^ 0x7FFFFFFF;
  const v8si r = fits ? lo : sat;
  const v8si p = reinterpret_cast<v8si>(__builtin_ia32_packssdw256(r, r));  // dwords: 01 45 01 45 | 23 67 23 67
  const v8si q = __builtin_ia32_permvarsi256(p, v8si{0, 4, 1, 5, 0, 4, 1, 5});
  return __builtin_shufflevector(reinterpret_cast<v16hi>(q), reinterpret_cast<v16hi>(q), 0, 1, 2, 3, 4, 5, 6, 7);
}
}  // namespace avx2

// requantize_sums_sse2 eight values at a time.
template <std::size_t N, bool Relu>
void requantize_sums_avx2(const std::int64_t* a, int ka, const std::int64_t* a2, int ka2, const std::int16_t* b, int kb,
                          int from_frac, int to_frac, std::int16_t* y) {
  using avx2::v4di;
  using sse2::v8hi;
  const int right = from_frac - to_frac;
  if (right < 1 || right > 62 || N % 8 != 0) {
    requantize_sums_sse2<N, Relu>(a, ka, a2, ka2, b, kb, from_frac, to_frac, y);
    return;
  }
  const std::int64_t half = std::int64_t{1} << (right - 1);
  for (std::size_t j = 0; j < N; j += 8) {
    v4di s0 = avx2::load4(a + j) << ka, s1 = avx2::load4(a + j + 4) << ka;
    if (a2 != nullptr) {
      s0 += avx2::load4(a2 + j) << ka2;
      s1 += avx2::load4(a2 + j + 4) << ka2;
    }
    s0 = avx2::sra(s0 + (avx2::widen4(b + j) << kb) + half, right);
    s1 = avx2::sra(s1 + (avx2::widen4(b + j + 4) << kb) + half, right);
    v8hi r = avx2::sat16x8(s0, s1);
    if (Relu) r = r > v8hi{} ? r : v8hi{};
    __builtin_memcpy(y + j, &r, sizeof r);
  }
}
#endif

template <std::size_t N, bool Relu>
void requantize_sums(const std::int64_t* a, int ka, const std::int64_t* a2, int ka2, const std::int16_t* b, int kb,
                     int from_frac, int to_frac, std::int16_t* y) {
#if defined(__AVX2__)
  requantize_sums_avx2<N, Relu>(a, ka, a2, ka2, b, kb, from_frac, to_frac, y);
#elif defined(__SSE2__)
  requantize_sums_sse2<N, Relu>(a, ka, a2, ka2, b, kb, from_frac, to_frac, y);
#else
  requantize_sums_portable<N, Relu>(a, ka, a2, ka2, b, kb, from_frac, to_frac, y);
#endif
}

template <std::size_t In, std::size_t Out>
void matvec_exact(const std::int16_t* __restrict w, const std::int16_t* __restrict x, std::int64_t* __restrict y) {
#if defined(__AVX2__)
  matvec_exact_avx2<In, Out>(w, x, y);
#elif defined(__SSE2__)
  matvec_exact_sse2<In, Out>(w, x, y);
#elif defined(__ARM_FEATURE_DSP)
  matvec_exact_smlald<In, Out>(w, x, y);
#else
  matvec_exact_portable<In, Out>(w, x, y);
#endif
}

}  // namespace arcpilot::fw::fx
