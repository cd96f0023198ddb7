// The policy network, templated on the number type (RTNeural-like): layers with
// compile-time sizes, each with one forward(), over a number-type policy that
// supplies the arithmetic (F32 or Fixed). The topology (SPEC §3) is written once:
//   ARC:  LSTM 12->20 over the window from zero state, h -> Dense 20->200 ReLU
//         -> Dense 200->200 ReLU -> Dense 200->1 tanh
//   DDPG: newest observation -> Dense 12->200 ReLU -> 200->200 ReLU -> 200->1 tanh
// Gates i, f, c, o (Keras): c = f*c + i*tanh(z_c), h = o*tanh(c).
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "arcpilot/fw/activation_f32.hpp"
#include "arcpilot/fw/activation_tables.hpp"
#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/fixed_point.hpp"

#if defined(__GNUC__) && (defined(__SSE2__) || defined(__ARM_NEON) || defined(__AVX__))
#define ARCPILOT_NN_SIMD 1
#else
#define ARCPILOT_NN_SIMD 0
#endif

namespace arcpilot::fw {

using Observation = std::array<float, arch::kObsDim>;
using ObsWindow = std::array<Observation, arch::kWindow>;  // [0] oldest .. [kWindow-1] newest

namespace nn {

inline constexpr std::size_t kGateRows = arch::kLstmGates * arch::kLstmUnits;
inline constexpr std::size_t kU = arch::kLstmUnits;
inline constexpr std::size_t kH = arch::kHidden;

// Largest |value| seen at each activation point (float path), for calibration.
struct ActRange {
  std::array<float, kActPointCount> max_abs{};
  void note(ActPoint p, const float* v, std::size_t n) {
    float& m = max_abs[static_cast<std::size_t>(p)];
    for (std::size_t i = 0; i < n; ++i) {
      const float a = v[i] < 0 ? -v[i] : v[i];
      m = a > m ? a : m;
    }
  }
};

// ---------------------------------------------------------------- float32
namespace f32k {

// y = W x (+ y when Accumulate), W row-major [Out][In]; plain loops with four
// independent partial sums per row (no reassociation needed to vectorise).
template <std::size_t In, std::size_t Out, bool Accumulate>
void matvec_scalar(const float* __restrict w, const float* __restrict x, float* __restrict y) {
  static_assert(In % 4 == 0);
  for (std::size_t j = 0; j < Out; ++j) {
    const float* r = w + j * In;
    float a0 = 0, a1 = 0, a2 = 0, a3 = 0;
    for (std::size_t i = 0; i < In; i += 4) {
      a0 += r[i] * x[i];
      a1 += r[i + 1] * x[i + 1];
      a2 += r[i + 2] * x[i + 2];
      a3 += r[i + 3] * x[i + 3];
    }
    const float s = (a0 + a1) + (a2 + a3);
    y[j] = Accumulate ? y[j] + s : s;
  }
}

#if ARCPILOT_NN_SIMD
// The same sums as matvec_scalar, bit for bit (lane k of a row's accumulator
// holds the terms i = k mod 4, reduced as (a0 + a1) + (a2 + a3)), eight rows
// at a time sharing each load of x, with the bias and ReLU applied on the way
// out. Every pointer is 16-byte aligned: tensors by parse_blob's check, rows
// because In * 4 bytes is a multiple of 16, scratch by alignas.
typedef float v4f __attribute__((vector_size(16)));
typedef std::int32_t v4i __attribute__((vector_size(16)));
typedef float v4f_alias __attribute__((vector_size(16), may_alias));  // views float arrays
// Typed aligned access (memcpy would lose the alignment and stop GCC folding
// the loads into the multiplies).
inline v4f load4(const float* p) { return *static_cast<const v4f_alias*>(__builtin_assume_aligned(p, 16)); }
inline void store4(float* p, v4f v) { *static_cast<v4f_alias*>(__builtin_assume_aligned(p, 16)) = v; }
inline float hsum(v4f a) { return (a[0] + a[1]) + (a[2] + a[3]); }

// {hsum(r0), hsum(r1), hsum(r2), hsum(r3)} with the same additions in the same order.
inline v4f hsum4(v4f r0, v4f r1, v4f r2, v4f r3) {
  const v4f s01 = __builtin_shuffle(r0, r1, v4i{0, 2, 4, 6}) + __builtin_shuffle(r0, r1, v4i{1, 3, 5, 7});
  const v4f s23 = __builtin_shuffle(r2, r3, v4i{0, 2, 4, 6}) + __builtin_shuffle(r2, r3, v4i{1, 3, 5, 7});
  return __builtin_shuffle(s01, s23, v4i{0, 2, 4, 6}) + __builtin_shuffle(s01, s23, v4i{1, 3, 5, 7});
}

// ReLU with NaN propagating and -0 -> +0, as the scalar `v > 0 ? v : (v == v ? 0 : v)`.
inline v4f relu4(v4f v) { return std::bit_cast<v4f>(std::bit_cast<v4i>(v) & ~(v <= 0.0f)); }

// s[0..1] = row sums of W[8 rows from r] * x, as two vectors of four rows.
template <std::size_t In>
inline void rows8(const float* __restrict r, const float* __restrict x, v4f* s) {
  static_assert(In % 4 == 0);
  v4f a0 = {}, a1 = {}, a2 = {}, a3 = {}, a4 = {}, a5 = {}, a6 = {}, a7 = {};
#pragma GCC unroll 2
  for (std::size_t i = 0; i < In; i += 4) {
    const v4f xv = load4(x + i);
    a0 += load4(r + i) * xv;
    a1 += load4(r + In + i) * xv;
    a2 += load4(r + 2 * In + i) * xv;
    a3 += load4(r + 3 * In + i) * xv;
    a4 += load4(r + 4 * In + i) * xv;
    a5 += load4(r + 5 * In + i) * xv;
    a6 += load4(r + 6 * In + i) * xv;
    a7 += load4(r + 7 * In + i) * xv;
  }
  s[0] = hsum4(a0, a1, a2, a3);
  s[1] = hsum4(a4, a5, a6, a7);
}

// y = act(W x + b).
template <std::size_t In, std::size_t Out, bool Relu>
void dense_simd(const float* __restrict w, const float* __restrict b, const float* __restrict x, float* __restrict y) {
  if constexpr (Out % 8 == 0) {
    for (std::size_t j = 0; j < Out; j += 8) {
      v4f s[2];
      rows8<In>(w + j * In, x, s);
      for (std::size_t k = 0; k < 2; ++k) {
        const v4f v = s[k] + load4(b + j + 4 * k);
        store4(y + j + 4 * k, Relu ? relu4(v) : v);
      }
    }
  } else {
    for (std::size_t j = 0; j < Out; ++j) {
      v4f a = {};
      for (std::size_t i = 0; i < In; i += 4) a += load4(w + j * In + i) * load4(x + i);
      const float v = hsum(a) + b[j];
      y[j] = Relu ? (v > 0.0f ? v : (v == v ? 0.0f : v)) : v;
    }
  }
}

// z = (Wx x + Wh h) + b, one pass over the gate rows; `first`: h is zero.
template <std::size_t D, std::size_t U, std::size_t G>
void gates_simd(const float* __restrict wx, const float* __restrict wh, const float* __restrict b,
                const float* __restrict x, const float* __restrict h, bool first, float* __restrict z) {
  static_assert(G % 8 == 0);
  for (std::size_t j = 0; j < G; j += 8) {
    v4f s[2];
    rows8<D>(wx + j * D, x, s);
    if (!first) {
      v4f t[2];
      rows8<U>(wh + j * U, h, t);
      s[0] += t[0];
      s[1] += t[1];
    }
    store4(z + j, s[0] + load4(b + j));
    store4(z + j + 4, s[1] + load4(b + j + 4));
  }
}
#endif

}  // namespace f32k

struct F32 {
  using value = float;
  using weight = float;
  static constexpr NumberType kType = NumberType::kF32;
  struct DenseQ {
    void set(const QFormats&, arch::Tensor, arch::Tensor, ActPoint, ActPoint) {}
  };
  struct LstmQ {
    void set(const QFormats&) {}
  };

