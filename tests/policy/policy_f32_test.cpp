// Float32 inference against the double-precision reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "arcpilot/fw/policy.hpp"
#include "arcpilot/world/rng.hpp"
#include "reference_net.hpp"

namespace {

using namespace arcpilot;

void check_against_reference(arch::Algorithm algo) {
  double worst = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto t = tools::random_tensors(algo, seed);
    const auto blob = tools::make_f32_blob(algo, t, fw::FlightParams{}, {seed, 0, ""});
    fw::Policy p;
    ASSERT_EQ(p.load(blob), fw::BlobError::kOk);
    for (const auto& w : tools::random_windows(100 + seed, 2000)) {
      const double ref = reftest::reference_act(algo, t, w);
      const float a = p.act(w);
      ASSERT_TRUE(std::isfinite(a));
      ASSERT_LE(std::fabs(a), 1.0f);
      worst = std::max(worst, std::fabs(double{a} - ref));
      ASSERT_LE(std::fabs(double{a} - ref), 1e-5);
    }
  }
  std::printf("f32 vs double reference (%s): max |da_n| = %.3g over 10000 windows\n",
              algo == arch::Algorithm::kArc ? "ARC" : "DDPG", worst);
  ::testing::Test::RecordProperty("max_abs_diff_f32_vs_double", std::to_string(worst));
}

TEST(PolicyF32, MatchesDoubleReferenceArc) { check_against_reference(arch::Algorithm::kArc); }
TEST(PolicyF32, MatchesDoubleReferenceDdpg) { check_against_reference(arch::Algorithm::kDdpg); }

