#include "arcpilot/world/target.hpp"

#include <algorithm>
#include <cmath>

#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/kinematics.hpp"

namespace arcpilot::world {

TargetState step_target(const Layout& layout, const TargetState& s, double dt) {
  double remaining = s.speed * dt;
  if (!(remaining > 0)) return s;
  Vec2 p = s.p;
  Vec2 d{std::cos(s.heading), std::sin(s.heading)};
  for (int bounce = 0; bounce <= kTargetMaxBounces && remaining > 0; ++bounce) {
    const RayHit hit = cast_ray_hit(layout, p, d, remaining + kTargetSkin);
    if (!hit.hit) {
      p = p + remaining * d;
      break;
    }
    // Stop a skin short of the surface, then leave it at the mirrored angle.
    const double go = std::max(0.0, hit.t - kTargetSkin);
    p = p + go * d;
    remaining -= std::max(go, kTargetSkin);
    d = d - (2 * dot(d, hit.normal)) * hit.normal;
  }
  return {p, wrap_angle(std::atan2(d.y, d.x)), s.speed};
}

}  // namespace arcpilot::world