  static void input(const Observation& o, value* x, const LstmQ&) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = o[i];
  }
  static void input(const Observation& o, value* x, const DenseQ&) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = o[i];
  }

  template <std::size_t In, std::size_t Out, bool Relu>
  static void dense(const weight* w, const weight* b, const DenseQ&, const value* x, value* y) {
#if ARCPILOT_NN_SIMD
    f32k::dense_simd<In, Out, Relu>(w, b, x, y);
#else
    f32k::matvec_scalar<In, Out, false>(w, x, y);
    for (std::size_t j = 0; j < Out; ++j) {
      const float v = y[j] + b[j];
      y[j] = Relu ? (v > 0.0f ? v : (v == v ? 0.0f : v)) : v;  // ReLU; NaN propagates
    }
#endif
  }

  // z = Wx x + Wh h + b; `first` = h is zero (skip Wh).
  static void gates(const weight* wx, const weight* wh, const weight* b, const LstmQ&, const value* x,
                    const value* h, bool first, value* z) {
#if ARCPILOT_NN_SIMD
    f32k::gates_simd<arch::kObsDim, kU, kGateRows>(wx, wh, b, x, h, first, z);
#else
    f32k::matvec_scalar<arch::kObsDim, kGateRows, false>(wx, x, z);
    if (!first) f32k::matvec_scalar<kU, kGateRows, true>(wh, h, z);
    for (std::size_t j = 0; j < kGateRows; ++j) z[j] += b[j];
#endif
  }

