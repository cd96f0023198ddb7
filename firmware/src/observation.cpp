#include "arcpilot/fw/observation.hpp"

#include <cmath>

namespace arcpilot::fw {
namespace {

constexpr float kPi = static_cast<float>(cfg::kPi);
constexpr float kTwoPi = static_cast<float>(2 * cfg::kPi);

struct Checker {
  ObsStatus status = ObsStatus::kOk;
  void non_finite() { status = ObsStatus::kNonFinite; }
  void out_of_range() {
    if (status == ObsStatus::kOk) status = ObsStatus::kOutOfRange;
  }
};

float clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }

float norm_angle(float rad, Checker& c) {
  if (!std::isfinite(rad)) {
    c.non_finite();
    return 0.0f;
  }
  return clamp01((wrap_angle(rad) + kPi) / kTwoPi);
}

// d / range with d clamped to [0, range]; a negative distance is impossible.
float norm_distance(float d, float range, Checker& c) {
  if (!std::isfinite(d)) {
    c.non_finite();
    return 0.0f;
  }
  if (d < 0.0f) {
    c.out_of_range();
    return 0.0f;
  }
  return clamp01((d < range ? d : range) / range);
}

}  // namespace

const char* obs_status_message(ObsStatus s) {
  switch (s) {
    case ObsStatus::kOk: return "ok";
    case ObsStatus::kNonFinite: return "sensor value is NaN or infinite";
    case ObsStatus::kOutOfRange: return "sensor distance or speed is negative";
  }
  return "unknown observation status";
}

float wrap_angle(float rad) {
  // remainder() is exact and lands in [-pi, pi]; -pi itself belongs to +pi.
  float r = std::remainder(rad, kTwoPi);
  if (r <= -kPi) r += kTwoPi;
  return r;
}

ObsStatus build_observation(const SensorSet& s, const FlightParams& p, Observation& out) {
  Checker c;
  out[kObsPsi] = norm_angle(s.psi_rad, c);
  out[kObsChi] = norm_angle(s.chi_rad, c);
  out[kObsD0] = norm_distance(s.d0_m, p.d0_norm_m, c);
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    out[kObsRay0 + i] = norm_distance(s.ranges_m[i], p.ray_range_m, c);
  }
  // Speed is not a network input, but a broken speed reading is a broken sensor set.
  if (!std::isfinite(s.speed_mps)) {
    c.non_finite();
  } else if (s.speed_mps < 0.0f) {
    c.out_of_range();
  }
  return c.status;
}

ObservedValues observed_values(const Observation& o, const FlightParams& p) {
  ObservedValues v{};
  v.psi_rad = wrap_angle(o[kObsPsi] * kTwoPi - kPi);
  v.chi_rad = wrap_angle(o[kObsChi] * kTwoPi - kPi);
  v.d0_m = o[kObsD0] * p.d0_norm_m;
  for (std::size_t i = 0; i < arch::kRays; ++i) v.ranges_m[i] = o[kObsRay0 + i] * p.ray_range_m;
  return v;
}

}  // namespace arcpilot::fw
