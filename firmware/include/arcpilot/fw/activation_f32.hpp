// Sigmoid and tanh for the float32 path: branch-free so that loops over a layer
// vectorise. tanh(x) = (1 - e) / (1 + e), e = exp(-2|x|) by Cody-Waite range
// reduction and a degree-6 polynomial; absolute error below 3e-7. NaN propagates.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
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

#if defined(__GNUC__) && (defined(__SSE2__) || defined(__ARM_NEON))
// The same arithmetic four lanes at a time (GCC vector extensions): under the
// default -ftrapping-math GCC does not vectorise the scalar loop by itself.
typedef float v4f_act __attribute__((vector_size(16)));
typedef std::int32_t v4i_act __attribute__((vector_size(16)));
inline v4f_act tanh_v4(v4f_act x) {
  const v4i_act sign = std::bit_cast<v4i_act>(x) & static_cast<std::int32_t>(0x80000000u);
  v4f_act a = std::bit_cast<v4f_act>(std::bit_cast<v4i_act>(x) & 0x7FFFFFFF);
  a = a > 9.0f ? v4f_act{} + 9.0f : a;  // NaN lanes compare false and stay NaN
  const v4f_act y = -2.0f * a;
  v4f_act t = a * 2.88539008f;
  t = t >= 0.0f ? t : v4f_act{};
  t = t > 26.0f ? v4f_act{} + 26.0f : t;
  const v4i_act n = __builtin_convertvector(t + 0.5f, v4i_act);
  const v4f_act nf = __builtin_convertvector(n, v4f_act);
  const v4f_act r = (y + nf * 0.693145751953125f) + nf * 1.428606820309417e-6f;
  v4f_act p = v4f_act{} + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const v4f_act e = p * std::bit_cast<v4f_act>((127 - n) << 23);
  const v4f_act m = (1.0f - e) / (1.0f + e);
  return std::bit_cast<v4f_act>(std::bit_cast<v4i_act>(m) | sign);
}
#define ARCPILOT_ACT_SIMD 1
#endif

// out[i] = tanh(k * in[i]) * s + o over n values (n a multiple of 4 on the SIMD path).
inline void tanh_affine(const float* in, float* out, std::size_t n, float k, float s, float o) {
#ifdef ARCPILOT_ACT_SIMD
  for (std::size_t i = 0; i + 4 <= n; i += 4) {
    v4f_act v;
    __builtin_memcpy(&v, in + i, sizeof v);
    v = tanh_v4(k * v) * s + o;
    __builtin_memcpy(out + i, &v, sizeof v);
  }
  for (std::size_t i = n / 4 * 4; i < n; ++i) out[i] = tanh_f32(k * in[i]) * s + o;
#else
  for (std::size_t i = 0; i < n; ++i) out[i] = tanh_f32(k * in[i]) * s + o;
#endif
}

}  // namespace arcpilot::fw::act