  // In place: z (gate pre-activations) -> gate values; then c and h updated.
  static void cell(value* z, value* c, value* h, bool first, const LstmQ&) {
    // sigmoid(x) = 0.5 + 0.5 tanh(x / 2)
    act::tanh_affine(z, z, 2 * kU, 0.5f, 0.5f, 0.5f);
    act::tanh_affine(z + 2 * kU, z + 2 * kU, kU, 1.0f, 1.0f, 0.0f);
    act::tanh_affine(z + 3 * kU, z + 3 * kU, kU, 0.5f, 0.5f, 0.5f);
    for (std::size_t j = 0; j < kU; ++j) {
      const float fc = first ? 0.0f : z[kU + j] * c[j];
      c[j] = fc + z[j] * z[2 * kU + j];
    }
    float tc[kU];
    act::tanh_affine(c, tc, kU, 1.0f, 1.0f, 0.0f);
    for (std::size_t j = 0; j < kU; ++j) h[j] = z[3 * kU + j] * tc[j];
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
  struct LstmQ {
    int in = 0, hidden = 0, pre = 0, cell = 0;
    int sum = 0, x_mul_log2 = 0, h_mul_log2 = 0, b_mul_log2 = 0;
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

  static void input(const Observation& o, value* x, const LstmQ& q) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = fx::from_float(o[i], q.in);
  }
  static void input(const Observation& o, value* x, const DenseQ& q) {
    for (std::size_t i = 0; i < arch::kObsDim; ++i) x[i] = fx::from_float(o[i], q.in);
  }

  template <std::size_t In, std::size_t Out, bool Relu>
  static void dense(const weight* w, const weight* b, const DenseQ& q, const value* x, value* y) {
    std::int64_t acc[Out];
    fx::matvec_exact<In, Out>(w, x, acc);
    fx::requantize_sums<Out, Relu>(acc, q.sum_mul_log2, nullptr, 0, b, q.bias_mul_log2, q.sum, q.out, y);
  }

  static void gates(const weight* wx, const weight* wh, const weight* b, const LstmQ& q, const value* x,
                    const value* h, bool first, value* z) {
    std::int64_t sx[kGateRows];
    std::int64_t sh[kGateRows];
    fx::matvec_exact<arch::kObsDim, kGateRows>(wx, x, sx);
    if (!first) fx::matvec_exact<kU, kGateRows>(wh, h, sh);
    fx::requantize_sums<kGateRows, false>(sx, q.x_mul_log2, first ? nullptr : sh, q.h_mul_log2, b, q.b_mul_log2,
                                          q.sum, q.pre, z);
  }

  static void cell(value* z, value* c, value* h, bool first, const LstmQ& q) {
    act::activate_q15<2 * kU, true>(z, z, q.pre);
    act::activate_q15<kU, false>(z + 2 * kU, z + 2 * kU, q.pre);
    act::activate_q15<kU, true>(z + 3 * kU, z + 3 * kU, q.pre);
#if defined(__SSE2__)
    cell_update_sse2(z, c, h, first, q);
#else
    // f*c has fraction 15 + cell, i*g has 30: align f*c up to 30 (cell <= 15).
    const std::int64_t mc = std::int64_t{1} << (15 - q.cell);
    for (std::size_t j = 0; j < kU; ++j) {
      const std::int64_t fc = first ? 0 : std::int64_t{z[kU + j]} * c[j] * mc;
      c[j] = fx::requantize(fc + std::int64_t{z[j]} * z[2 * kU + j], 30, q.cell);
    }
    std::int16_t tc[kU];
    act::activate_q15<kU, false>(c, tc, q.cell);
    for (std::size_t j = 0; j < kU; ++j) {
      const std::int64_t oh = std::int64_t{z[3 * kU + j]} * tc[j];
      h[j] = fx::requantize(oh, 30, q.hidden);
    }
#endif
  }

#if defined(__SSE2__)
  // The same integers as the portable loops, four units at a time in int32.
  // With k = 15 - cell, c = sat16(floor((f*c * 2^k + i*g + 2^(14+k)) / 2^(15+k)))
  // = sat16(floor((f*c + floor(i*g / 2^k) + 2^14) / 2^15)) (nested floors; the
  // dropped terms are multiples of 2^k). The gates bound the terms: i, f, o are
  // sigmoids in [1, 32767], g and tanh(c) in [-32767, 32767], c any int16, so
  // |f*c| <= 32767 * 32768, |i*g| <= 32767^2 and the sum plus 2^14 stays below
  // 2^31; |o * tanh(c)| + 2^(29 - hidden) < 2^30 + 2^29. PACKSSDW is sat16.
  static void cell_update_sse2(const value* z, value* c, value* h, bool first, const LstmQ& q) {
    typedef std::int16_t v8hi __attribute__((vector_size(16)));
    typedef std::int32_t v4si __attribute__((vector_size(16)));
    typedef std::int64_t v2di __attribute__((vector_size(16)));
    static_assert(kU % 4 == 0);
    const auto load4 = [](const value* p) {
      std::int64_t t;
      __builtin_memcpy(&t, p, sizeof t);
      return reinterpret_cast<v8hi>(v2di{t, 0});
    };
    const auto store4 = [](value* p, v4si v) {
      const std::int64_t t = reinterpret_cast<v2di>(__builtin_ia32_packssdw128(v, v))[0];
      __builtin_memcpy(p, &t, sizeof t);
    };
    // a[k] * b[k] as int32 for the four low lanes: PMADDWD of (a, 0) and (b, 0) pairs.
    const auto mul4 = [](v8hi a, v8hi b) {
      const v8hi ilv = {0, 8, 1, 9, 2, 10, 3, 11};
      return __builtin_ia32_pmaddwd128(__builtin_shuffle(a, v8hi{}, ilv), __builtin_shuffle(b, v8hi{}, ilv));
    };
    const int k = 15 - q.cell;
    for (std::size_t j = 0; j < kU; j += 4) {
      const v4si fc = first ? v4si{} : mul4(load4(z + kU + j), load4(c + j));
      const v4si ig = mul4(load4(z + j), load4(z + 2 * kU + j));
      store4(c + j, (fc + (ig >> k) + (1 << 14)) >> 15);
    }
    alignas(16) value tc[kU];
    act::activate_q15<kU, false>(c, tc, q.cell);
    const int r = 30 - q.hidden;
    const std::int32_t half = std::int32_t{1} << (r - 1);
    for (std::size_t j = 0; j < kU; j += 4) store4(h + j, (mul4(load4(z + 3 * kU + j), load4(tc + j)) + half) >> r);
  }
#endif


  static float output(value pre, const DenseQ& q) { return fx::to_float(act::tanh_q15(pre, q.out), 15); }
};

// ---------------------------------------------------------------- layers
template <class NT, std::size_t In, std::size_t Out, bool Relu>
struct Dense {
  const typename NT::weight* w = nullptr;  // [Out][In]
  const typename NT::weight* b = nullptr;  // [Out]
  typename NT::DenseQ q{};
  void forward(const typename NT::value* x, typename NT::value* y) const { NT::template dense<In, Out, Relu>(w, b, q, x, y); }
};

template <class NT>
struct Lstm {
  const typename NT::weight* wx = nullptr;  // [80][12]
  const typename NT::weight* wh = nullptr;  // [80][20]
  const typename NT::weight* b = nullptr;   // [80]
  typename NT::LstmQ q{};
  // One step: (x_t, h, c) -> (h, c); z is scratch of kGateRows values.
  void forward(const typename NT::value* x, typename NT::value* h, typename NT::value* c, bool first,
               typename NT::value* z, ActRange* rec = nullptr) const {
    NT::gates(wx, wh, b, q, x, h, first, z);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) rec->note(ActPoint::kGatePre, z, kGateRows);
    }
    NT::cell(z, c, h, first, q);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) {
        rec->note(ActPoint::kInput, x, arch::kObsDim);
        rec->note(ActPoint::kCell, c, kU);
        rec->note(ActPoint::kHidden, h, kU);
      }
    }
  }
};

