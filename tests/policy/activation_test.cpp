// Activation functions of both number types against the C library.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "arcpilot/fw/activation_f32.hpp"
#include "arcpilot/fw/activation_tables.hpp"

namespace {

using namespace arcpilot::fw::act;

TEST(ActivationTable, EveryEntryMatchesTanh) {
  for (std::size_t k = 0; k <= kTanhSegments; ++k) {
    const double v = std::floor(std::tanh(static_cast<double>(k) / (1 << kTanhStepLog2)) * 32768.0 + 0.5);
    ASSERT_EQ(kTanhQ15[k], static_cast<std::int16_t>(std::min(v, 32767.0))) << k;
  }
  EXPECT_EQ(kTanhQ15[kTanhSegments + 1], kTanhQ15[kTanhSegments]);  // the padding entry
}

// The interpolation as the format documents it (docs/BLOB_FORMAT.md), with a
// 64-bit position and an explicit end test: the branch-free tanh_q15 must give
// exactly this at every input.
std::int16_t tanh_q15_spec(std::int16_t x, int frac) {
  const std::int64_t ax = x < 0 ? -std::int64_t{x} : std::int64_t{x};
  const std::int64_t pos = ax << (kTanhStepLog2 + 16 - frac);
  const std::int64_t idx = pos >> 16;
  std::int64_t r = kTanhQ15[kTanhSegments];
  if (idx < static_cast<std::int64_t>(kTanhSegments)) {
    const std::int64_t lo = kTanhQ15[idx], hi = kTanhQ15[idx + 1];
    r = lo + (((hi - lo) * (pos & 0xFFFF) + 0x8000) >> 16);
  }
  return static_cast<std::int16_t>(x < 0 ? -r : r);
}

TEST(ActivationFixed, TanhIsTheDocumentedInterpolationEverywhere) {
  for (int frac = 0; frac <= 16; ++frac) {
    for (std::int32_t x = -32768; x <= 32767; ++x) {
      const auto v = static_cast<std::int16_t>(x);
      ASSERT_EQ(tanh_q15(v, frac), tanh_q15_spec(v, frac)) << x << " " << frac;
      if (frac <= 15) {
        const std::int32_t s = (32768 + tanh_q15_spec(v, frac + 1) + 1) >> 1;
        ASSERT_EQ(sigmoid_q15(v, frac), std::min(s, 32767)) << x << " " << frac;
      }
    }
  }
}

TEST(ActivationFixed, TanhAndSigmoidWithinTableError) {
  double worst_t = 0, worst_s = 0;
  for (int frac : {8, 11, 12, 13, 15}) {
    for (std::int32_t x = -32768; x <= 32767; ++x) {
      const double xv = std::ldexp(double(x), -frac);
      const double t = tanh_q15(static_cast<std::int16_t>(x), frac) / 32768.0;
      const double s = sigmoid_q15(static_cast<std::int16_t>(x), frac) / 32768.0;
      worst_t = std::max(worst_t, std::fabs(t - std::tanh(xv)));
      worst_s = std::max(worst_s, std::fabs(s - 1.0 / (1.0 + std::exp(-xv))));
    }
  }
  std::printf("fixed tanh max error %.3g, sigmoid %.3g\n", worst_t, worst_s);
  // Interpolation (step 1/128: 0.77 * h^2 / 8 = 5.9e-6) plus Q15 rounding.
  EXPECT_LE(worst_t, 4e-5);
  EXPECT_LE(worst_s, 4e-5);
}

TEST(ActivationFixed, OddAndMonotonic) {
  std::int16_t prev = tanh_q15(-32768, 12);
  for (std::int32_t x = -32767; x <= 32767; ++x) {
    const auto v = tanh_q15(static_cast<std::int16_t>(x), 12);
    ASSERT_GE(v, prev) << x;
    ASSERT_EQ(tanh_q15(static_cast<std::int16_t>(-x), 12), -v);
    prev = v;
  }
}

TEST(ActivationF32, CloseToLibm) {
  double worst_t = 0, worst_s = 0;
  for (int i = -2000000; i <= 2000000; i += 7) {
    const float x = static_cast<float>(i) * 1e-5f;  // [-20, 20]
    worst_t = std::max(worst_t, std::fabs(double{tanh_f32(x)} - std::tanh(double{x})));
    worst_s = std::max(worst_s, std::fabs(double{sigmoid_f32(x)} - 1.0 / (1.0 + std::exp(-double{x}))));
  }
  std::printf("f32 tanh max abs error %.3g, sigmoid %.3g\n", worst_t, worst_s);
  EXPECT_LE(worst_t, 3e-7);
  EXPECT_LE(worst_s, 3e-7);
  EXPECT_EQ(tanh_f32(1e30f), 1.0f);
  EXPECT_EQ(tanh_f32(-INFINITY), -1.0f);
  EXPECT_TRUE(std::isnan(tanh_f32(NAN)));
  EXPECT_TRUE(std::isnan(sigmoid_f32(NAN)));
}

}  // namespace
