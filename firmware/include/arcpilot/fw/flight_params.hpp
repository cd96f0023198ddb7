// Parameters a blob carries next to its weights: how observations are normalised
// and how the limiter bounds commands. The firmware uses the blob's values, so a
// policy flies with exactly the settings it was trained under.
#pragma once

#include "arcpilot/fw/arch.hpp"

namespace arcpilot::fw {

struct FlightParams {
  float speed_mps = static_cast<float>(cfg::kSpeed);
  float dt_s = static_cast<float>(cfg::kDt);
  float action_max_rad = static_cast<float>(cfg::kActionMax);
  float d0_norm_m = static_cast<float>(cfg::kD0Norm);
  float ray_range_m = static_cast<float>(cfg::kRayRange);
  float lat_acc_limit_mps2 = static_cast<float>(cfg::kLatAccLimit);
  float lat_jerk_limit_mps2 = static_cast<float>(cfg::kLatJerkLimit);
};

}  // namespace arcpilot::fw