TEST(PolicyF32, OutputsSpanTheActionRange) {
  // Guards against a degenerate net passing the comparison trivially.
  const auto blob = tools::make_random_blob(3, fw::NumberType::kF32, arch::Algorithm::kArc);
  fw::Policy p;
  ASSERT_EQ(p.load(blob), fw::BlobError::kOk);
  float lo = 1, hi = -1;
  for (const auto& w : tools::random_windows(9, 2000)) {
    const float a = p.act(w);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  EXPECT_GT(hi - lo, 0.05f);
}

TEST(PolicyF32, UnloadedReturnsNaN) {
  fw::Policy p;
  EXPECT_FALSE(p.loaded());
  EXPECT_TRUE(std::isnan(p.act(fw::ObsWindow{})));
}

TEST(PolicyF32, NonFiniteWeightsPropagate) {
  for (const auto algo : {arch::Algorithm::kArc, arch::Algorithm::kDdpg}) {
    auto t = tools::random_tensors(algo, 4);
    t[static_cast<std::size_t>(arch::Tensor::kDense3B)][0] = std::numeric_limits<float>::quiet_NaN();
    const auto blob = tools::make_f32_blob(algo, t, fw::FlightParams{}, {});
    fw::Policy p;
    ASSERT_EQ(p.load(blob), fw::BlobError::kOk);
    EXPECT_TRUE(std::isnan(p.act(tools::random_windows(1, 1)[0])));
    if (algo == arch::Algorithm::kArc) {
      auto t2 = tools::random_tensors(algo, 4);
      t2[static_cast<std::size_t>(arch::Tensor::kLstmB)][3] = std::numeric_limits<float>::quiet_NaN();
      const auto b2 = tools::make_f32_blob(algo, t2, fw::FlightParams{}, {});
      ASSERT_EQ(p.load(b2), fw::BlobError::kOk);
      EXPECT_TRUE(std::isnan(p.act(tools::random_windows(1, 1)[0])));
    }
  }
}

// The vector kernels promise the scalar kernels' sums bit for bit (same terms
// per lane, same reduction order), so Cortex-M4 and the host agree exactly.
// Random floats at a 16-byte aligned address, as the kernels require.
class Floats {
 public:
  Floats(std::uint64_t seed, std::size_t n, double lo, double hi) : buf_(n + 4) {
    void* p = buf_.data();
    std::size_t space = buf_.size() * sizeof(float);
    p_ = static_cast<float*>(std::align(16, n * sizeof(float), p, space));
    world::Rng rng(seed);
    for (std::size_t i = 0; i < n; ++i) p_[i] = static_cast<float>(rng.uniform(lo, hi));
  }
  float* data() { return p_; }
  float& operator[](std::size_t i) { return p_[i]; }

 private:
  std::vector<float> buf_;
  float* p_;
};

template <std::size_t In, std::size_t Out, bool Relu>
void dense_matches_scalar(std::uint64_t seed) {
  Floats w(seed, In * Out, -1, 1), b(seed + 1, Out, -2, 2), x(seed + 2, In, -3, 3), got(0, Out, 0, 0);
  b[0] = std::numeric_limits<float>::quiet_NaN();  // NaN survives ReLU
  if (Out > 1) b[1] = -1e30f;                      // clamped to +0
  std::vector<float> want(Out);
  fw::nn::f32k::matvec_scalar<In, Out, false>(w.data(), x.data(), want.data());
  for (std::size_t j = 0; j < Out; ++j) {
    const float v = want[j] + b[j];
    want[j] = Relu ? (v > 0.0f ? v : (v == v ? 0.0f : v)) : v;
  }
  fw::nn::F32::dense<In, Out, Relu>(w.data(), b.data(), {}, x.data(), got.data());
  for (std::size_t j = 0; j < Out; ++j) {
    ASSERT_EQ(std::bit_cast<std::uint32_t>(got[j]), std::bit_cast<std::uint32_t>(want[j])) << In << "x" << Out << " row " << j;
  }
}

TEST(PolicyF32, DenseKernelIsBitExactWithScalarLoops) {
  dense_matches_scalar<200, 200, true>(11);
  dense_matches_scalar<20, 200, true>(12);
  dense_matches_scalar<12, 200, true>(13);
  dense_matches_scalar<200, 1, false>(14);
}

TEST(PolicyF32, GateKernelIsBitExactWithScalarLoops) {
  constexpr std::size_t D = arch::kObsDim, U = arch::kLstmUnits, G = fw::nn::kGateRows;
  Floats wx(21, G * D, -1, 1), wh(22, G * U, -1, 1), b(23, G, -1, 1), x(24, D, 0, 1), h(25, U, -1, 1);
  for (const bool first : {true, false}) {
    std::vector<float> want(G);
    Floats got(0, G, 0, 0);
    fw::nn::f32k::matvec_scalar<D, G, false>(wx.data(), x.data(), want.data());
    if (!first) fw::nn::f32k::matvec_scalar<U, G, true>(wh.data(), h.data(), want.data());
    for (std::size_t j = 0; j < G; ++j) want[j] += b[j];
    fw::nn::F32::gates(wx.data(), wh.data(), b.data(), {}, x.data(), h.data(), first, got.data());
    for (std::size_t j = 0; j < G; ++j) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(got[j]), std::bit_cast<std::uint32_t>(want[j])) << first << " row " << j;
    }
  }
}

TEST(PolicyF32, BindRefusesMisalignedOrShortTensors) {
  const auto blob = tools::make_random_blob(6, fw::NumberType::kF32, arch::Algorithm::kArc);
  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(blob, info), fw::BlobError::kOk);
  fw::nn::PolicyNet<fw::nn::F32> net;
  EXPECT_TRUE(net.bind(info, blob));
  std::vector<std::uint8_t> shifted(4, 0);  // the blob at base address 4 mod 16
  shifted.insert(shifted.end(), blob.begin(), blob.end());
  EXPECT_FALSE(net.bind(info, std::span<const std::uint8_t>(shifted).subspan(4, blob.size())));
  const std::size_t last = info.tensors[static_cast<std::size_t>(arch::Tensor::kDense3B)].offset;
  EXPECT_FALSE(net.bind(info, std::span<const std::uint8_t>(blob).first(last + 2)));  // half a float
  fw::Policy p;
  EXPECT_EQ(p.load(std::span<const std::uint8_t>(shifted).subspan(4, blob.size())), fw::BlobError::kTensorMisaligned);
  EXPECT_FALSE(p.loaded());
}

}  // namespace
