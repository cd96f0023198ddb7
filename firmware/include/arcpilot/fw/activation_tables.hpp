// Sigmoid and tanh for the fixed-point path: one tanh table in Q15 over [0, 8]
// with linear interpolation, odd symmetry, and sigmoid(x) = (1 + tanh(x/2)) / 2.
// Integer-only, so host and Cortex-M4 agree bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace arcpilot::fw::act {

inline constexpr int kTanhStepLog2 = 7;             // 128 table steps per unit
inline constexpr std::size_t kTanhSegments = 1024;  // covers [0, 8]; tanh(8) = 1 - 2.3e-7
extern const std::int16_t kTanhQ15[kTanhSegments + 2];  // the last entry repeated once

// tanh of x / 2^frac in Q15; frac in [0, 16]. In table steps with 16
// fractional bits the argument is pos = |x| << (7 + 16 - frac); at or past the
// table's end (|x| >= 2^(3 + frac), i.e. pos >= 1024 << 16) the result is the
// last entry. Here |x| is clamped to 2^(3 + frac) first, so pos <= 2^26 fits
// 32 bits and the end reads segment 1024 at fraction 0 (the padding entry
// kTanhQ15[1025] repeats kTanhQ15[1024]): the same value, without a branch
// (the sign of a gate pre-activation is a coin flip for a branch predictor).
inline std::int16_t tanh_q15(std::int16_t x, int frac) {
  const std::int32_t sign = x >> 15;                        // -1 or 0 (arithmetic shift, C++20)
  std::int32_t ax = (std::int32_t{x} ^ sign) - sign;        // |x|, up to 2^15
  const std::int32_t lim = std::int32_t{1} << (3 + frac);  // tanh(lim / 2^frac) = tanh(8)
  ax = ax < lim ? ax : lim;
  const auto pos = static_cast<std::uint32_t>(ax) << (kTanhStepLog2 + 16 - frac);  // <= 2^26
  const std::uint32_t idx = pos >> 16;                                              // <= 1024
  const auto f = static_cast<std::int32_t>(pos & 0xFFFFu);
  const std::int32_t lo = kTanhQ15[idx];
  const std::int32_t hi = kTanhQ15[idx + 1];
  // 0 <= hi - lo <= 256 (the table rises by at most 256 per step) and f < 2^16.
  const std::int32_t r = lo + (((hi - lo) * f + 0x8000) >> 16);
  return static_cast<std::int16_t>((r ^ sign) - sign);
}

// sigmoid of x / 2^frac in Q15, saturated to 32767; frac in [0, 15].
inline std::int16_t sigmoid_q15(std::int16_t x, int frac) {
  const std::int32_t t = tanh_q15(x, frac + 1);  // tanh(x / 2)
  const std::int32_t s = (32768 + t + 1) >> 1;
  return static_cast<std::int16_t>(s > 32767 ? 32767 : s);
}

#if defined(__AVX2__)
namespace avx2 {
typedef std::int16_t v8hi __attribute__((vector_size(16)));
typedef std::int16_t v8hi_u __attribute__((vector_size(16), aligned(2), may_alias));
typedef std::int32_t v8si __attribute__((vector_size(32)));
// tanh_q15 (or sigmoid_q15) of eight values, the scalar steps in 32-bit
// lanes. One VPGATHERDD reads both table entries of a lane: the dword at
// kTanhQ15 + idx is kTanhQ15[idx] (low half) and kTanhQ15[idx + 1] (high
// half, idx + 1 <= 1025), both in [0, 32767]. PACKSSDW is sigmoid's cap at 32767.
template <bool Sigmoid>
inline v8hi activate8(v8hi x, int sh, std::int32_t lim) {
  const v8si xi = __builtin_convertvector(x, v8si);
  const v8si sign = xi >> 31;
  v8si ax = (xi ^ sign) - sign;
  ax = ax < lim ? ax : v8si{} + lim;
  const v8si pos = ax << sh;  // <= 2^26
  const v8si idx = pos >> 16, f = pos & 0xFFFF;
  const v8si g = __builtin_ia32_gathersiv8si(v8si{}, static_cast<const int*>(static_cast<const void*>(kTanhQ15)), idx,
                                             v8si{} - 1, 2);
  const v8si lo = g & 0xFFFF, hi = g >> 16;
  v8si t = lo + (((hi - lo) * f + 0x8000) >> 16);  // (hi - lo) * f < 2^24
  t = (t ^ sign) - sign;
  if (Sigmoid) t = (32768 + t + 1) >> 1;
  const v8si p = reinterpret_cast<v8si>(__builtin_ia32_packssdw256(t, t));  // dwords 0 1 0 1 | 2 3 2 3
  return reinterpret_cast<v8hi>(__builtin_shufflevector(p, p, 0, 1, 4, 5));
}
// The layer loop, out of line: inlined into the LSTM cell it raised register
// pressure there until GCC's VMOVQ zero-extensions came out in the
// register-to-register 66 0F D6 form, which valgrind 3.19 cannot decode (no
// callgrind counts). A call per layer costs a few instructions.
template <std::size_t N, bool Sigmoid>
__attribute__((noinline)) void activate(const std::int16_t* in, std::int16_t* out, int frac) {
  static_assert(N >= 8);
  const int f_tab = Sigmoid ? frac + 1 : frac;
  const int sh = kTanhStepLog2 + 16 - f_tab;
  const std::int32_t lim = std::int32_t{1} << (3 + f_tab);
  const auto load = [](const std::int16_t* p) { return *static_cast<const v8hi_u*>(static_cast<const void*>(p)); };
  const v8hi last = load(in + N - 8);
  for (std::size_t i = 0; i + 8 <= N; i += 8) {
    *static_cast<v8hi_u*>(static_cast<void*>(out + i)) = activate8<Sigmoid>(load(in + i), sh, lim);
  }
  if constexpr (N % 8 != 0) *static_cast<v8hi_u*>(static_cast<void*>(out + N - 8)) = activate8<Sigmoid>(last, sh, lim);
}
}  // namespace avx2
#endif

