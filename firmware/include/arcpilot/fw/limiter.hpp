// Network action -> lateral-acceleration command (SPEC §4, paper eq. 15-18),
// bounded by the blob's airframe and jerk limits.
#pragma once

#include <cstdint>

#include "arcpilot/fw/flight_params.hpp"

namespace arcpilot::fw {

// Eq. 18, exact: a = a_n * a_max; a_lat = 2 V tan(a / 2) / dt. No limits applied.
// a_n = 1 at the defaults gives 0.47221 m/s^2 (V a / dt = 0.47124 is the small-angle form).
float lat_acc_from_action(float a_n, const FlightParams& p);

// The inverse, for eq. 14's heading change per tick: a = 2 atan(a_lat dt / (2 V)).
float heading_change_from_lat_acc(float a_lat_mps2, const FlightParams& p);

struct LimitResult {
  float a_lat_mps2 = 0;
  std::uint16_t faults = 0;  // FaultBit: kFaultNonFinite, kFaultLimiter
};

class Limiter {
 public:
  explicit Limiter(const FlightParams& p = FlightParams{}) : params_(p) {}

  void set_params(const FlightParams& p) { params_ = p; }
  const FlightParams& params() const { return params_; }

  // Sets the command the jerk limit measures the next change from (the command
  // the airframe is flying now).
  void reset(float previous_a_lat_mps2 = 0.0f) { previous_ = previous_a_lat_mps2; }
  float previous() const { return previous_; }

  // One tick: a_n (clamped to [-1, 1]) through eq. 18, then limit(). A NaN or
  // infinite a_n becomes a request for 0 and raises kFaultNonFinite.
  LimitResult from_action(float a_n);

  // One tick on a desired a_lat: clip its change from the previous command to
  // the jerk limit and |a_lat| to the airframe limit. kFaultLimiter when a clip
  // (or from_action's a_n clamp) changed the value; a non-finite request
  // becomes 0 with kFaultNonFinite. Updates previous().
  LimitResult limit(float a_lat_desired_mps2);

 private:
  FlightParams params_;
  float previous_ = 0.0f;
};

}  // namespace arcpilot::fw
