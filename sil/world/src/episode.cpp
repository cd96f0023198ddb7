#include "arcpilot/world/episode.hpp"

#include <algorithm>
#include <cmath>

#include "arcpilot/world/geometry.hpp"

namespace arcpilot::world {

std::string_view outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kRunning: return "running";
    case Outcome::kCollision: return "collision";
    case Outcome::kCapture: return "capture";
    case Outcome::kTimeout: return "timeout";
  }
  return "unknown";
}

Outcome step_outcome(const Layout& layout, Vec2 prev, Vec2 now, Vec2 target) {
  if (clearance(layout, now) <= kDMin1 || segment_blocked(layout, prev, now)) {
    return Outcome::kCollision;
  }
  if (norm(target - now) <= kDMin2) return Outcome::kCapture;
  return Outcome::kRunning;
}

Outcome step_outcome(const Layout& layout, Vec2 prev, Vec2 now, Vec2 target, std::uint32_t ticks_done,
                     std::uint32_t max_ticks) {
  const Outcome o = step_outcome(layout, prev, now, target);
  if (o == Outcome::kRunning && ticks_done >= max_ticks) return Outcome::kTimeout;
  return o;
}

RewardTerms reward(const Sensors& after, double psi_after, Outcome outcome, double a_n, double a_n_prev) {
  RewardTerms r;
  r.los = kLambda * (cfg::kPi / 2 - std::abs(wrap_angle(after.chi - psi_after)));
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    const double w = 1.0 / std::max(after.ranges[i], kDMin1) - 1.0 / cfg::kRayRange;
    sx += w * std::cos(cfg::ray_angle(i));
    sy += w * std::sin(cfg::ray_angle(i));
  }
  r.obstacle = kSigma * (sx * sx + sy * sy);
  if (outcome == Outcome::kCollision) r.terminal = -kTerminalK;
  if (outcome == Outcome::kCapture) r.terminal = kTerminalK;
  r.action = kAlpha * std::abs(a_n - a_n_prev);
  r.total = r.los + r.obstacle + r.terminal + r.action;
  return r;
}

}  // namespace arcpilot::world
