// Sigmoid and tanh for the float32 path: branch-free so that loops over a layer
// vectorise. tanh(x) = (1 - e) / (1 + e), e = exp(-2|x|) by Cody-Waite range
// reduction and a degree-6 polynomial; absolute error below 3e-7. NaN propagates.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace arcpilot::fw::act {

inline float tanh_f32(float x) {
  float a = std::fabs(x);
  a = a > 9.0f ? 9.0f : a;  // tanh(9) = 1 - 3e-8; NaN stays NaN
  const float y = -2.0f * a;
  float t = a * 2.88539008f;  // -y * log2(e), in [0, 26]
  t = t >= 0.0f ? t : 0.0f;   // NaN -> 0, keeps the conversion defined
  t = t > 26.0f ? 26.0f : t;
  const std::int32_t n = static_cast<std::int32_t>(t + 0.5f);
  const float nf = static_cast<float>(n);
  const float r = (y + nf * 0.693145751953125f) + nf * 1.428606820309417e-6f;  // |r| <= ln2/2
  float p = 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const float scale = std::bit_cast<float>((127 - n) << 23);  // 2^-n, n in [0, 26]
  const float e = p * scale;
  return std::copysign((1.0f - e) / (1.0f + e), x);
}

inline float sigmoid_f32(float x) { return 0.5f + 0.5f * tanh_f32(0.5f * x); }

}  // namespace arcpilot::fw::act
