// Float32 layer kernels in portable C++: the reference that every other
// backend matches bit for bit, and the Cortex-M4F's kernels (fmaf is one VFMA
// there). A row has n terms w[i] x[i], n % 4 == 0 (a Dense row: W x; an LSTM
// gate row: [Wx Wh] [x; h], n = D + U, or Wx x alone, n = D, at the first
// step, whose h is zero):
//   p[i mod 8] = fma(w[i], x[i], p[i mod 8]) for i = 0 .. n - 1 in order,
//   from p[k] = +0; the sum is ((p0 + p4) + (p1 + p5)) + ((p2 + p6) + (p3 + p7));
// then the bias is added (and ReLU applied, for the hidden Dense layers).
#pragma once

#include <cstddef>

#include "arcpilot/fw/activation_f32.hpp"

namespace arcpilot::fw::kernels::scalar {

inline float fmac(float a, float b, float c) { return __builtin_fmaf(a, b, c); }

// ReLU with NaN propagating and -0 -> +0.
inline float relu(float v) { return v > 0.0f ? v : (v == v ? 0.0f : v); }

// One row's p[0..7].
struct Partials {
  float p[8] = {};

  // Terms First .. First + N - 1 of the row, from w and x.
  template <std::size_t N, std::size_t First = 0>
  void add(const float* __restrict w, const float* __restrict x) {
    static_assert(N % 4 == 0 && First % 4 == 0);
    if constexpr (First % 8 == 0) {
      constexpr std::size_t kMain = N / 8 * 8;
      for (std::size_t i = 0; i < kMain; i += 8) {
        p[0] = fmac(w[i], x[i], p[0]);
        p[1] = fmac(w[i + 1], x[i + 1], p[1]);
        p[2] = fmac(w[i + 2], x[i + 2], p[2]);
        p[3] = fmac(w[i + 3], x[i + 3], p[3]);
        p[4] = fmac(w[i + 4], x[i + 4], p[4]);
        p[5] = fmac(w[i + 5], x[i + 5], p[5]);
        p[6] = fmac(w[i + 6], x[i + 6], p[6]);
        p[7] = fmac(w[i + 7], x[i + 7], p[7]);
      }
      if constexpr (N % 8 != 0) {
        p[0] = fmac(w[kMain], x[kMain], p[0]);
        p[1] = fmac(w[kMain + 1], x[kMain + 1], p[1]);
        p[2] = fmac(w[kMain + 2], x[kMain + 2], p[2]);
        p[3] = fmac(w[kMain + 3], x[kMain + 3], p[3]);
      }
    } else {
      static_assert(N <= 32, "short segments only");
#pragma GCC unroll 32
      for (std::size_t i = 0; i < N; ++i) p[(First + i) % 8] = fmac(w[i], x[i], p[(First + i) % 8]);
    }
  }
  float sum() const { return ((p[0] + p[4]) + (p[1] + p[5])) + ((p[2] + p[6]) + (p[3] + p[7])); }
};

// y = act(W x + b), W row-major [Out][In].
template <std::size_t In, std::size_t Out, bool Relu>
void dense_f32(const float* __restrict w, const float* __restrict b, const float* __restrict x, float* __restrict y) {
  for (std::size_t j = 0; j < Out; ++j) {
    Partials a;
    a.add<In>(w + j * In, x);
    const float v = a.sum() + b[j];
    y[j] = Relu ? relu(v) : v;
  }
}

// What a backend keeps from the gate weights at bind (nothing here).
template <std::size_t D, std::size_t U, std::size_t G>
struct GateCacheF32 {
  void bind(const float*, const float*) {}
};

// z = [Wx Wh] [x; h] + b over the G gate rows, Wx [G][D] and Wh [G][U]; `first`: h is zero.
template <std::size_t D, std::size_t U, std::size_t G>
void gates_f32(const float* __restrict wx, const float* __restrict wh, const GateCacheF32<D, U, G>&,
               const float* __restrict b, const float* __restrict x, const float* __restrict h, bool first,
               float* __restrict z) {
  for (std::size_t j = 0; j < G; ++j) {
    Partials a;
    a.add<D>(wx + j * D, x);
    if (!first) a.add<U, D>(wh + j * U, h);
    z[j] = a.sum() + b[j];
  }
}

// out[i] = tanh(k * in[i]) * s + o for N values; out is in or disjoint from it.
template <std::size_t N>
void tanh_affine(const float* in, float* out, float k, float s, float o) {
  for (std::size_t i = 0; i < N; ++i) out[i] = act::tanh_f32(k * in[i]) * s + o;
}

}  // namespace arcpilot::fw::kernels::scalar
