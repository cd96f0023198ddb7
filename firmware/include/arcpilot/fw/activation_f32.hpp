// Sigmoid and tanh for the float32 path: branch-free, so that a layer's loop
// can run them lane by lane (kernels/avx2_f32.hpp). tanh(x) = (1 - e) / (1 + e),
// e = exp(-2|x|) by Cody-Waite range reduction and a degree-6 polynomial;
// absolute error below 3e-7. NaN propagates. Every kernel performs these IEEE
// operations in this order, so host (vector) and Cortex-M4 (scalar) agree bit
// for bit.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace arcpilot::fw::act {

// e^r for |r| <= ln2/2: the degree-6 Taylor polynomial by Estrin's scheme
// (three levels deep instead of Horner's six, for latency; the LSTM is a
// chain of activations). Generic so that the vector and scalar paths evaluate
// it with the same operations in the same order.
template <class T>
inline T exp_poly(T r) {
  const T r2 = r * r;
  const T r4 = r2 * r2;
  const T p01 = r + 1.0f;
  const T p23 = r * (1.0f / 6.0f) + 0.5f;
  const T p456 = (r * (1.0f / 120.0f) + 1.0f / 24.0f) + r2 * (1.0f / 720.0f);
  return (p01 + r2 * p23) + r4 * p456;
}

inline float tanh_f32(float x) {
  float a = std::fabs(x);
  a = a > 9.0f ? 9.0f : a;  // tanh(9) = 1 - 3e-8; NaN stays NaN
  const float y = -2.0f * a;
  float t = a * 2.88539008f;  // -y * log2(e), at most 9 * 2.885 < 26
  t = t >= 0.0f ? t : 0.0f;   // NaN -> 0, keeps the conversion defined
  // n only has to be near t (the polynomial covers |r| <= ln2/2 and a little
  // more); lround would be a libm call per value on the M4F.
  const std::int32_t n = static_cast<std::int32_t>(t + 0.5f);  // NOLINT(bugprone-incorrect-roundings)
  const float nf = static_cast<float>(n);
  const float r = (y + nf * 0.693145751953125f) + nf * 1.428606820309417e-6f;  // |r| <= ln2/2
  const float p = exp_poly(r);
  const float scale = std::bit_cast<float>((127 - n) << 23);  // 2^-n, n in [0, 26]
  const float e = p * scale;
  return std::copysign((1.0f - e) / (1.0f + e), x);
}

inline float sigmoid_f32(float x) { return 0.5f + 0.5f * tanh_f32(0.5f * x); }

}  // namespace arcpilot::fw::act
