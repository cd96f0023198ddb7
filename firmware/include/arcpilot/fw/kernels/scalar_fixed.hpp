// Fixed-point layer kernels in portable C++: the reference that every other
// backend matches bit for bit (all of them are exact integer arithmetic), and
// the kernels of any build without a faster one.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/activation_tables.hpp"
#include "arcpilot/fw/fixed_point.hpp"

namespace arcpilot::fw::kernels::scalar {

// out[i] = fx::from_float(in[i], frac): the network's input conversion.
template <std::size_t N>
void input_q15(const float* in, std::int16_t* out, int frac) {
  for (std::size_t i = 0; i < N; ++i) out[i] = fx::from_float(in[i], frac);
}

// y[j] = sum_i W[j][i] * x[i], exactly (the int64 sum). W is row-major
// [Out][In], any alignment of 2. x is split as 256 * hi + lo with hi in
// [-128, 127] and lo in [0, 255]. Then |W * hi| <= 2^22 and |W * lo| <=
// 32768 * 255, so for In <= 256 both partial sums (and any sum of a subset of
// their terms) stay below 256 * 2^22 = 2^30 and 256 * 32768 * 255 < 2^31: they
// fit int32, and the int64 result 256 * hi_sum + lo_sum is exact.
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

// A layer's requantisation: y[j] = relu?(requantize(a[j] * 2^ka + a2[j] * 2^ka2
// + b[j] * 2^kb, from, to)) for j < N, a2 optional (nullptr: zero). Shifts >= 0;
// callers keep every sum below 2^62 (the Q-format rules).
template <std::size_t N, bool Relu>
void requantize_sums(const std::int64_t* a, int ka, const std::int64_t* a2, int ka2, const std::int16_t* b, int kb,
                     int from_frac, int to_frac, std::int16_t* y) {
  for (std::size_t j = 0; j < N; ++j) {
    const std::int64_t v = a[j] * (std::int64_t{1} << ka) + (a2 != nullptr ? a2[j] * (std::int64_t{1} << ka2) : 0) +
                           b[j] * (std::int64_t{1} << kb);
    const std::int16_t q = fx::requantize(v, from_frac, to_frac);
    y[j] = Relu ? (q > 0 ? q : std::int16_t{0}) : q;
  }
}

// out[i] = tanh_q15(in[i], frac), or sigmoid_q15 when Sigmoid, for N values;
// out is in or disjoint from it.
template <std::size_t N, bool Sigmoid>
void activate_q15(const std::int16_t* in, std::int16_t* out, int frac) {
  for (std::size_t i = 0; i < N; ++i) out[i] = Sigmoid ? act::sigmoid_q15(in[i], frac) : act::tanh_q15(in[i], frac);
}

// The LSTM cell update from activated gates z = [i f g o] (Q15, U each):
// c = f * c + i * g (at the cell's fraction; f * c is zero when `first`),
// h = o * tanh(c) (at the hidden fraction). f*c has fraction 15 + cell, i*g
// has 30: f*c is aligned up to 30 (cell <= 15). Inlined into the cell: GCC
// keeps it out of line otherwise, and the call costs the M4F per step.
template <std::size_t U>
[[gnu::always_inline]] inline void lstm_update_q15(const std::int16_t* z, std::int16_t* c, std::int16_t* h, bool first,
                                                   int cell, int hidden) {
  const std::int64_t mc = std::int64_t{1} << (15 - cell);
  for (std::size_t j = 0; j < U; ++j) {
    const std::int64_t fc = first ? 0 : std::int64_t{z[U + j]} * c[j] * mc;
    c[j] = fx::requantize(fc + std::int64_t{z[j]} * z[2 * U + j], 30, cell);
  }
  std::int16_t tc[U];
  activate_q15<U, false>(c, tc, cell);
  for (std::size_t j = 0; j < U; ++j) {
    const std::int64_t oh = std::int64_t{z[3 * U + j]} * tc[j];
    h[j] = fx::requantize(oh, 30, hidden);
  }
}

}  // namespace arcpilot::fw::kernels::scalar