template <class NT>
struct Scratch {
  using V = typename NT::value;
  alignas(16) V x[arch::kObsDim];
  alignas(16) V z[kGateRows];
  alignas(16) V c[kU];
  alignas(16) V h[kU];
  alignas(16) V y1[kH];
  alignas(16) V y2[kH];
  V out[1];
};

template <class NT>
class PolicyNet {
 public:
  using W = typename NT::weight;
  static constexpr std::size_t kTensorAlign = 16;

  // Points the layers at the tensors of a blob that parse_blob accepted (with
  // info.number_type == NT::kType); `blob` must outlive the net. The kernels
  // read the tensors as 16-byte aligned typed arrays in place: parse_blob
  // rejects a tensor whose address is not a multiple of 16, and bind checks it
  // again (false, net unchanged) rather than trust its caller.
  bool bind(const BlobInfo& info, std::span<const std::uint8_t> blob) {
    for (std::size_t k = 0; k < arch::kTensorCount; ++k) {
      const TensorRef& r = info.tensors[k];
      if (r.count == 0) continue;
      if (r.offset > blob.size() || (blob.size() - r.offset) / sizeof(W) < r.count) return false;
      if (reinterpret_cast<std::uintptr_t>(blob.data() + r.offset) % kTensorAlign != 0) return false;
    }
    algorithm_ = info.algorithm;
    const auto t = [&](arch::Tensor k) {
      const void* p = blob.data() + info.tensors[static_cast<std::size_t>(k)].offset;
      return static_cast<const W*>(__builtin_assume_aligned(p, kTensorAlign));
    };
    lstm_.wx = t(arch::Tensor::kLstmWx);
    lstm_.wh = t(arch::Tensor::kLstmWh);
    lstm_.b = t(arch::Tensor::kLstmB);
    lstm_.q.set(info.q);
    const bool arc = algorithm_ == arch::Algorithm::kArc;
    d1_arc_.w = d1_ddpg_.w = t(arch::Tensor::kDense1W);
    d1_arc_.b = d1_ddpg_.b = t(arch::Tensor::kDense1B);
    d1_arc_.q.set(info.q, arch::Tensor::kDense1W, arch::Tensor::kDense1B, arc ? ActPoint::kHidden : ActPoint::kInput,
                  ActPoint::kDense1);
    d1_ddpg_.q = d1_arc_.q;
    d2_.w = t(arch::Tensor::kDense2W);
    d2_.b = t(arch::Tensor::kDense2B);
    d2_.q.set(info.q, arch::Tensor::kDense2W, arch::Tensor::kDense2B, ActPoint::kDense1, ActPoint::kDense2);
    d3_.w = t(arch::Tensor::kDense3W);
    d3_.b = t(arch::Tensor::kDense3B);
    d3_.q.set(info.q, arch::Tensor::kDense3W, arch::Tensor::kDense3B, ActPoint::kDense2, ActPoint::kOutPre);
    return true;
  }

