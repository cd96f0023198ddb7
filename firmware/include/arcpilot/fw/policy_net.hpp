// The policy network, templated on the number type (RTNeural-like): layers with
// compile-time sizes, each with one forward(), over a number type
// (number_types.hpp: F32 or Fixed) that supplies the arithmetic. The topology
// (SPEC §3) is written once:
//   ARC:  LSTM 12->20 over the window from zero state, h -> Dense 20->200 ReLU
//         -> Dense 200->200 ReLU -> Dense 200->1 tanh
//   DDPG: newest observation -> Dense 12->200 ReLU -> 200->200 ReLU -> 200->1 tanh
// Gates i, f, c, o (Keras): c = f*c + i*tanh(z_c), h = o*tanh(c).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/number_types.hpp"

namespace arcpilot::fw {
namespace nn {

inline constexpr std::size_t kGateRows = kGateRowsOf<arch::kLstmUnits>;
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

// ---------------------------------------------------------------- layers
template <class NT, std::size_t In, std::size_t Out, bool Relu>
struct Dense {
  const typename NT::weight* w = nullptr;  // [Out][In]
  const typename NT::weight* b = nullptr;  // [Out]
  typename NT::DenseQ q{};
  void forward(const typename NT::value* x, typename NT::value* y) const {
    NT::template dense<In, Out, Relu>(w, b, q, x, y);
  }
};

// An LSTM of In inputs and Units units, run one step at a time.
template <class NT, std::size_t In, std::size_t Units>
struct Lstm {
  static constexpr std::size_t kRows = kGateRowsOf<Units>;
  const typename NT::weight* wx = nullptr;  // [kRows][In]
  const typename NT::weight* wh = nullptr;  // [kRows][Units]
  const typename NT::weight* b = nullptr;   // [kRows]
  typename NT::template LstmQ<In, Units> q{};
  // One step: (x_t, h, c) -> (h, c); z is scratch of kRows values.
  void forward(const typename NT::value* x, typename NT::value* h, typename NT::value* c, bool first,
               typename NT::value* z, ActRange* rec = nullptr) const {
    NT::gates(wx, wh, b, q, x, h, first, z);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) rec->note(ActPoint::kGatePre, z, kRows);
    }
    NT::cell(z, c, h, first, q);
    if constexpr (NT::kType == NumberType::kF32) {
      if (rec != nullptr) {
        rec->note(ActPoint::kInput, x, In);
        rec->note(ActPoint::kCell, c, Units);
        rec->note(ActPoint::kHidden, h, Units);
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
    if (arc) lstm_.q.bind(lstm_.wx, lstm_.wh);  // DDPG blobs have no LSTM tensors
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
    if (algorithm_ == arch::Algorithm::kArc) {
      for (std::size_t t = 0; t < arch::kWindow; ++t) {
        NT::input(window[t], s.x, lstm_.q);
        lstm_.forward(s.x, s.h, s.c, t == 0, s.z, rec);
      }
      d1_arc_.forward(s.h, s.y1);
    } else {
      NT::input(window[arch::kWindow - 1], s.x, d1_ddpg_.q);
      d1_ddpg_.forward(s.x, s.y1);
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
  Lstm<NT, arch::kObsDim, arch::kLstmUnits> lstm_{};
  Dense<NT, kU, kH, true> d1_arc_{};
  Dense<NT, arch::kObsDim, kH, true> d1_ddpg_{};
  Dense<NT, kH, kH, true> d2_{};
  Dense<NT, kH, 1, false> d3_{};
};

}  // namespace nn
}  // namespace arcpilot::fw
