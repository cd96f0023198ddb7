// The UAV's measurements: 9 range rays and the target's distance and bearing.
#pragma once

#include <array>

#include "arcpilot/world/kinematics.hpp"

namespace arcpilot::world {

struct Sensors {
  std::array<double, arch::kRays> ranges{};  // d1..d9 along psi + beta_i, m
  double d0 = 0;                             // distance to the target, m
  double chi = 0;                            // world-frame bearing of the target, (-pi, pi]
};

Sensors sense(const Layout& layout, const UavState& uav, Vec2 target);

}  // namespace arcpilot::world
