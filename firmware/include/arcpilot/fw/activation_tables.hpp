// Sigmoid and tanh for the fixed-point path: one tanh table in Q15 over [0, 8]
// with linear interpolation, odd symmetry, and sigmoid(x) = (1 + tanh(x/2)) / 2.
// Integer-only, so host and Cortex-M4 agree bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace arcpilot::fw::act {

inline constexpr int kTanhStepLog2 = 7;             // 128 table steps per unit
inline constexpr std::size_t kTanhSegments = 1024;  // covers [0, 8]; tanh(8) = 1 - 2.3e-7
extern const std::int16_t kTanhQ15[kTanhSegments + 1];

// tanh of x / 2^frac, result in Q15; frac in [0, 16].
inline std::int16_t tanh_q15(std::int16_t x, int frac) {
  const std::int32_t ax = x < 0 ? -std::int32_t{x} : std::int32_t{x};  // up to 2^15
  // Position in table steps with 16 fractional bits; ax < 2^16 and shift <= 23.
  const std::uint64_t pos = static_cast<std::uint64_t>(ax) << (kTanhStepLog2 + 16 - frac);
  const std::uint64_t idx = pos >> 16;
  std::int32_t r;
  if (idx >= kTanhSegments) {
    r = kTanhQ15[kTanhSegments];
  } else {
    const std::int32_t lo = kTanhQ15[idx];
    const std::int32_t hi = kTanhQ15[idx + 1];
    const auto f = static_cast<std::int32_t>(pos & 0xFFFFu);
    // (hi - lo) < 2^15 and f < 2^16: the product fits int32.
    r = lo + (((hi - lo) * f + 0x8000) >> 16);
  }
  return static_cast<std::int16_t>(x < 0 ? -r : r);
}

// sigmoid of x / 2^frac in Q15, saturated to 32767; frac in [0, 15].
inline std::int16_t sigmoid_q15(std::int16_t x, int frac) {
  const std::int32_t t = tanh_q15(x, frac + 1);  // tanh(x / 2)
  const std::int32_t s = (32768 + t + 1) >> 1;
  return static_cast<std::int16_t>(s > 32767 ? 32767 : s);
}

}  // namespace arcpilot::fw::act
