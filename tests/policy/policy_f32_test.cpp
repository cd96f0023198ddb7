// Float32 inference against the double-precision reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#include "arcpilot/fw/policy.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/rng.hpp"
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

// Loading a second blob replaces everything the first left behind (the host
// keeps a copy of the LSTM rows' straddling weights): the reloaded Policy acts
// exactly as a fresh one, for ARC after ARC and after DDPG.
TEST(PolicyF32, ReloadActsAsAFreshLoad) {
  const auto windows = tools::random_windows(31, 64);
  const tools::AlignedBlob a(tools::make_random_blob(41, fw::NumberType::kF32, arch::Algorithm::kArc));
  const tools::AlignedBlob b(tools::make_random_blob(42, fw::NumberType::kF32, arch::Algorithm::kArc));
  const tools::AlignedBlob d(tools::make_random_blob(43, fw::NumberType::kF32, arch::Algorithm::kDdpg));
  auto reused = std::make_unique<fw::Policy>();
  auto fresh = std::make_unique<fw::Policy>();
  ASSERT_EQ(fresh->load(b.bytes()), fw::BlobError::kOk);
  for (const auto* first : {&a, &d}) {
    ASSERT_EQ(reused->load(first->bytes()), fw::BlobError::kOk);
    (void)reused->act(windows[0]);
    ASSERT_EQ(reused->load(b.bytes()), fw::BlobError::kOk);
    for (const auto& w : windows) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(reused->act(w)), std::bit_cast<std::uint32_t>(fresh->act(w)));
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
