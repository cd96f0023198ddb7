// Float32 layer kernels for Cortex-M4F: the documented rounding order
// (scalar_f32.hpp, docs/BLOB_FORMAT.md) at one VFMA per term. One row at a
// time, its eight partial sums in s0-s7; x and W stream in blocks of 12 terms
// (s8-s19, s20-s31), one VLDM each; term i of the row goes to p[i mod 8], so a
// block that starts at i = 4 mod 8 uses the partial sums rotated by four. The
// inner loop is unrolled (.rept), the sums start from +0 by one VLDM.
#pragma once

#if !defined(__ARM_FP) || !defined(__ARM_FEATURE_FMA)
#error "kernels/cm4_f32.hpp needs a single-precision FPU with VFMA"
#endif

#include <cstddef>

#include "arcpilot/fw/kernels/scalar_f32.hpp"

namespace arcpilot::fw::kernels::cm4 {

namespace detail {

alignas(8) inline constexpr float kZeros[8] = {};

#define ARCPILOT_CM4_FMA(A, X, W) "vfma.f32 s" #A ", s" #X ", s" #W "\n\t"

// arcpilot_n (12, 8 or 4) terms: x into s8.., W into s20.., into the partial
// sums from arcpilot_ph (0 or 4) on.
#define ARCPILOT_CM4_TERMS(X, W) \
  ".if arcpilot_n == 12\n\t" \
  "vldmia " X "!, {s8-s19}\n\t" \
  "vldmia " W "!, {s20-s31}\n\t" \
  ".elseif arcpilot_n == 8\n\t" \
  "vldmia " X "!, {s8-s15}\n\t" \
  "vldmia " W "!, {s20-s27}\n\t" \
  ".else\n\t" \
  "vldmia " X "!, {s8-s11}\n\t" \
  "vldmia " W "!, {s20-s23}\n\t" \
  ".endif\n\t" \
  ".if arcpilot_ph == 0\n\t" \
  ARCPILOT_CM4_FMA(0, 8, 20) ARCPILOT_CM4_FMA(1, 9, 21) ARCPILOT_CM4_FMA(2, 10, 22) ARCPILOT_CM4_FMA(3, 11, 23) \
  ".if arcpilot_n > 4\n\t" ARCPILOT_CM4_FMA(4, 12, 24) ARCPILOT_CM4_FMA(5, 13, 25) ARCPILOT_CM4_FMA(6, 14, 26) ARCPILOT_CM4_FMA(7, 15, 27) ".endif\n\t" \
  ".if arcpilot_n > 8\n\t" ARCPILOT_CM4_FMA(0, 16, 28) ARCPILOT_CM4_FMA(1, 17, 29) ARCPILOT_CM4_FMA(2, 18, 30) ARCPILOT_CM4_FMA(3, 19, 31) ".endif\n\t" \
  ".else\n\t" \
  ARCPILOT_CM4_FMA(4, 8, 20) ARCPILOT_CM4_FMA(5, 9, 21) ARCPILOT_CM4_FMA(6, 10, 22) ARCPILOT_CM4_FMA(7, 11, 23) \
  ".if arcpilot_n > 4\n\t" ARCPILOT_CM4_FMA(0, 12, 24) ARCPILOT_CM4_FMA(1, 13, 25) ARCPILOT_CM4_FMA(2, 14, 26) ARCPILOT_CM4_FMA(3, 15, 27) ".endif\n\t" \
  ".if arcpilot_n > 8\n\t" ARCPILOT_CM4_FMA(4, 16, 28) ARCPILOT_CM4_FMA(5, 17, 29) ARCPILOT_CM4_FMA(6, 18, 30) ARCPILOT_CM4_FMA(7, 19, 31) ".endif\n\t" \
  ".endif\n\t" \
  ".set arcpilot_ph, (arcpilot_ph + arcpilot_n) & 7\n\t"

// All the terms of a part of N terms (N % 4 == 0), from phase PH.
#define ARCPILOT_CM4_PART(X, W, N) \
  ".set arcpilot_n, 12\n\t"                                                                      \
  ".rept (" N ") / 12\n\t" ARCPILOT_CM4_TERMS(X, W) ".endr\n\t"                                  \
  ".if (" N ") %% 12\n\t"                                                                        \
  ".set arcpilot_n, (" N ") %% 12\n\t" ARCPILOT_CM4_TERMS(X, W) ".endif\n\t"

// The row sum ((p0 + p4) + (p1 + p5)) + ((p2 + p6) + (p3 + p7)) + b into s0,
// ReLU'd when RELU (v > 0 ? v : NaN ? v : +0), stored; s0-s7 back to +0.
#define ARCPILOT_CM4_F32_ROW_END(B, Y, Z, RELU) \
  "vadd.f32 s0, s0, s4\n\t"                     \
  "vadd.f32 s1, s1, s5\n\t"                     \
  "vadd.f32 s2, s2, s6\n\t"                     \
  "vadd.f32 s3, s3, s7\n\t"                     \
  "vadd.f32 s0, s0, s1\n\t"                     \
  "vadd.f32 s2, s2, s3\n\t"                     \
  "vadd.f32 s0, s0, s2\n\t"                     \
  "vldmia " B                                   \
  "!, {s1}\n\t"                                 \
  "vadd.f32 s0, s0, s1\n\t"                     \
  ".if " RELU                                   \
  "\n\t"                                        \
  "vldmia " Z                                   \
  ", {s1-s8}\n\t"                               \
  "vcmp.f32 s0, #0\n\t"                         \
  "vmrs APSR_nzcv, fpscr\n\t"                   \
  "it ls\n\t"                                   \
  "vmovls.f32 s0, s8\n\t"                       \
  "vstmia " Y                                   \
  "!, {s0}\n\t"                                 \
  "vmov.f32 s0, s8\n\t"                         \
  ".else\n\t"                                   \
  "vstmia " Y                                   \
  "!, {s0}\n\t"                                 \
  "vldmia " Z                                   \
  ", {s0-s7}\n\t"                               \
  ".endif\n\t"

#define ARCPILOT_CM4_F32_CLOBBERS                                                                                     \
  "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13", "s14", "s15", "s16", "s17", \
      "s18", "s19", "s20", "s21", "s22", "s23", "s24", "s25", "s26", "s27", "s28", "s29", "s30", "s31", "cc", "memory"

}  // namespace detail

// y = act(W x + b), W row-major [Out][In].
template <std::size_t In, std::size_t Out, bool Relu>
void dense_f32(const float* __restrict w, const float* __restrict b, const float* __restrict x, float* __restrict y) {
  static_assert(In % 4 == 0 && 4 * In < 4096 && Out > 0);
  std::size_t n = Out;
  asm volatile(
      "vldmia %[z], {s0-s7}\n"
      "1:\n\t"
      ".set arcpilot_ph, 0\n\t" ARCPILOT_CM4_PART("%[x]", "%[w]", "%c[in]")
          ARCPILOT_CM4_F32_ROW_END("%[b]", "%[y]", "%[z]", "%c[relu]") "sub %[x], %[x], #%c[xb]\n\t"
                                                                   "subs %[n], %[n], #1\n\t"
                                                                   "bne 1b\n\t"
      : [w] "+r"(w), [x] "+r"(x), [b] "+r"(b), [y] "+r"(y), [n] "+r"(n)
      : [z] "r"(detail::kZeros), [in] "i"(In), [xb] "i"(4 * In), [relu] "i"(Relu ? 1 : 0)
      : ARCPILOT_CM4_F32_CLOBBERS);
}

// z = [Wx Wh] [x; h] + b over the G gate rows; `first`: h is zero.
template <std::size_t D, std::size_t U, std::size_t G>
void gates_f32(const float* __restrict wx, const float* __restrict wh, const scalar::GateCacheF32<D, U, G>&,
               const float* __restrict b, const float* __restrict x, const float* __restrict h, bool first,
               float* __restrict z) {
  static_assert(D % 4 == 0 && U % 4 == 0 && 4 * D < 4096 && 4 * U < 4096);
  if (first) {
    dense_f32<D, G, false>(wx, b, x, z);
    return;
  }
  std::size_t n = G;
  asm volatile(
      "vldmia %[z], {s0-s7}\n"
      "1:\n\t"
      ".set arcpilot_ph, 0\n\t" ARCPILOT_CM4_PART("%[x]", "%[wx]", "%c[d]") ARCPILOT_CM4_PART("%[h]", "%[wh]", "%c[u]")
          ARCPILOT_CM4_F32_ROW_END("%[b]", "%[y]", "%[z]", "0") "sub %[x], %[x], #%c[xb]\n\t"
                                                            "sub %[h], %[h], #%c[hb]\n\t"
                                                            "subs %[n], %[n], #1\n\t"
                                                            "bne 1b\n\t"
      : [wx] "+r"(wx), [wh] "+r"(wh), [x] "+r"(x), [h] "+r"(h), [b] "+r"(b), [y] "+r"(z), [n] "+r"(n)
      : [z] "r"(detail::kZeros), [d] "i"(D), [u] "i"(U), [xb] "i"(4 * D), [hb] "i"(4 * U)
      : ARCPILOT_CM4_F32_CLOBBERS);
}

}  // namespace arcpilot::fw::kernels::cm4
