#include "arcpilot/fw/observation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fw = arcpilot::fw;

namespace {

constexpr float kPi = 3.14159265358979f;

fw::SensorSet nominal() {
  fw::SensorSet s;
  s.tick = 7;
  s.psi_rad = 0.0f;
  s.speed_mps = 3.0f;
  s.chi_rad = kPi / 2;
  s.d0_m = 353.553390593f;  // D0 / 2
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) s.ranges_m[i] = 5.0f * static_cast<float>(i + 1);
  return s;
}

}  // namespace

TEST(ControlObservation, NominalValuesByHand) {
  fw::Observation o{};
  ASSERT_EQ(fw::build_observation(nominal(), fw::FlightParams{}, o), fw::ObsStatus::kOk);
  EXPECT_FLOAT_EQ(o[fw::kObsPsi], 0.5f);   // (0 + pi) / 2pi
  EXPECT_FLOAT_EQ(o[fw::kObsChi], 0.75f);  // (pi/2 + pi) / 2pi
  EXPECT_NEAR(o[fw::kObsD0], 0.5f, 1e-6f);
  for (std::size_t i = 0; i < arcpilot::arch::kRays; ++i) {
    EXPECT_FLOAT_EQ(o[fw::kObsRay0 + i], 0.1f * static_cast<float>(i + 1)) << "ray " << i;
  }
}

TEST(ControlObservation, AngleEdgesAndWrap) {
  fw::Observation o{};
  auto s = nominal();
  // -pi belongs to +pi: both ends of the circle normalise to 1.
  s.psi_rad = -kPi;
  s.chi_rad = kPi;
  ASSERT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOk);
  EXPECT_FLOAT_EQ(o[fw::kObsPsi], 1.0f);
  EXPECT_FLOAT_EQ(o[fw::kObsChi], 1.0f);
  // Just above -pi is the bottom of the range.
  s.psi_rad = -kPi + 1e-3f;
  ASSERT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOk);
  EXPECT_NEAR(o[fw::kObsPsi], 1e-3f / (2 * kPi), 1e-6f);
  // Angles outside (-pi, pi] are wrapped first: 5pi/2 == pi/2, -3pi/2 == pi/2.
  s.psi_rad = 2.5f * kPi;
  s.chi_rad = -1.5f * kPi;
  ASSERT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOk);
  EXPECT_NEAR(o[fw::kObsPsi], 0.75f, 1e-6f);
  EXPECT_NEAR(o[fw::kObsChi], 0.75f, 1e-6f);
  // Many turns away still wraps exactly (remainder, not a loop).
  s.psi_rad = 1000.0f * 2 * kPi + 0.25f;
  ASSERT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOk);
  EXPECT_NEAR(o[fw::kObsPsi], (fw::wrap_angle(s.psi_rad) + kPi) / (2 * kPi), 1e-6f);
  EXPECT_NEAR(fw::wrap_angle(s.psi_rad), 0.25f, 2e-3f);  // float ulp at 6283 is ~5e-4
}

