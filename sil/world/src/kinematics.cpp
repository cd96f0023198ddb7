#include "arcpilot/world/kinematics.hpp"

#include <cmath>

namespace arcpilot::world {

double wrap_angle(double a) {
  constexpr double kTwoPi = 2 * cfg::kPi;
  double r = std::remainder(a, kTwoPi);  // exact, in [-pi, pi]
  if (r <= -cfg::kPi) r += kTwoPi;
  return r;
}

UavState kinematic_step(const UavState& s, double heading_change) {
  const double psi = wrap_angle(s.psi + heading_change);
  const double step = cfg::kSpeed * cfg::kDt;
  return {s.x + step * std::cos(psi), s.y + step * std::sin(psi), psi};
}

}  // namespace arcpilot::world
