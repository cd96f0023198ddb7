#include "arcpilot/world/sensors.hpp"

#include <cmath>

#include "arcpilot/world/geometry.hpp"

namespace arcpilot::world {

Sensors sense(const Layout& layout, const UavState& uav, Vec2 target) {
  Sensors s;
  const Vec2 p{uav.x, uav.y};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    s.ranges[i] = cast_ray(layout, p, uav.psi + cfg::ray_angle(i), cfg::kRayRange);
  }
  const Vec2 rel = target - p;
  s.d0 = norm(rel);
  s.chi = wrap_angle(std::atan2(rel.y, rel.x));
  return s;
}

}  // namespace arcpilot::world
