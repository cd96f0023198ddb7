// The policy's two number types (RTNeural-like: the layers in policy_net.hpp
// are written once over a type that supplies the arithmetic). Each forwards to
// the kernels that kernels/backend.hpp selects for the build.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/activation_f32.hpp"
#include "arcpilot/fw/activation_tables.hpp"
#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/fixed_point.hpp"
#include "arcpilot/fw/kernels/backend.hpp"
#include "arcpilot/fw/types.hpp"

namespace arcpilot::fw {

namespace nn {

namespace kern = kernels::selected;

// Gate rows of an LSTM of U units (gates i, f, c, o stacked by rows).
template <std::size_t U>
inline constexpr std::size_t kGateRowsOf = arch::kLstmGates* U;

// ---------------------------------------------------------------- float32
struct F32 {
  using value = float;
  using weight = float;
  static constexpr NumberType kType = NumberType::kF32;
  struct DenseQ {
    void set(const QFormats&, arch::Tensor, arch::Tensor, ActPoint, ActPoint) {}
  };
  // An LSTM of D inputs and U units: what its kernels keep from the weights.
  template <std::size_t D, std::size_t U>
  struct LstmQ {
    void set(const QFormats&) {}
    void bind(const weight* wx, const weight* wh) { cache.bind(wx, wh); }
    [[no_unique_address]] kern::GateCacheF32<D, U, kGateRowsOf<U>> cache{};
  };

  template <class Q>
  static void input(const Observation& o, value* x, const Q&) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = o[i];
  }

  template <std::size_t In, std::size_t Out, bool Relu>
  static void dense(const weight* w, const weight* b, const DenseQ&, const value* x, value* y) {
    kern::dense_f32<In, Out, Relu>(w, b, x, y);
  }

  // z = [Wx Wh] [x; h] + b, one row sum per gate; `first` = h is zero (Wx x alone).
  template <std::size_t D, std::size_t U>
  static void gates(const weight* wx, const weight* wh, const weight* b, const LstmQ<D, U>& q, const value* x,
                    const value* h, bool first, value* z) {
    kern::gates_f32<D, U, kGateRowsOf<U>>(wx, wh, q.cache, b, x, h, first, z);
  }

  // In place: z (gate pre-activations) -> gate values; then c and h updated.
  template <std::size_t D, std::size_t U>
  static void cell(value* z, value* c, value* h, bool first, const LstmQ<D, U>&) {
    // sigmoid(x) = 0.5 + 0.5 tanh(x / 2)
    kern::tanh_affine<2 * U>(z, z, 0.5f, 0.5f, 0.5f);
    kern::tanh_affine<U>(z + 2 * U, z + 2 * U, 1.0f, 1.0f, 0.0f);
    kern::tanh_affine<U>(z + 3 * U, z + 3 * U, 0.5f, 0.5f, 0.5f);
    for (std::size_t j = 0; j < U; ++j) {
      const float fc = first ? 0.0f : z[U + j] * c[j];
      c[j] = fc + z[j] * z[2 * U + j];
    }
    float tc[U];
    kern::tanh_affine<U>(c, tc, 1.0f, 1.0f, 0.0f);
    for (std::size_t j = 0; j < U; ++j) h[j] = z[3 * U + j] * tc[j];
  }

  static float output(value pre, const DenseQ&) { return act::tanh_f32(pre); }
};

// ---------------------------------------------------------------- fixed point
struct Fixed {
  using value = std::int16_t;
  using weight = std::int16_t;
  static constexpr NumberType kType = NumberType::kFixed;

  // y = requant(W x + b): the bias joins the exact sum at the larger fraction.
  struct DenseQ {
    int in = 0, out = 0;    // input and output fractions
    int sum = 0;            // fraction of the combined sum
    int sum_mul_log2 = 0;   // W x is multiplied by 2^this to reach `sum`
    int bias_mul_log2 = 0;  // b likewise
    void set(const QFormats& q, arch::Tensor w, arch::Tensor b, ActPoint x, ActPoint y) {
      in = q.act[static_cast<std::size_t>(x)];
      out = q.act[static_cast<std::size_t>(y)];
      const int fw = q.weight[static_cast<std::size_t>(w)] + in;
      const int fb = q.weight[static_cast<std::size_t>(b)];
      sum = fw > fb ? fw : fb;
      sum_mul_log2 = sum - fw;
      bias_mul_log2 = sum - fb;
    }
  };
  template <std::size_t D, std::size_t U>
  struct LstmQ {
    int in = 0, hidden = 0, pre = 0, cell = 0;
    int sum = 0, x_mul_log2 = 0, h_mul_log2 = 0, b_mul_log2 = 0;
    void bind(const weight*, const weight*) {}
    void set(const QFormats& q) {
      in = q.act[static_cast<std::size_t>(ActPoint::kInput)];
      hidden = q.act[static_cast<std::size_t>(ActPoint::kHidden)];
      pre = q.act[static_cast<std::size_t>(ActPoint::kGatePre)];
      cell = q.act[static_cast<std::size_t>(ActPoint::kCell)];
      const int fx = q.weight[static_cast<std::size_t>(arch::Tensor::kLstmWx)] + in;
      const int fh = q.weight[static_cast<std::size_t>(arch::Tensor::kLstmWh)] + hidden;
      const int fb = q.weight[static_cast<std::size_t>(arch::Tensor::kLstmB)];
      sum = fx > fh ? (fx > fb ? fx : fb) : (fh > fb ? fh : fb);
      x_mul_log2 = sum - fx;
      h_mul_log2 = sum - fh;
      b_mul_log2 = sum - fb;
    }
  };

  template <class Q>
  static void input(const Observation& o, value* x, const Q& q) {
    kern::input_q15<arch::kObsDim>(o.data(), x, q.in);
  }

  template <std::size_t In, std::size_t Out, bool Relu>
  static void dense(const weight* w, const weight* b, const DenseQ& q, const value* x, value* y) {
    kern::dense_fixed<In, Out, Relu>(w, b, q.sum_mul_log2, q.bias_mul_log2, q.sum, q.out, x, y);
  }

  template <std::size_t D, std::size_t U>
  static void gates(const weight* wx, const weight* wh, const weight* b, const LstmQ<D, U>& q, const value* x,
                    const value* h, bool first, value* z) {
    kern::gates_fixed<D, U, kGateRowsOf<U>>(wx, wh, b, q.x_mul_log2, q.h_mul_log2, q.b_mul_log2, q.sum, q.pre, x, h,
                                            first, z);
  }

  template <std::size_t D, std::size_t U>
  static void cell(value* z, value* c, value* h, bool first, const LstmQ<D, U>& q) {
    kern::activate_q15<2 * U, true>(z, z, q.pre);
    kern::activate_q15<U, false>(z + 2 * U, z + 2 * U, q.pre);
    kern::activate_q15<U, true>(z + 3 * U, z + 3 * U, q.pre);
    kern::lstm_update_q15<U>(z, c, h, first, q.cell, q.hidden);
  }

  static float output(value pre, const DenseQ& q) { return fx::to_float(act::tanh_q15(pre, q.out), 15); }
};

}  // namespace nn
}  // namespace arcpilot::fw
