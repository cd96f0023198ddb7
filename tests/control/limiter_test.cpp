#include "arcpilot/fw/limiter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arcpilot/fw/types.hpp"

namespace fw = arcpilot::fw;

namespace {
constexpr float kPi = 3.14159265358979f;
// Loose enough for float, tight enough that the small-angle form (0.47124) fails.
constexpr float kTol = 2e-6f;
}  // namespace

TEST(ControlLimiter, Eq18AtFullAction) {
  // 2 * 3 m/s * tan(pi/40) / 1 s = 0.472210 m/s^2 (python: 2*3*math.tan(math.pi/40)).
  EXPECT_NEAR(fw::lat_acc_from_action(1.0f, fw::FlightParams{}), 0.4722102f, kTol);
  EXPECT_NEAR(fw::lat_acc_from_action(-1.0f, fw::FlightParams{}), -0.4722102f, kTol);
  EXPECT_NEAR(fw::lat_acc_from_action(0.5f, fw::FlightParams{}), 0.2357406f, kTol);
  EXPECT_FLOAT_EQ(fw::lat_acc_from_action(0.0f, fw::FlightParams{}), 0.0f);
  // The paper's approximation V a / dt agrees to 0.2 %.
  EXPECT_NEAR(fw::lat_acc_from_action(1.0f, fw::FlightParams{}), 3.0f * kPi / 20, 0.002f);
}

TEST(ControlLimiter, DefaultLimitsPassThePolicyRange) {
  fw::Limiter lim;
  auto r = lim.from_action(1.0f);
  EXPECT_NEAR(r.a_lat_mps2, 0.4722102f, kTol);
  EXPECT_EQ(r.faults, 0);
  // A full reversal in one tick (0.944 m/s^2) is inside the default jerk limit (1.0).
  r = lim.from_action(-1.0f);
  EXPECT_NEAR(r.a_lat_mps2, -0.4722102f, kTol);
  EXPECT_EQ(r.faults, 0);
}

TEST(ControlLimiter, AirframeLimitClips) {
  fw::FlightParams p;
  p.lat_acc_limit_mps2 = 0.3f;
  fw::Limiter lim(p);
  auto r = lim.from_action(1.0f);
  EXPECT_FLOAT_EQ(r.a_lat_mps2, 0.3f);
  EXPECT_EQ(r.faults, fw::kFaultLimiter);
  r = lim.from_action(-1.0f);  // change -0.6 is within the jerk limit 1.0
  EXPECT_FLOAT_EQ(r.a_lat_mps2, -0.3f);
  EXPECT_EQ(r.faults, fw::kFaultLimiter);
  r = lim.from_action(0.25f);  // 0.1179: no clip
  EXPECT_NEAR(r.a_lat_mps2, 2 * 3 * std::tan(0.25f * kPi / 40), kTol);
  EXPECT_EQ(r.faults, 0);
}

TEST(ControlLimiter, JerkLimitRampsTheChange) {
  fw::FlightParams p;
  p.lat_jerk_limit_mps2 = 0.2f;
  fw::Limiter lim(p);
  auto r = lim.from_action(1.0f);
  EXPECT_FLOAT_EQ(r.a_lat_mps2, 0.2f);
  EXPECT_EQ(r.faults, fw::kFaultLimiter);
  r = lim.from_action(1.0f);
  EXPECT_FLOAT_EQ(r.a_lat_mps2, 0.4f);
  r = lim.from_action(1.0f);  // 0.4722 - 0.4 < 0.2: reaches the request
  EXPECT_NEAR(r.a_lat_mps2, 0.4722102f, kTol);
  EXPECT_EQ(r.faults, 0);
  r = lim.from_action(-1.0f);
  EXPECT_NEAR(r.a_lat_mps2, 0.2722102f, kTol);
  EXPECT_EQ(r.faults, fw::kFaultLimiter);
  EXPECT_NEAR(lim.previous(), 0.2722102f, kTol);
}

TEST(ControlLimiter, ResetSetsTheJerkReference) {
  fw::FlightParams p;
  p.lat_jerk_limit_mps2 = 0.1f;
  fw::Limiter lim(p);
  lim.reset(-0.4f);
  EXPECT_FLOAT_EQ(lim.limit(0.4f).a_lat_mps2, -0.3f);
  lim.reset();
  EXPECT_FLOAT_EQ(lim.limit(0.4f).a_lat_mps2, 0.1f);
}

TEST(ControlLimiter, NonFiniteBecomesZeroAndFaults) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    fw::Limiter lim;
    auto r = lim.from_action(bad);
    EXPECT_EQ(r.a_lat_mps2, 0.0f) << bad;
    EXPECT_TRUE(r.faults & fw::kFaultNonFinite) << bad;
    // From a turning command, still 0 (the drop is within the default jerk limit).
    lim.reset(0.45f);
    r = lim.from_action(bad);
    EXPECT_EQ(r.a_lat_mps2, 0.0f);
    EXPECT_TRUE(r.faults & fw::kFaultNonFinite);
    EXPECT_EQ(lim.previous(), 0.0f);
    // The same through the a_lat entry point.
    r = lim.limit(bad);
    EXPECT_EQ(r.a_lat_mps2, 0.0f);
    EXPECT_TRUE(r.faults & fw::kFaultNonFinite);
  }
}

TEST(ControlLimiter, ActionOutsideUnitRangeIsClamped) {
  fw::Limiter lim;
  auto r = lim.from_action(3.0f);
  EXPECT_NEAR(r.a_lat_mps2, 0.4722102f, kTol);
  EXPECT_EQ(r.faults, fw::kFaultLimiter);
}

TEST(ControlLimiter, InverseRoundTrip) {
  const fw::FlightParams p;
  for (int k = -10; k <= 10; ++k) {
    const float a_n = 0.1f * static_cast<float>(k);
    const float a_lat = fw::lat_acc_from_action(a_n, p);
    EXPECT_NEAR(fw::heading_change_from_lat_acc(a_lat, p), a_n * p.action_max_rad, 1e-7f) << a_n;
  }
  // By hand: a_lat = 0.25 m/s^2 -> 2 atan(0.25 / 6) = 0.0832851 rad.
  EXPECT_NEAR(fw::heading_change_from_lat_acc(0.25f, p), 0.0832851f, 1e-6f);
  // With other V and dt from a blob: V = 5, dt = 0.5, a = 0.1 rad -> 2*5*tan(0.05)/0.5.
  fw::FlightParams q;
  q.speed_mps = 5.0f;
  q.dt_s = 0.5f;
  q.action_max_rad = 0.1f;
  EXPECT_NEAR(fw::lat_acc_from_action(1.0f, q), 20.0f * std::tan(0.05f), 1e-5f);
  EXPECT_NEAR(fw::heading_change_from_lat_acc(fw::lat_acc_from_action(1.0f, q), q), 0.1f, 1e-7f);
}