  // a_n in [-1, 1]; `rec` (float path only) records activation ranges.
  float forward(const ObsWindow& window, Scratch<NT>& s, ActRange* rec = nullptr) const {
    const typename NT::value* head_in = s.h;
    if (algorithm_ == arch::Algorithm::kArc) {
      for (std::size_t t = 0; t < arch::kWindow; ++t) {
        NT::input(window[t], s.x, lstm_.q);
        lstm_.forward(s.x, s.h, s.c, t == 0, s.z, rec);
      }
      d1_arc_.forward(s.h, s.y1);
    } else {
      NT::input(window[arch::kWindow - 1], s.x, d1_ddpg_.q);
      head_in = s.x;
      d1_ddpg_.forward(head_in, s.y1);
      if constexpr (NT::kType == NumberType::kF32) {
        if (rec != nullptr) rec->note(ActPoint::kInput, s.x, arch::kObsDim);
      }
    }
    d2_.forward(s.y1, s.y2);
    d3_.forward(s.y2, s.out);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) {
        rec->note(ActPoint::kDense1, s.y1, kH);
        rec->note(ActPoint::kDense2, s.y2, kH);
        rec->note(ActPoint::kOutPre, s.out, 1);
      }
    }
    return NT::output(s.out[0], d3_.q);
  }

 private:
  arch::Algorithm algorithm_ = arch::Algorithm::kArc;
  Lstm<NT> lstm_{};
  Dense<NT, kU, kH, true> d1_arc_{};
  Dense<NT, arch::kObsDim, kH, true> d1_ddpg_{};
  Dense<NT, kH, kH, true> d2_{};
  Dense<NT, kH, 1, false> d3_{};
};

}  // namespace nn
}  // namespace arcpilot::fw
