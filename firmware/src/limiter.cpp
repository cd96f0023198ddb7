#include "arcpilot/fw/limiter.hpp"

#include <cmath>

#include "arcpilot/fw/types.hpp"

namespace arcpilot::fw {
namespace {

// Clamps x to [lo, hi]; reports whether it moved.
float clip(float x, float lo, float hi, bool& clipped) {
  if (x < lo) {
    clipped = true;
    return lo;
  }
  if (x > hi) {
    clipped = true;
    return hi;
  }
  return x;
}

}  // namespace

float lat_acc_from_action(float a_n, const FlightParams& p) {
  const float a = a_n * p.action_max_rad;
  return 2.0f * p.speed_mps * std::tan(0.5f * a) / p.dt_s;
}

float heading_change_from_lat_acc(float a_lat_mps2, const FlightParams& p) {
  return 2.0f * std::atan(a_lat_mps2 * p.dt_s / (2.0f * p.speed_mps));
}

LimitResult Limiter::from_action(float a_n) {
  if (!std::isfinite(a_n)) {
    LimitResult r = limit(0.0f);
    r.faults = static_cast<std::uint16_t>(r.faults | kFaultNonFinite);
    return r;
  }
  bool clipped = false;
  const float a_n_clamped = clip(a_n, -1.0f, 1.0f, clipped);
  LimitResult r = limit(lat_acc_from_action(a_n_clamped, params_));
  if (clipped) r.faults = static_cast<std::uint16_t>(r.faults | kFaultLimiter);
  return r;
}

LimitResult Limiter::limit(float a_lat_desired_mps2) {
  LimitResult r;
  float a = a_lat_desired_mps2;
  if (!std::isfinite(a)) {
    a = 0.0f;
    r.faults = static_cast<std::uint16_t>(r.faults | kFaultNonFinite);
  }
  bool clipped = false;
  // Both bounds intersect whenever previous_ is inside the airframe limit, and
  // then the order is immaterial; the airframe limit goes last so it always holds.
  const float jerk = params_.lat_jerk_limit_mps2;
  a = clip(a, previous_ - jerk, previous_ + jerk, clipped);
  const float lim = params_.lat_acc_limit_mps2;
  a = clip(a, -lim, lim, clipped);
  if (clipped) r.faults = static_cast<std::uint16_t>(r.faults | kFaultLimiter);
  r.a_lat_mps2 = a;
  previous_ = a;
  return r;
}

}  // namespace arcpilot::fw
