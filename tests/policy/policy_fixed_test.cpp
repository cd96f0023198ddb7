// Fixed point against float32, and the exactness of the integer kernels.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <vector>

#include "arcpilot/fw/activation_tables.hpp"
#include "arcpilot/fw/fixed_point.hpp"
#include "arcpilot/fw/kernels/backend.hpp"
#include "arcpilot/fw/policy.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/rng.hpp"

namespace {

using namespace arcpilot;

void fixed_vs_f32(arch::Algorithm algo, std::uint64_t seed) {
  const auto f32 = tools::make_random_blob(seed, fw::NumberType::kF32, algo);
  const auto q = tools::quantize_blob(f32, {});
  ASSERT_EQ(q.error, fw::BlobError::kOk);
  fw::Policy pf, pq;
  ASSERT_EQ(pf.load(f32), fw::BlobError::kOk);
  ASSERT_EQ(pq.load(q.blob), fw::BlobError::kOk);
  ASSERT_EQ(pq.info().number_type, fw::NumberType::kFixed);
  double worst = 0, sum = 0;
  constexpr std::size_t kWindows = 100000;
  tools::Rng rng(seed * 1000 + 17);  // independent of the calibration windows
  fw::ObsWindow w;
  for (std::size_t n = 0; n < kWindows; ++n) {
    for (auto& o : w) {
      for (auto& v : o) v = static_cast<float>(rng.uniform());
    }
    const double d = std::fabs(double{pq.act(w)} - double{pf.act(w)});
    worst = std::max(worst, d);
    sum += d;
  }
  const char* name = algo == arch::Algorithm::kArc ? "ARC" : "DDPG";
  std::printf("fixed vs f32 (%s, seed %llu): max |da_n| = %.3g, mean %.3g over %zu random windows\n", name,
              static_cast<unsigned long long>(seed), worst, sum / kWindows, kWindows);
  ::testing::Test::RecordProperty(std::string("max_abs_diff_fixed_vs_f32_") + name, std::to_string(worst));
  EXPECT_LE(worst, 2e-3);
}

TEST(PolicyFixed, MatchesF32OnRandomWindowsArc) { fixed_vs_f32(arch::Algorithm::kArc, 21); }
TEST(PolicyFixed, MatchesF32OnRandomWindowsDdpg) { fixed_vs_f32(arch::Algorithm::kDdpg, 22); }

TEST(PolicyFixed, SuppliedCalibrationWindowsAreUsed) {
  const auto f32 = tools::make_random_blob(5, fw::NumberType::kF32, arch::Algorithm::kArc);
  tools::QuantizeOptions none;
  none.random_windows = 0;
  const auto empty = tools::quantize_blob(f32, {}, none);
  ASSERT_EQ(empty.error, fw::BlobError::kOk);
  EXPECT_EQ(empty.ranges.max_abs[static_cast<std::size_t>(fw::ActPoint::kDense2)], 0.0f);
  const auto win = tools::random_windows(3, 10);
  const auto some = tools::quantize_blob(f32, win, none);
  EXPECT_GT(some.ranges.max_abs[static_cast<std::size_t>(fw::ActPoint::kDense2)], 0.0f);
}

TEST(PolicyFixed, QuantizeRejectsBadInput) {
  const auto f32 = tools::make_random_blob(5, fw::NumberType::kF32, arch::Algorithm::kArc);
  auto bad = f32;
  bad[100] ^= 1;
  EXPECT_EQ(tools::quantize_blob(bad, {}).error, fw::BlobError::kBadCrc);
  const auto fixed = tools::make_random_blob(5, fw::NumberType::kFixed, arch::Algorithm::kArc);
  EXPECT_EQ(tools::quantize_blob(fixed, {}).error, fw::BlobError::kBadNumberType);
}

TEST(PolicyFixed, FracBitsFitInt16) {
  EXPECT_EQ(tools::frac_bits_for(0.0), 15);
  EXPECT_EQ(tools::frac_bits_for(1.0), 14);
  EXPECT_EQ(tools::frac_bits_for(0.999), 15);
  EXPECT_EQ(tools::frac_bits_for(7.9), 12);
  EXPECT_EQ(tools::frac_bits_for(1e6), 0);
}

// The worst case the int32 lanes see: |sum| = In * 2^30 for W = x = -32768.
TEST(FixedPoint, MatvecExtremeSumNeedsMoreThanInt32) {
  constexpr std::size_t kIn = 200;
  std::vector<std::int16_t> w(kIn, -32768), x(kIn, -32768);
  std::int64_t y = 0;
  fw::kernels::selected::matvec_exact<kIn, 1>(w.data(), x.data(), &y);
  EXPECT_EQ(y, std::int64_t{200} << 30);
}

// The LSTM cell update against the int64 formula it implements, at random and
// extreme gate pre-activations and cell states, over Q formats.
TEST(FixedPoint, LstmCellMatchesTheInt64Formula) {
  constexpr std::size_t kU = arch::kLstmUnits;
  tools::Rng rng(41);
  const auto r16 = [&] { return static_cast<std::int16_t>(rng.uniform_int(-32768, 32767)); };
  for (int pass = 0; pass < 3000; ++pass) {
    fw::nn::Fixed::LstmQ<arch::kObsDim, kU> q;
    q.pre = static_cast<int>(rng.uniform_int(0, 15));
    q.cell = static_cast<int>(rng.uniform_int(0, 15));
    q.hidden = static_cast<int>(rng.uniform_int(0, 15));
    const bool first = pass % 5 == 0;
    alignas(16) std::int16_t z[fw::nn::kGateRows], c[kU], h[kU], c_want[kU], h_want[kU];
    for (auto& v : z)
      v = pass % 7 == 1 ? static_cast<std::int16_t>(rng.uniform_int(0, 1) != 0 ? 32767 : -32768) : r16();
    for (auto& v : c) v = pass % 7 == 2 ? std::int16_t{-32768} : r16();
    for (std::size_t j = 0; j < kU; ++j) {
      const std::int64_t i = fw::act::sigmoid_q15(z[j], q.pre), f = fw::act::sigmoid_q15(z[kU + j], q.pre);
      const std::int64_t g = fw::act::tanh_q15(z[2 * kU + j], q.pre), o = fw::act::sigmoid_q15(z[3 * kU + j], q.pre);
      const std::int64_t fc = first ? 0 : f * c[j] * (std::int64_t{1} << (15 - q.cell));
      c_want[j] = fw::fx::requantize(fc + i * g, 30, q.cell);
      h_want[j] = fw::fx::requantize(o * fw::act::tanh_q15(c_want[j], q.cell), 30, q.hidden);
    }
    fw::nn::Fixed::cell(z, c, h, first, q);
    for (std::size_t j = 0; j < kU; ++j) {
      ASSERT_EQ(c[j], c_want[j]) << "pass " << pass << " unit " << j;
      ASSERT_EQ(h[j], h_want[j]) << "pass " << pass << " unit " << j;
    }
  }
}

TEST(FixedPoint, FromFloatRoundsHalfAwayAndSaturates) {
  using fw::fx::from_float;
  EXPECT_EQ(from_float(0.5f, 0), 1);
  EXPECT_EQ(from_float(-0.5f, 0), -1);
  EXPECT_EQ(from_float(0.49999997f, 0), 0);
  EXPECT_EQ(from_float(1.0f, 15), 32767);
  EXPECT_EQ(from_float(-1.0f, 15), -32768);
  EXPECT_EQ(from_float(1e30f, 3), 32767);
  EXPECT_EQ(from_float(-INFINITY, 3), -32768);
  EXPECT_EQ(from_float(NAN, 3), 0);
  tools::Rng rng(2);
  for (int n = 0; n < 100000; ++n) {
    const float x = static_cast<float>(rng.uniform(-3.0, 3.0));
    const int frac = static_cast<int>(rng.uniform_int(0, 15));
    const double y = std::ldexp(double{x}, frac);
    double r = y >= 0 ? std::floor(y + 0.5) : -std::floor(-y + 0.5);
    r = std::min(32767.0, std::max(-32768.0, r));
    ASSERT_EQ(from_float(x, frac), static_cast<std::int16_t>(r)) << x << " " << frac;
    const auto v = static_cast<std::int16_t>(rng.uniform_int(-32768, 32767));
    ASSERT_EQ(double{fw::fx::to_float(v, frac)}, std::ldexp(static_cast<double>(v), -frac));
  }
}

TEST(FixedPoint, RequantizeRoundsHalfUp) {
  using fw::fx::requantize;
  EXPECT_EQ(requantize(3, 1, 0), 2);    // 1.5 -> 2
  EXPECT_EQ(requantize(-3, 1, 0), -1);  // -1.5 -> -1
  EXPECT_EQ(requantize(5, 0, 2), 20);
  EXPECT_EQ(requantize(std::int64_t{1} << 40, 0, 0), 32767);
  EXPECT_EQ(requantize(-(std::int64_t{1} << 40), 0, 0), -32768);
}

}  // namespace
