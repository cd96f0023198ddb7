// Parameters a blob carries next to its weights: how observations are normalised,
// how the limiter bounds commands and (format v2) the shield's margins. The
// firmware uses the blob's values, so a policy flies with exactly the settings it
// was trained and checked under.
#pragma once

#include <cstdint>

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
  // The shield (controller.hpp): the guard's clearances over the remembered
  // surfaces, for the tick's chord and the escape orbit; the longest straight run
  // of its straight-then-orbit plans (cfg::kRuleStraightTicks up to this); and
  // the admitted steps in a row before the policy flies again. The rule
  // controller flies under the same guard. A v1 blob gets these defaults.
  float shield_chord_clear_m = static_cast<float>(cfg::kRuleChordClear);
  float shield_orbit_clear_m = static_cast<float>(cfg::kRuleOrbitClear);
  std::uint16_t shield_lookahead_ticks = cfg::kRuleStraightTicks.back();
  std::uint16_t shield_hold_steps = static_cast<std::uint16_t>(cfg::kShieldHold);
};

}  // namespace arcpilot::fw