TEST(ControlObservation, WrapAngleRange) {
  EXPECT_FLOAT_EQ(fw::wrap_angle(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(fw::wrap_angle(kPi), kPi);
  EXPECT_FLOAT_EQ(fw::wrap_angle(-kPi), kPi);
  EXPECT_NEAR(fw::wrap_angle(3 * kPi), kPi, 1e-5f);
  EXPECT_NEAR(fw::wrap_angle(-0.5f * kPi - 2 * kPi), -0.5f * kPi, 1e-5f);
  for (int k = -50; k <= 50; ++k) {
    const float w = fw::wrap_angle(0.37f * static_cast<float>(k));
    EXPECT_GT(w, -kPi) << k;
    EXPECT_LE(w, kPi) << k;
  }
}

TEST(ControlObservation, DistancesClampToOne) {
  fw::Observation o{};
  auto s = nominal();
  s.d0_m = 5000.0f;          // beyond D0: min(d0, D0) / D0
  s.ranges_m[0] = 50.0f;     // exactly d_max
  s.ranges_m[1] = 50.0001f;  // a hair above: clamped, not an error
  s.ranges_m[2] = 0.0f;      // touching
  ASSERT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOk);
  EXPECT_FLOAT_EQ(o[fw::kObsD0], 1.0f);
  EXPECT_FLOAT_EQ(o[fw::kObsRay0 + 0], 1.0f);
  EXPECT_FLOAT_EQ(o[fw::kObsRay0 + 1], 1.0f);
  EXPECT_FLOAT_EQ(o[fw::kObsRay0 + 2], 0.0f);
}

TEST(ControlObservation, UsesBlobParamsNotDefaults) {
  fw::FlightParams p;
  p.ray_range_m = 25.0f;
  p.d0_norm_m = 100.0f;
  fw::Observation o{};
  auto s = nominal();
  s.d0_m = 40.0f;
  ASSERT_EQ(fw::build_observation(s, p, o), fw::ObsStatus::kOk);
  EXPECT_FLOAT_EQ(o[fw::kObsD0], 0.4f);
  EXPECT_FLOAT_EQ(o[fw::kObsRay0 + 0], 0.2f);  // 5 / 25
  EXPECT_FLOAT_EQ(o[fw::kObsRay0 + 5], 1.0f);  // 30 / 25, clamped
}

TEST(ControlObservation, NegativeDistanceIsOutOfRange) {
  fw::Observation o{};
  auto s = nominal();
  s.ranges_m[4] = -1.0f;
  EXPECT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOutOfRange);
  EXPECT_FLOAT_EQ(o[fw::kObsRay0 + 4], 0.0f);
  s = nominal();
  s.d0_m = -0.5f;
  EXPECT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOutOfRange);
  s = nominal();
  s.speed_mps = -3.0f;
  EXPECT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOutOfRange);
}

TEST(ControlObservation, NonFiniteIsFlaggedAndOutputStaysFinite) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  // Every input field, one at a time.
  for (int field = 0; field < 4 + static_cast<int>(arcpilot::arch::kRays); ++field) {
    for (float bad : {nan, inf, -inf}) {
      auto s = nominal();
      switch (field) {
        case 0: s.psi_rad = bad; break;
        case 1: s.chi_rad = bad; break;
        case 2: s.d0_m = bad; break;
        case 3: s.speed_mps = bad; break;
        default: s.ranges_m[static_cast<std::size_t>(field - 4)] = bad; break;
      }
      fw::Observation o{};
      EXPECT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kNonFinite)
          << "field " << field << " value " << bad;
      for (float v : o) {
        EXPECT_TRUE(std::isfinite(v));
        EXPECT_GE(v, 0.0f);
        EXPECT_LE(v, 1.0f);
      }
    }
  }
}

TEST(ControlObservation, NonFiniteBeatsOutOfRange) {
  auto s = nominal();
  s.ranges_m[0] = -1.0f;
  s.ranges_m[8] = std::numeric_limits<float>::quiet_NaN();
  fw::Observation o{};
  EXPECT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kNonFinite);
  EXPECT_STREQ(fw::obs_status_message(fw::ObsStatus::kNonFinite), "sensor value is NaN or infinite");
}

TEST(ControlObservation, EveryStatusHasItsOwnMessage) {
  EXPECT_STREQ(fw::obs_status_message(fw::ObsStatus::kOk), "ok");
  EXPECT_STREQ(fw::obs_status_message(fw::ObsStatus::kOutOfRange), "sensor distance or speed is negative");
  EXPECT_STREQ(fw::obs_status_message(static_cast<fw::ObsStatus>(9)), "unknown observation status");
}

TEST(ControlObservation, ObservedValuesInvertTheNormalisation) {
  auto s = nominal();
  s.psi_rad = -2.0f;
  s.chi_rad = 3.0f;
  s.d0_m = 123.0f;
  fw::Observation o{};
  ASSERT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOk);
  const auto v = fw::observed_values(o, fw::FlightParams{});
  EXPECT_NEAR(v.psi_rad, -2.0f, 1e-5f);
  EXPECT_NEAR(v.chi_rad, 3.0f, 1e-5f);
  EXPECT_NEAR(v.d0_m, 123.0f, 1e-3f);
  for (std::size_t i = 0; i < arcpilot::arch::kRays; ++i) EXPECT_NEAR(v.ranges_m[i], s.ranges_m[i], 1e-5f);
}
