// Sigmoid and tanh for the float32 path: branch-free so that loops over a layer
// vectorise. tanh(x) = (1 - e) / (1 + e), e = exp(-2|x|) by Cody-Waite range
// reduction and a degree-6 polynomial; absolute error below 3e-7. NaN propagates.
// The scalar and vector versions perform the same IEEE operations in the same
// order, so host (vector) and Cortex-M4 (scalar) agree bit for bit.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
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
  const std::int32_t n = static_cast<std::int32_t>(t + 0.5f);
  const float nf = static_cast<float>(n);
  const float r = (y + nf * 0.693145751953125f) + nf * 1.428606820309417e-6f;  // |r| <= ln2/2
  const float p = exp_poly(r);
  const float scale = std::bit_cast<float>((127 - n) << 23);  // 2^-n, n in [0, 26]
  const float e = p * scale;
  return std::copysign((1.0f - e) / (1.0f + e), x);
}

inline float sigmoid_f32(float x) { return 0.5f + 0.5f * tanh_f32(0.5f * x); }

#if defined(__GNUC__) && (defined(__SSE2__) || defined(__ARM_NEON))
// The same arithmetic four (AVX: eight) lanes at a time, GCC vector
// extensions: under the default -ftrapping-math GCC does not vectorise the
// scalar loop by itself.
typedef float v4f_act __attribute__((vector_size(16)));
typedef std::int32_t v4i_act __attribute__((vector_size(16)));
// The clamps of tanh_f32 with its NaN behaviour: min(9, a) keeps a NaN a,
// max(t, 0) turns a NaN t into 0 (and -0 into +0, which rounds to the same n).
#if defined(__SSE__)
inline v4f_act min_keep_nan(v4f_act c, v4f_act a) { return __builtin_ia32_minps(c, a); }  // c < a ? c : a
inline v4f_act max_drop_nan(v4f_act t, v4f_act c) { return __builtin_ia32_maxps(t, c); }  // t > c ? t : c
#else
inline v4f_act min_keep_nan(v4f_act c, v4f_act a) { return c < a ? c : a; }
inline v4f_act max_drop_nan(v4f_act t, v4f_act c) { return t > c ? t : c; }
#endif
#if defined(__AVX__)
typedef float v8f_act __attribute__((vector_size(32)));
typedef std::int32_t v8i_act __attribute__((vector_size(32)));
inline v8f_act min_keep_nan(v8f_act c, v8f_act a) { return __builtin_ia32_minps256(c, a); }
inline v8f_act max_drop_nan(v8f_act t, v8f_act c) { return __builtin_ia32_maxps256(t, c); }
#endif

// VF: a float vector type, VI: the int32 vector of the same lanes.
template <class VF, class VI>
inline VF tanh_vec(VF x) {
  const VI sign = std::bit_cast<VI>(x) & static_cast<std::int32_t>(0x80000000u);
  VF a = std::bit_cast<VF>(std::bit_cast<VI>(x) & 0x7FFFFFFF);
  a = min_keep_nan(VF{} + 9.0f, a);  // a > 9 ? 9 : a
  const VF y = -2.0f * a;
  VF t = a * 2.88539008f;
  t = max_drop_nan(t, VF{});  // t >= 0 ? t : 0
  const VI n = __builtin_convertvector(t + 0.5f, VI);
  const VF nf = __builtin_convertvector(n, VF);
  const VF r = (y + nf * 0.693145751953125f) + nf * 1.428606820309417e-6f;
  const VF p = exp_poly(r);
  const VF e = p * std::bit_cast<VF>((127 - n) << 23);
  const VF m = (1.0f - e) / (1.0f + e);
  return std::bit_cast<VF>(std::bit_cast<VI>(m) | sign);
}
inline v4f_act tanh_v4(v4f_act x) { return tanh_vec<v4f_act, v4i_act>(x); }
#define ARCPILOT_ACT_SIMD 1
#endif

// out[i] = tanh(k * in[i]) * s + o over n values; lane by lane the same
// operations as tanh_f32, so the width does not change a bit.
inline void tanh_affine(const float* in, float* out, std::size_t n, float k, float s, float o) {
#if defined(ARCPILOT_ACT_SIMD) && defined(__AVX__)
  const std::size_t n8 = n / 8 * 8;
  for (std::size_t i = 0; i < n8; i += 8) {
    v8f_act v;
    __builtin_memcpy(&v, in + i, sizeof v);
    v = tanh_vec<v8f_act, v8i_act>(k * v) * s + o;
    __builtin_memcpy(out + i, &v, sizeof v);
  }
#else
  const std::size_t n8 = 0;
#endif
#ifdef ARCPILOT_ACT_SIMD
  const std::size_t n4 = n / 4 * 4;
  for (std::size_t i = n8; i < n4; i += 4) {
    v4f_act v;
    __builtin_memcpy(&v, in + i, sizeof v);
    v = tanh_v4(k * v) * s + o;
    __builtin_memcpy(out + i, &v, sizeof v);
  }
#else
  const std::size_t n4 = n8;
#endif
  for (std::size_t i = n4; i < n; ++i) out[i] = tanh_f32(k * in[i]) * s + o;
}

}  // namespace arcpilot::fw::act
