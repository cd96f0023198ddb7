#include "arcpilot/fw/det_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace det = arcpilot::fw::det;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Against the double-precision library, over the firmware's arguments and beyond.
TEST(DetMath, SinCosTanAreWithinAFewUlps) {
  double worst_sin = 0, worst_cos = 0, worst_tan = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const float x = static_cast<float>(i) * 5e-5f;  // -10 .. 10 rad
    const double xd = static_cast<double>(x);
    worst_sin = std::max(worst_sin, std::fabs(static_cast<double>(det::sin(x)) - std::sin(xd)));
    worst_cos = std::max(worst_cos, std::fabs(static_cast<double>(det::cos(x)) - std::cos(xd)));
    if (std::fabs(std::cos(xd)) > 0.1) {
      worst_tan =
          std::max(worst_tan, std::fabs(static_cast<double>(det::tan(x)) - std::tan(xd)) / std::fabs(std::tan(xd)));
    }
  }
  EXPECT_LT(worst_sin, 3e-7);
  EXPECT_LT(worst_cos, 3e-7);
  EXPECT_LT(worst_tan, 1e-6);
  EXPECT_EQ(det::sin(0.0f), 0.0f);
  EXPECT_EQ(det::cos(0.0f), 1.0f);
}

TEST(DetMath, Atan2CoversEveryQuadrantAndTheAxes) {
  double worst = 0;
  for (int i = 0; i < 3600; ++i) {
    const double a = -kPi + 2 * kPi * (i + 0.5) / 3600;
    for (const double r : {1e-3, 1.0, 700.0}) {
      const auto y = static_cast<float>(r * std::sin(a));
      const auto x = static_cast<float>(r * std::cos(a));
      worst = std::max(worst, std::fabs(static_cast<double>(det::atan2(y, x)) -
                                        std::atan2(static_cast<double>(y), static_cast<double>(x))));
    }
  }
  EXPECT_LT(worst, 5e-7);
  EXPECT_EQ(det::atan2(0.0f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(det::atan2(0.0f, -1.0f), static_cast<float>(kPi));  // (-pi, pi]
  EXPECT_FLOAT_EQ(det::atan2(1.0f, 0.0f), static_cast<float>(kPi / 2));
  EXPECT_FLOAT_EQ(det::atan2(-1.0f, 0.0f), static_cast<float>(-kPi / 2));
  EXPECT_FLOAT_EQ(det::atan(1e30f), static_cast<float>(kPi / 2));
}

TEST(DetMath, AsinClampsAndMatches) {
  double worst = 0;
  for (int i = -1000; i <= 1000; ++i) {
    const float x = static_cast<float>(i) / 1000.0f;
    worst = std::max(worst, std::fabs(static_cast<double>(det::asin(x)) - std::asin(static_cast<double>(x))));
  }
  EXPECT_LT(worst, 5e-7);
  EXPECT_FLOAT_EQ(det::asin(2.0f), static_cast<float>(kPi / 2));
  EXPECT_FLOAT_EQ(det::asin(-2.0f), static_cast<float>(-kPi / 2));
}

TEST(DetMath, NonFiniteInGivesNaNOut) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isnan(det::sin(inf)));
  EXPECT_TRUE(std::isnan(det::cos(-inf)));
  EXPECT_TRUE(std::isnan(det::sin(nan)));
  EXPECT_TRUE(std::isnan(det::atan2(nan, 1.0f)));
  EXPECT_TRUE(std::isnan(det::asin(nan)));
  EXPECT_TRUE(std::isnan(det::atan(nan)));
}

}  // namespace
