// Sigmoid and tanh for the fixed-point path: one tanh table in Q15 over [0, 8]
// with linear interpolation, odd symmetry, and sigmoid(x) = (1 + tanh(x/2)) / 2.
// Integer-only, so host and Cortex-M4 agree bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace arcpilot::fw::act {

inline constexpr int kTanhStepLog2 = 7;                 // 128 table steps per unit
inline constexpr std::size_t kTanhSegments = 1024;      // covers [0, 8]; tanh(8) = 1 - 2.3e-7
extern const std::int16_t kTanhQ15[kTanhSegments + 2];  // the last entry repeated once

// tanh of x / 2^frac in Q15; frac in [0, 16]. In table steps with 16
// fractional bits the argument is pos = |x| << (7 + 16 - frac); at or past the
// table's end (|x| >= 2^(3 + frac), i.e. pos >= 1024 << 16) the result is the
// last entry. Here |x| is clamped to 2^(3 + frac) first, so pos <= 2^26 fits
// 32 bits and the end reads segment 1024 at fraction 0 (the padding entry
// kTanhQ15[1025] repeats kTanhQ15[1024]): the same value, without a branch
// (the sign of a gate pre-activation is a coin flip for a branch predictor).
inline std::int16_t tanh_q15(std::int16_t x, int frac) {
  const std::int32_t sign = x >> 15;                       // -1 or 0 (arithmetic shift, C++20)
  std::int32_t ax = (std::int32_t{x} ^ sign) - sign;       // |x|, up to 2^15
  const std::int32_t lim = std::int32_t{1} << (3 + frac);  // tanh(lim / 2^frac) = tanh(8)
  ax = ax < lim ? ax : lim;
  const auto pos = static_cast<std::uint32_t>(ax) << (kTanhStepLog2 + 16 - frac);  // <= 2^26
  const std::uint32_t idx = pos >> 16;                                             // <= 1024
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

}  // namespace arcpilot::fw::act
