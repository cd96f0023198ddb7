// Fixed-point kernels for Cortex-M4 (ARMv7E-M DSP extension): a layer's rows
// with their requantisation in one pass, CMSIS-NN style. One row at a time:
// x and W stream in blocks of 4-5 words by LDM (1 instruction each), one
// SMLALD per word into a 64-bit accumulator (exact, so any order), the inner
// loop fully unrolled (.rept). The bias and rounding constant join first:
// floor((A 2^k + c) / 2^r) = floor((A + floor(c / 2^k)) / 2^(r - k)) for
// r >= k, so the accumulator starts at c' = ((b << kb) + 2^(r-1)) >> k (32-bit
// when kb <= 15) and one 64-bit shift and a saturation end the row. Q formats
// outside that range take matvec_exact + scalar::requantize_sums.
#pragma once

#if !defined(__ARM_FEATURE_DSP)
#error "kernels/cm4_fixed.hpp needs the DSP extension (SMLALD)"
#endif

#include <arm_acle.h>

#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/kernels/scalar_fixed.hpp"

namespace arcpilot::fw::kernels::cm4 {

// scalar::matvec_exact's integers, two terms per SMLALD (the fallback path).
template <std::size_t In, std::size_t Out>
void matvec_exact(const std::int16_t* __restrict w, const std::int16_t* __restrict x, std::int64_t* __restrict y) {
  static_assert(In % 2 == 0);
  const auto pair = [](const std::int16_t* p) {
    std::int32_t v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
  };
  for (std::size_t j = 0; j < Out; ++j) {
    std::int64_t a = 0;
    for (std::size_t i = 0; i < In; i += 2) a = __smlald(pair(w + j * In + i), pair(x + i), a);
    y[j] = a;
  }
}

namespace detail {

// Per-layer constants of the fused path; false when the Q formats leave it.
struct Requant {
  std::int32_t kb, round, k, rs, rs32;
  bool set(int kbias, int kmin, int from_frac, int to_frac) {
    const int r = from_frac - to_frac;
    // k > 0 only when the bias has the sum's fraction (kb = 0): c' then fits 32 bits.
    if (r < 0 || r > 31 || kbias < 0 || kbias > 31 || kmin < 0 || kmin > r || (kmin > 0 && kbias > 0)) return false;
    kb = kbias;
    round = r > 0 ? std::int32_t{1} << (r - 1) : 0;
    k = kmin;
    rs = r - kmin;
    rs32 = 32 - rs;
    return true;
  }
};

// Row end: acc (lo, hi) >> rs, saturated (ReLU: to [0, 32767]), stored.
// SAT "ssat T, #16," and FIX "eor" (plain) or "usat T, #15," and "bic" (ReLU):
// when the shifted value does not fit 32 bits its sign picks the bound.
#define ARCPILOT_CM4_ROW_END(LO, HI, T, K, RS, RS32, SAT, FIX) \
  "lsr " LO ", " LO ", " RS                                    \
  "\n\t"                                                       \
  "lsl " T ", " HI ", " RS32                                   \
  "\n\t"                                                       \
  "orr " LO ", " LO ", " T                                     \
  "\n\t"                                                       \
  "asr " HI ", " HI ", " RS                                    \
  "\n\t"                                                       \
  "movw " K ", #0x7fff\n\t" SAT " " LO                         \
  "\n\t"                                                       \
  "cmp " HI ", " LO                                            \
  ", asr #31\n\t"                                              \
  "it ne\n\t" FIX "ne " T ", " K ", " HI ", asr #31\n\t"

}  // namespace detail

// r0 w, r1 x, r2:r3 acc, r4-r8 x words, r9-r12 lr W words; the loop's
// constants on the stack: pb, y - b - 2, kb, 32 - kb, round, k, rs, rs32, b end.
#define ARCPILOT_CM4_DENSE_ASM(SAT, FIX) \
  asm volatile( \
      "ldm r0, {r4-r12, lr}\n\t" \
      "push {r4-r12}\n\t" \
      "ldr r1, [r0, #40]\n\t" \
      "mov r0, lr\n" \
      "1:\n\t" \
      "ldm sp, {r4-r9}\n\t" \
      "ldrsh r10, [r4], #2\n\t" \
      "str r4, [sp]\n\t" \
      "lsl r2, r10, r6\n\t" \
      "asr r3, r10, r7\n\t" \
      "adds r2, r2, r8\n\t" \
      "adc r3, r3, #0\n\t" \
      "asr r2, r2, r9\n\t" \
      ".rept %c[q]\n\t" \
      "ldmia r1!, {r4-r8}\n\t" \
      "ldmia r0!, {r9-r12, lr}\n\t" \
      "smlald r2, r3, r4, r9\n\t" \
      "smlald r2, r3, r5, r10\n\t" \
      "smlald r2, r3, r6, r11\n\t" \
      "smlald r2, r3, r7, r12\n\t" \
      "smlald r2, r3, r8, lr\n\t" \
      ".endr\n\t" \
      ".if %c[t] == 1\n\t" \
      "ldr r4, [r1], #4\n\t" \
      "ldr r9, [r0], #4\n\t" \
      "smlald r2, r3, r4, r9\n\t" \
      ".elseif %c[t] >= 2\n\t" \
      ".if %c[t] == 2\n\t" \
      "ldmia r1!, {r4-r5}\n\t" \
      "ldmia r0!, {r9-r10}\n\t" \
      ".elseif %c[t] == 3\n\t" \
      "ldmia r1!, {r4-r6}\n\t" \
      "ldmia r0!, {r9-r11}\n\t" \
      ".else\n\t" \
      "ldmia r1!, {r4-r7}\n\t" \
      "ldmia r0!, {r9-r12}\n\t" \
      ".endif\n\t" \
      "smlald r2, r3, r4, r9\n\t" \
      "smlald r2, r3, r5, r10\n\t" \
      ".if %c[t] >= 3\n\t" \
      "smlald r2, r3, r6, r11\n\t" \
      ".endif\n\t" \
      ".if %c[t] == 4\n\t" \
      "smlald r2, r3, r7, r12\n\t" \
      ".endif\n\t" \
      ".endif\n\t" \
      "ldm sp, {r4-r12}\n\t" ARCPILOT_CM4_ROW_END("r2", "r3", "r6", "r7", "r10", "r11", SAT, FIX) \
      "strh r6, [r4, r5]\n\t" \
      "sub r1, r1, #%c[xb]\n\t" \
      "cmp r4, r12\n\t" \
      "bne 1b\n\t" \
      "add sp, sp, #36\n\t" \
      : "+r"(c) \
      : [q] "i"(In / 2 / 5), [t] "i"(In / 2 % 5), [xb] "i"(2 * In) \
      : "r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11", "r12", "lr", "cc", "memory");

// y = relu?(requantize(W x * 2^ka + b * 2^kb, sum, out)), W [Out][In].
template <std::size_t In, std::size_t Out, bool Relu>
void dense_fixed(const std::int16_t* w, const std::int16_t* b, int ka, int kb, int sum, int out, const std::int16_t* x,
                 std::int16_t* y) {
  static_assert(In % 2 == 0 && 2 * In < 4096);
  detail::Requant q;
  if (!q.set(kb, ka, sum, out)) {
    std::int64_t acc[Out];
    matvec_exact<In, Out>(w, x, acc);
    scalar::requantize_sums<Out, Relu>(acc, ka, nullptr, 0, b, kb, sum, out, y);
    return;
  }
  std::uint32_t ctx[11] = {reinterpret_cast<std::uint32_t>(b),
                           reinterpret_cast<std::uint32_t>(y) - reinterpret_cast<std::uint32_t>(b) - 2,
                           static_cast<std::uint32_t>(q.kb),
                           static_cast<std::uint32_t>(32 - q.kb),
                           static_cast<std::uint32_t>(q.round),
                           static_cast<std::uint32_t>(q.k),
                           static_cast<std::uint32_t>(q.rs),
                           static_cast<std::uint32_t>(q.rs32),
                           reinterpret_cast<std::uint32_t>(b + Out),
                           reinterpret_cast<std::uint32_t>(w),
                           reinterpret_cast<std::uint32_t>(x)};
  register std::uint32_t* c asm("r0") = ctx;
  if constexpr (Relu) {
    ARCPILOT_CM4_DENSE_ASM("usat r6, #15,", "bic")
  } else {
    ARCPILOT_CM4_DENSE_ASM("ssat r6, #16,", "eor")
  }
}

// Four-word blocks of one part (w at W, x at X, acc LO:HI): N words.
#define ARCPILOT_CM4_PART4(W, X, N) \
  ".rept (" N                       \
  ") / 4\n\t"                       \
  "ldmia " X                        \
  "!, {r4-r7}\n\t"                  \
  "ldmia " W                        \
  "!, {r8-r11}\n\t"                 \
  "smlald r12, lr, r4, r8\n\t"      \
  "smlald r12, lr, r5, r9\n\t"      \
  "smlald r12, lr, r6, r10\n\t"     \
  "smlald r12, lr, r7, r11\n\t"     \
  ".endr\n\t"                       \
  ".if (" N                         \
  ") %% 4 == 1\n\t"                 \
  "ldr r4, [" X                     \
  "], #4\n\t"                       \
  "ldr r8, [" W                     \
  "], #4\n\t"                       \
  ".elseif (" N                     \
  ") %% 4 == 2\n\t"                 \
  "ldmia " X                        \
  "!, {r4-r5}\n\t"                  \
  "ldmia " W                        \
  "!, {r8-r9}\n\t"                  \
  ".elseif (" N                     \
  ") %% 4 == 3\n\t"                 \
  "ldmia " X                        \
  "!, {r4-r6}\n\t"                  \
  "ldmia " W                        \
  "!, {r8-r10}\n\t"                 \
  ".endif\n\t"                      \
  ".if (" N                         \
  ") %% 4 >= 1\n\t"                 \
  "smlald r12, lr, r4, r8\n\t"      \
  ".endif\n\t"                      \
  ".if (" N                         \
  ") %% 4 >= 2\n\t"                 \
  "smlald r12, lr, r5, r9\n\t"      \
  ".endif\n\t"                      \
  ".if (" N                         \
  ") %% 4 == 3\n\t"                 \
  "smlald r12, lr, r6, r10\n\t"     \
  ".endif\n\t"

// Gate rows from two parts: A1 (w1, x1, N1 words) << d, + c', + A2 (w2, x2).
// r0 w1, r1 x1, r2 w2, r3 x2, r4-r7 x words, r8-r11 W words, r12:lr acc; the
// stack: pb, y - b - 2, rs, rs32, b end, kb, 32 - kb, round, k, d, 32 - d.
#define ARCPILOT_CM4_GATES_ASM(SAT, FIX) \
  asm volatile(                                                                              \
      "ldr r4, [r0, #40]\n\t"                                                               \
      "push {r4}\n\t"                                                                        \
      "ldm r0, {r4-r12, lr}\n\t"                                                             \
      "push {r4-r12, lr}\n\t"                                                                \
      "add r0, r0, #44\n\t"                                                                  \
      "ldm r0, {r0-r3}\n"                                                                    \
      "1:\n\t"                                                                               \
      "mov r12, #0\n\t"                                                                      \
      "mov lr, #0\n\t" ARCPILOT_CM4_PART4("r0", "r1", "%c[n1]")                              \
      "ldm sp, {r4-r11}\n\t"                                                                 \
      "ldrd r5, r6, [sp, #36]\n\t"                                                           \
      "lsl lr, lr, r5\n\t"                                                                   \
      "lsr r7, r12, r6\n\t"                                                                  \
      "orr lr, lr, r7\n\t"                                                                   \
      "lsl r12, r12, r5\n\t"                                                                 \
      "ldrsh r7, [r4], #2\n\t"                                                               \
      "str r4, [sp]\n\t"                                                                     \
      "lsl r8, r7, r9\n\t"                                                                   \
      "asr r7, r7, r10\n\t"                                                                  \
      "adds r8, r8, r11\n\t"                                                                 \
      "adc r7, r7, #0\n\t"                                                                   \
      "ldr r9, [sp, #32]\n\t"                                                                \
      "asr r8, r8, r9\n\t"                                                                   \
      "adds r12, r12, r8\n\t"                                                                \
      "adc lr, lr, r7\n\t" ARCPILOT_CM4_PART4("r2", "r3", "%c[n2]")                          \
      "ldm sp, {r4-r8}\n\t" ARCPILOT_CM4_ROW_END("r12", "lr", "r9", "r10", "r6", "r7", SAT, FIX) \
      "strh r9, [r4, r5]\n\t"                                                                \
      "sub r1, r1, #%c[xb1]\n\t"                                                             \
      "sub r3, r3, #%c[xb2]\n\t"                                                             \
      "cmp r4, r8\n\t"                                                                       \
      "bne 1b\n\t"                                                                           \
      "add sp, sp, #44\n\t"                                                                  \
      : "+r"(c)                                                                              \
      : [n1] "i"(N1 / 2), [n2] "i"(N2 / 2), [xb1] "i"(2 * N1), [xb2] "i"(2 * N2)             \
      : "r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11", "r12", "lr", "cc", "memory");

namespace detail {

// y[j] = requantize((W1 x1) 2^d + (W2 x2) + c') rows, G of them (N1, N2 terms).
template <std::size_t N1, std::size_t N2, std::size_t G>
void gate_rows(const std::int16_t* w1, const std::int16_t* x1, const std::int16_t* w2, const std::int16_t* x2,
               const std::int16_t* b, const Requant& q, int d, std::int16_t* y) {
  static_assert(N1 % 2 == 0 && N2 % 2 == 0 && N1 > 0 && 2 * N1 < 4096 && 2 * N2 < 4096);
  std::uint32_t ctx[15] = {reinterpret_cast<std::uint32_t>(b),
                           reinterpret_cast<std::uint32_t>(y) - reinterpret_cast<std::uint32_t>(b) - 2,
                           static_cast<std::uint32_t>(q.rs),
                           static_cast<std::uint32_t>(q.rs32),
                           reinterpret_cast<std::uint32_t>(b + G),
                           static_cast<std::uint32_t>(q.kb),
                           static_cast<std::uint32_t>(32 - q.kb),
                           static_cast<std::uint32_t>(q.round),
                           static_cast<std::uint32_t>(q.k),
                           static_cast<std::uint32_t>(d),
                           static_cast<std::uint32_t>(32 - d),
                           reinterpret_cast<std::uint32_t>(w1),
                           reinterpret_cast<std::uint32_t>(x1),
                           reinterpret_cast<std::uint32_t>(w2),
                           reinterpret_cast<std::uint32_t>(x2)};
  register std::uint32_t* c asm("r0") = ctx;
  ARCPILOT_CM4_GATES_ASM("ssat r9, #16,", "eor")
}

}  // namespace detail

// z = requantize(Wx x 2^kx + Wh h 2^kh + b 2^kb, sum, pre) over the G gate
// rows; `first`: h is zero. The part with the larger shift goes first.
template <std::size_t D, std::size_t U, std::size_t G>
void gates_fixed(const std::int16_t* wx, const std::int16_t* wh, const std::int16_t* b, int kx, int kh, int kb, int sum,
                 int pre, const std::int16_t* x, const std::int16_t* h, bool first, std::int16_t* z) {
  detail::Requant q;
  if (first) {
    // Wx x << kx, then c' (k = 0): kx and kb may both be positive here.
    if (kx <= 31 && q.set(kb, 0, sum, pre)) {
      detail::gate_rows<D, 0, G>(wx, x, nullptr, nullptr, b, q, kx, z);
    } else {
      std::int64_t sx[G];
      matvec_exact<D, G>(wx, x, sx);
      scalar::requantize_sums<G, false>(sx, kx, nullptr, 0, b, kb, sum, pre, z);
    }
    return;
  }
  const int kmin = kx < kh ? kx : kh;
  if (!q.set(kb, kmin, sum, pre) || kx - kmin > 31 || kh - kmin > 31) {
    std::int64_t sx[G];
    std::int64_t sh[G];
    matvec_exact<D, G>(wx, x, sx);
    matvec_exact<U, G>(wh, h, sh);
    scalar::requantize_sums<G, false>(sx, kx, sh, kh, b, kb, sum, pre, z);
    return;
  }
  if (kx >= kh) {
    detail::gate_rows<D, U, G>(wx, x, wh, h, b, q, kx - kh, z);
  } else {
    detail::gate_rows<U, D, G>(wh, h, wx, x, b, q, kh - kx, z);
  }
}

// fx::from_float: y = x 2^frac is exact, VCVT with one fraction bit gives
// m = trunc(2y) (NaN -> 0, saturating), and half away from zero is
// (m + 1 + (m < 0 ? -1 : 0)) >> 1; SSAT #18 first keeps the sum in range.
template <std::size_t N>
void input_q15(const float* in, std::int16_t* out, int frac) {
  const float scale = static_cast<float>(std::int32_t{1} << frac);
  for (std::size_t i = 0; i < N; ++i) {
    float y = in[i] * scale;
    asm("vcvt.s32.f32 %0, %0, #1" : "+t"(y));
    std::int32_t m;
    asm("vmov %0, %1\n\tssat %0, #18, %0" : "=r"(m) : "t"(y));
    std::int32_t t = (m + 1 + (m >> 31)) >> 1;
    asm("ssat %0, #16, %0" : "+r"(t));
    out[i] = static_cast<std::int16_t>(t);
  }
}

namespace detail {

// act::tanh_q15's integers; the segment's upper end read from its own base
// t1 = t0 + 1 (opaque, or the compiler folds it back): one add less per value.
[[gnu::always_inline]] inline std::int16_t tanh_q15(std::int16_t x, int frac, const std::int16_t* t0,
                                                    const std::int16_t* t1) {
  const std::int32_t sign = x >> 15;
  std::int32_t ax = (std::int32_t{x} ^ sign) - sign;
  const std::int32_t lim = std::int32_t{1} << (3 + frac);
  ax = ax < lim ? ax : lim;
  const auto pos = static_cast<std::uint32_t>(ax) << (act::kTanhStepLog2 + 16 - frac);
  const std::uint32_t idx = pos >> 16;
  const auto f = static_cast<std::int32_t>(pos & 0xFFFFu);
  const std::int32_t lo = t0[idx];
  const std::int32_t hi = t1[idx];
  const std::int32_t r = lo + (((hi - lo) * f + 0x8000) >> 16);
  return static_cast<std::int16_t>((r ^ sign) - sign);
}

}  // namespace detail

// scalar::activate_q15; sigmoid's (32768 + t + 1) >> 1 <= 32768 saturates by
// one USAT instead of a compare and a move.
template <std::size_t N, bool Sigmoid>
void activate_q15(const std::int16_t* in, std::int16_t* out, int frac) {
  const std::int16_t* t0 = act::kTanhQ15;
  const std::int16_t* t1 = act::kTanhQ15 + 1;
  asm("" : "+r"(t1));
  if constexpr (Sigmoid) {
    for (std::size_t i = 0; i < N; ++i) {
      const std::int32_t s = (32769 + std::int32_t{detail::tanh_q15(in[i], frac + 1, t0, t1)}) >> 1;
      std::int32_t q;
      asm("usat %0, #15, %1" : "=r"(q) : "r"(s));
      out[i] = static_cast<std::int16_t>(q);
    }
  } else {
    for (std::size_t i = 0; i < N; ++i) out[i] = detail::tanh_q15(in[i], frac, t0, t1);
  }
}

// scalar::lstm_update_q15's integers in 32-bit steps. c: requantize(z_f c
// 2^(15-cell) + z_i z_g, 30, cell) = sat((z_f c + ((z_i z_g + 2^(29-cell)) >>
// (15-cell))) >> 15) by the nested floor above (the sum needs 33 bits: int64);
// h: z_o tanh(c) + 2^(29-hidden) fits 32 bits.
template <std::size_t U>
[[gnu::always_inline]] inline void lstm_update_q15(const std::int16_t* z, std::int16_t* c, std::int16_t* h, bool first,
                                                   int cell, int hidden) {
  const auto sat = [](std::int32_t v) {
    return static_cast<std::int16_t>(v > 32767 ? 32767 : (v < -32768 ? -32768 : v));
  };
  const int kc = 15 - cell;
  const std::int32_t rc = std::int32_t{1} << (29 - cell);
  for (std::size_t j = 0; j < U; ++j) {
    std::int64_t v = (std::int32_t{z[j]} * z[2 * U + j] + rc) >> kc;
    if (!first) v += std::int32_t{z[U + j]} * std::int32_t{c[j]};
    c[j] = sat(static_cast<std::int32_t>(v >> 15));
  }
  std::int16_t tc[U];
  activate_q15<U, false>(c, tc, cell);
  const int kh = 30 - hidden;
  const std::int32_t rh = std::int32_t{1} << (29 - hidden);
  for (std::size_t j = 0; j < U; ++j) {
    h[j] = sat((std::int32_t{z[3 * U + j]} * tc[j] + rh) >> kh);
  }
}

}  // namespace arcpilot::fw::kernels::cm4
