// The one place that picks the inference kernels, from the build's target
// macros (one backend per build, like RTNeural's). Every backend computes the
// scalar kernels' results bit for bit (float32 rounding order:
// docs/BLOB_FORMAT.md), so the choice changes speed only.
//   x86-64-v3 (AVX2 + FMA, the host build)  avx2_f32.hpp, avx2_fixed.hpp
//   Cortex-M4F (DSP extension)               cm4_f32.hpp (VLDM blocks, VFMA rows),
//                                            cm4_fixed.hpp (LDM/SMLALD rows fused
//                                            with their requantisation, the cell
//                                            update, sigmoid, input conversion by
//                                            VCVT); tanh scalar
//   anything else (e.g. -march=x86-64)       scalar_f32.hpp, scalar_fixed.hpp
// The layers call kernels::selected only; tests/policy checks each compiled
// backend against the scalar one.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/kernels/scalar_f32.hpp"
#include "arcpilot/fw/kernels/scalar_fixed.hpp"

#if defined(__AVX2__) && defined(__FMA__)
#define ARCPILOT_KERNELS_AVX2 1
#include "arcpilot/fw/kernels/avx2_f32.hpp"
#include "arcpilot/fw/kernels/avx2_fixed.hpp"
#elif defined(__ARM_FEATURE_DSP)
#define ARCPILOT_KERNELS_CM4 1
#include "arcpilot/fw/kernels/cm4_f32.hpp"
#include "arcpilot/fw/kernels/cm4_fixed.hpp"
#endif

namespace arcpilot::fw::kernels::selected {

#if defined(ARCPILOT_KERNELS_AVX2)
inline constexpr const char* kName = "avx2";
using avx2::dense_f32;
using avx2::GateCacheF32;
using avx2::gates_f32;
using avx2::tanh_affine;
using avx2::matvec_exact;
using avx2::requantize_sums;
using avx2::activate_q15;
using avx2::lstm_update_q15;
using scalar::input_q15;
#elif defined(ARCPILOT_KERNELS_CM4)
inline constexpr const char* kName = "cm4";
using cm4::dense_f32;
using scalar::GateCacheF32;
using cm4::gates_f32;
using scalar::tanh_affine;
using cm4::dense_fixed;
using cm4::gates_fixed;
using cm4::matvec_exact;
using scalar::requantize_sums;
using cm4::activate_q15;
using cm4::lstm_update_q15;
using cm4::input_q15;
#else
inline constexpr const char* kName = "scalar";
using scalar::dense_f32;
using scalar::GateCacheF32;
using scalar::gates_f32;
using scalar::tanh_affine;
using scalar::matvec_exact;
using scalar::requantize_sums;
using scalar::activate_q15;
using scalar::lstm_update_q15;
using scalar::input_q15;
#endif

#if !defined(ARCPILOT_KERNELS_CM4)
// A fixed-point layer: its matvec, then its requantisation (the M4's kernels
// do both in one pass). y = relu?(requantize(W x 2^ka + b 2^kb, sum, out)).
template <std::size_t In, std::size_t Out, bool Relu>
void dense_fixed(const std::int16_t* w, const std::int16_t* b, int ka, int kb, int sum, int out, const std::int16_t* x,
                 std::int16_t* y) {
  std::int64_t acc[Out];
  matvec_exact<In, Out>(w, x, acc);
  requantize_sums<Out, Relu>(acc, ka, nullptr, 0, b, kb, sum, out, y);
}

// z = requantize(Wx x 2^kx + Wh h 2^kh + b 2^kb, sum, pre); `first`: h is zero.
template <std::size_t D, std::size_t U, std::size_t G>
void gates_fixed(const std::int16_t* wx, const std::int16_t* wh, const std::int16_t* b, int kx, int kh, int kb, int sum,
                 int pre, const std::int16_t* x, const std::int16_t* h, bool first, std::int16_t* z) {
  std::int64_t sx[G];
  std::int64_t sh[G];
  matvec_exact<D, G>(wx, x, sx);
  if (!first) matvec_exact<U, G>(wh, h, sh);
  requantize_sums<G, false>(sx, kx, first ? nullptr : sh, kh, b, kb, sum, pre, z);
}
#endif

}  // namespace arcpilot::fw::kernels::selected
