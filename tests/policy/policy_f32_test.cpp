// Float32 inference against the double-precision reference.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arcpilot/fw/policy.hpp"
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

TEST(PolicyF32, SimdAndScalarKernelsAgree) {
  const auto t = tools::random_tensors(arch::Algorithm::kArc, 5);
  const auto& w = t[static_cast<std::size_t>(arch::Tensor::kDense2W)];
  std::vector<float> x(200), y1(200), y2(200);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(i % 17) / 17.0f;
  fw::nn::f32k::matvec_scalar<200, 200, false>(w.data(), x.data(), y1.data());
  fw::nn::f32k::matvec<200, 200, false>(w.data(), x.data(), y2.data());
  for (std::size_t j = 0; j < 200; ++j) EXPECT_NEAR(y1[j], y2[j], 1e-5f) << j;
}

}  // namespace
