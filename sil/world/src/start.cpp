#include "arcpilot/world/start.hpp"

#include <cmath>
#include <string>

#include "arcpilot/tools/error.hpp"
#include "arcpilot/world/geometry.hpp"

namespace arcpilot::world {
namespace {

// Stream tags keep start and target draws of one episode independent.
constexpr std::uint64_t kStartStream = 0x5354415254ULL;     // "START"
constexpr std::uint64_t kTargetStream = 0x544152474554ULL;  // "TARGET"

bool position_ok(const Layout& l, Vec2 p) {
  const StartRule& r = l.start_rule;
  if (p.x < r.region_min.x || p.x > r.region_max.x || p.y < r.region_min.y || p.y > r.region_max.y) {
    return false;
  }
  return clearance(l, p) >= r.min_clearance && norm(p - l.target.start) >= r.min_target_distance;
}

bool turn_circle_ok(const Layout& l, Vec2 p, double psi) {
  const double rho = turn_radius();
  const double need = rho + kDMin1 + kTurnCircleMargin;
  const Vec2 left{-std::sin(psi), std::cos(psi)};
  return clearance(l, p + rho * left) >= need || clearance(l, p - rho * left) >= need;
}

}  // namespace

bool start_allowed(const Layout& l, const UavState& s) {
  const Vec2 p{s.x, s.y};
  return position_ok(l, p) && turn_circle_ok(l, p, s.psi);
}

bool start_position_allowed(const Layout& l, Vec2 p, int headings) {
  if (!position_ok(l, p)) return false;
  for (int k = 0; k < headings; ++k) {
    if (turn_circle_ok(l, p, 2 * cfg::kPi * k / headings)) return true;
  }
  return false;
}

UavState sample_start(const Layout& l, Rng& rng) {
  const StartRule& r = l.start_rule;
  for (std::uint64_t attempt = 0; attempt < kStartMaxAttempts; ++attempt) {
    UavState s;
    s.x = rng.uniform(r.region_min.x, r.region_max.x);
    s.y = rng.uniform(r.region_min.y, r.region_max.y);
    s.psi = wrap_angle(rng.uniform(-cfg::kPi, cfg::kPi));
    if (start_allowed(l, s)) return s;
  }
  throw tools::Error("layout '" + l.name + "': no start state satisfies the start rule after " +
                     std::to_string(kStartMaxAttempts) + " draws (clearance >= " + std::to_string(r.min_clearance) +
                     " m, target distance >= " + std::to_string(r.min_target_distance) + " m, a clear turn circle)");
}

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t s = a;
  std::uint64_t t = tools::splitmix64(s) ^ (b + 0x632be59bd9b4e019ULL);
  return tools::splitmix64(t);
}

UavState episode_start(const Layout& l, std::uint64_t seed, std::uint64_t episode, std::uint32_t uav) {
  Rng rng(mix_seed(mix_seed(mix_seed(seed, kStartStream), episode), uav));
  return sample_start(l, rng);
}

TargetState episode_target(const Layout& l, std::uint64_t seed, std::uint64_t episode) {
  TargetState t{l.target.start, l.target.heading, l.target.speed};
  if (l.target.speed > 0 && l.target.random_heading) {
    Rng rng(mix_seed(mix_seed(seed, kTargetStream), episode));
    t.heading = wrap_angle(rng.uniform(-cfg::kPi, cfg::kPi));
  }
  return t;
}

}  // namespace arcpilot::world
