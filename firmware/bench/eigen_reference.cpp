// Owning, column-major (Eigen's default) fixed-size matrices: the way one would
// write the network with Eigen without tuning it.
#define EIGEN_STACK_ALLOCATION_LIMIT 0  // the 200x200 matrix lives on the heap, in the object
#include "eigen_reference.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

namespace arcpilot::bench {
namespace {

constexpr int D = static_cast<int>(arch::kObsDim);
constexpr int U = static_cast<int>(arch::kLstmUnits);
constexpr int G = static_cast<int>(arch::kLstmGates * arch::kLstmUnits);
constexpr int H = static_cast<int>(arch::kHidden);

template <int R, int C>
using Mat = Eigen::Matrix<float, R, C>;
template <int R>
using Vec = Eigen::Matrix<float, R, 1>;

template <int R, int C>
void load(std::span<const std::uint8_t> blob, const fw::TensorRef& t, Mat<R, C>& m) {
  // Blob tensors are row-major [rows][cols], little-endian like the host.
  Eigen::Matrix<float, R, C, (C == 1 ? Eigen::ColMajor : Eigen::RowMajor)> rm;
  std::memcpy(rm.data(), blob.data() + t.offset, sizeof(float) * R * C);
  m = rm;
}

template <int N>
Vec<N> sigmoid(const Vec<N>& z) {
  return (1.0f + (-z.array()).exp()).inverse().matrix();
}

class EigenArc final : public EigenReference {
 public:
  explicit EigenArc(std::span<const std::uint8_t> blob, const fw::BlobInfo& info) {
    using T = arch::Tensor;
    const auto ref = [&](T t) { return info.tensors[static_cast<std::size_t>(t)]; };
    load(blob, ref(T::kLstmWx), wx_);
    load(blob, ref(T::kLstmWh), wh_);
    load(blob, ref(T::kLstmB), b_);
    load(blob, ref(T::kDense1W), w1_);
    load(blob, ref(T::kDense1B), b1_);
    load(blob, ref(T::kDense2W), w2_);
    load(blob, ref(T::kDense2B), b2_);
    load(blob, ref(T::kDense3W), w3_);
    load(blob, ref(T::kDense3B), b3_);
  }

  float act(const fw::ObsWindow& window) const override {
    Vec<U> h = Vec<U>::Zero();
    Vec<U> c = Vec<U>::Zero();
    for (const auto& o : window) {
      const Vec<G> z = wx_ * Eigen::Map<const Vec<D>>(o.data()) + wh_ * h + b_;
      const Vec<U> i = sigmoid<U>(z.template segment<U>(0));
      const Vec<U> f = sigmoid<U>(z.template segment<U>(U));
      const Vec<U> g = z.template segment<U>(2 * U).array().tanh().matrix();
      const Vec<U> og = sigmoid<U>(z.template segment<U>(3 * U));
      c = f.cwiseProduct(c) + i.cwiseProduct(g);
      h = og.cwiseProduct(c.array().tanh().matrix());
    }
    const Vec<H> y1 = (w1_ * h + b1_).cwiseMax(0.0f);
    const Vec<H> y2 = (w2_ * y1 + b2_).cwiseMax(0.0f);
    return std::tanh((w3_ * y2 + b3_)(0));
  }

 private:
  Mat<G, D> wx_;
  Mat<G, U> wh_;
  Vec<G> b_;
  Mat<H, U> w1_;
  Vec<H> b1_;
  Mat<H, H> w2_;
  Vec<H> b2_;
  Mat<1, H> w3_;
  Vec<1> b3_;
};

}  // namespace

std::unique_ptr<EigenReference> EigenReference::from_blob(std::span<const std::uint8_t> blob) {
  fw::BlobInfo info;
  if (fw::parse_blob(blob, info) != fw::BlobError::kOk) return nullptr;
  if (info.number_type != fw::NumberType::kF32 || info.algorithm != arch::Algorithm::kArc) return nullptr;
  return std::make_unique<EigenArc>(blob, info);
}

}  // namespace arcpilot::bench