// out[i] = tanh_q15(in[i], frac), or sigmoid_q15 when Sigmoid, for N values;
// out is in or disjoint from it.
// AVX2 (N >= 8): avx2::activate8 per eight values; the last eight (when N % 8
// != 0) are read first and written last, so in place they see the inputs too.
// SSE2: the same integer steps eight lanes at a time, only the table reads
// scalar (no gather in SSE2): |x| and the position in 32-bit lanes, the
// interpolation product (hi - lo) * f < 2^24 as its two 16-bit halves
// (PMULHUW, PMULLW), the rounding (+2^15, >> 16) as high half + top bit of the
// low half; sigmoid's (32768 + t + 1) >> 1 is PAVGW of t + 32768 and 0, and
// its cap at 32767 subtracts the one value 32768 can have in its top bit.
template <std::size_t N, bool Sigmoid>
inline void activate_q15(const std::int16_t* in, std::int16_t* out, int frac) {
  constexpr std::size_t kVec = N / 8 * 8;
#if defined(__AVX2__)
  if constexpr (N >= 8) {
    avx2::activate<N, Sigmoid>(in, out, frac);
    return;
  }
#endif
#if defined(__SSE2__)
  typedef std::int16_t v8hi __attribute__((vector_size(16)));
  typedef std::uint16_t v8hu __attribute__((vector_size(16)));
  typedef std::int32_t v4si __attribute__((vector_size(16)));
  typedef std::int16_t v8hi_u __attribute__((vector_size(16), aligned(2), may_alias));
  const int f_tab = Sigmoid ? frac + 1 : frac;
  const int sh = kTanhStepLog2 + 16 - f_tab;
  const std::int32_t lim = std::int32_t{1} << (3 + f_tab);
  for (std::size_t i = 0; i < kVec; i += 8) {
    const v8hi x = *static_cast<const v8hi_u*>(static_cast<const void*>(in + i));
    const v8hi sign = x >> 15;
    const v8hu usign = reinterpret_cast<v8hu>(sign);
    const v8hi ax16 = reinterpret_cast<v8hi>((reinterpret_cast<v8hu>(x) ^ usign) - usign);  // |x| as uint16
    v4si a0 = reinterpret_cast<v4si>(__builtin_shuffle(ax16, v8hi{}, v8hi{0, 8, 1, 9, 2, 10, 3, 11}));
    v4si a1 = reinterpret_cast<v4si>(__builtin_shuffle(ax16, v8hi{}, v8hi{4, 12, 5, 13, 6, 14, 7, 15}));
    a0 = a0 < lim ? a0 : v4si{} + lim;
    a1 = a1 < lim ? a1 : v4si{} + lim;
    const v4si p0 = a0 << sh, p1 = a1 << sh;  // <= 2^26
    const v8hi idx = __builtin_ia32_packssdw128(p0 >> 16, p1 >> 16);  // <= 1024
    const v8hu f = reinterpret_cast<v8hu>(__builtin_ia32_packssdw128((p0 << 16) >> 16, (p1 << 16) >> 16));
    const v8hi lo = {kTanhQ15[idx[0]], kTanhQ15[idx[1]], kTanhQ15[idx[2]], kTanhQ15[idx[3]],
                     kTanhQ15[idx[4]], kTanhQ15[idx[5]], kTanhQ15[idx[6]], kTanhQ15[idx[7]]};
    const v8hi hi = {kTanhQ15[idx[0] + 1], kTanhQ15[idx[1] + 1], kTanhQ15[idx[2] + 1], kTanhQ15[idx[3] + 1],
                     kTanhQ15[idx[4] + 1], kTanhQ15[idx[5] + 1], kTanhQ15[idx[6] + 1], kTanhQ15[idx[7] + 1]};
    const v8hu d = reinterpret_cast<v8hu>(hi - lo);  // [0, 256]
    const v8hu prod_hi = reinterpret_cast<v8hu>(__builtin_ia32_pmulhuw128(reinterpret_cast<v8hi>(d), reinterpret_cast<v8hi>(f)));
    const v8hu prod_lo = d * f;
    const v8hi r = lo + reinterpret_cast<v8hi>(prod_hi + (prod_lo >> 15));
    v8hi t = (r ^ sign) - sign;
    if (Sigmoid) {
      const v8hu u = reinterpret_cast<v8hu>(t) ^ 0x8000;  // t + 32768 in [1, 65535]
      const v8hu s = reinterpret_cast<v8hu>(__builtin_ia32_pavgw128(reinterpret_cast<v8hi>(u), v8hi{}));  // [1, 32768]
      t = reinterpret_cast<v8hi>(s - (s >> 15));
    }
    *static_cast<v8hi_u*>(static_cast<void*>(out + i)) = t;
  }
#else
  for (std::size_t i = 0; i < kVec; ++i) out[i] = Sigmoid ? sigmoid_q15(in[i], frac) : tanh_q15(in[i], frac);
#endif
  for (std::size_t i = kVec; i < N; ++i) out[i] = Sigmoid ? sigmoid_q15(in[i], frac) : tanh_q15(in[i], frac);
}

}  // namespace arcpilot::fw::act
