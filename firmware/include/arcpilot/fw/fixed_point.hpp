// Fixed-point arithmetic of the policy: int16 values with a number of fractional
// bits (Q format), exact int64 sums, one rounding (half up) per requantisation,
// saturation to int16. No float except the two conversions, both exact.
#pragma once

#include <cstddef>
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

// y[j] = sum_i W[j][i] * x[i], exactly. x is split as 256 * hi + lo with hi in
// [-128, 127] and lo in [0, 255]: then both partial sums fit int32 for In <= 256
// (In * 32768 * 255 < 2^31), which lets the compiler use 16-bit multiply-add
// instructions, and the int64 result is exact.
template <std::size_t In, std::size_t Out>
void matvec_exact(const std::int16_t* __restrict w, const std::int16_t* __restrict x, std::int64_t* __restrict y) {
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

}  // namespace arcpilot::fw::fx
