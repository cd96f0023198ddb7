// Fixed-point kernels for Cortex-M4 (ARMv7E-M DSP extension). The M4F's other
// kernels are the scalar ones: its float32 loops compile to one VFMA per term,
// and requantisation and activations have no faster M4 form.
#pragma once

#if !defined(__ARM_FEATURE_DSP)
#error "kernels/cm4_fixed.hpp needs the DSP extension (SMLALD)"
#endif

#include <arm_acle.h>

#include <cstddef>
#include <cstdint>

namespace arcpilot::fw::kernels::cm4 {

// scalar::matvec_exact's integers: SMLALD adds two int16 x int16 products to
// an int64 accumulator exactly (no split needed), two terms per instruction;
// four rows share each load of x. In is even for every layer, rows start
// 4-byte aligned (In * 2 bytes from a 16-byte aligned tensor) and the core
// allows unaligned LDR anyway.
template <std::size_t In, std::size_t Out>
void matvec_exact(const std::int16_t* __restrict w, const std::int16_t* __restrict x, std::int64_t* __restrict y) {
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

}  // namespace arcpilot::fw::kernels::cm4
