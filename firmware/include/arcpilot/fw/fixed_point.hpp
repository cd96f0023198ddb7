// Fixed-point arithmetic of the policy: int16 values with a number of fractional
// bits (Q format), exact int64 sums, one rounding (half up) per requantisation,
// saturation to int16. No float except the two conversions, both exact. The
// layer kernels built on these are in kernels/.
#pragma once

#include <cstdint>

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

}  // namespace arcpilot::fw::fx
