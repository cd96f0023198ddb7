#include "arcpilot/sil/map_shield.hpp"

#include <algorithm>
#include <cmath>

#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/kinematics.hpp"
#include "arcpilot/world/world_config.hpp"

namespace arcpilot::sil {

ClearanceGrid::ClearanceGrid(const world::Layout& layout, double cell_m)
    : cell_(cell_m), n_(static_cast<int>(std::ceil(layout.size / cell_m)) + 1) {
  c_.resize(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_));
  for (int j = 0; j < n_; ++j) {
    for (int i = 0; i < n_; ++i) {
      const world::Vec2 q{std::min(i * cell_, layout.size), std::min(j * cell_, layout.size)};
      // Rounded down to float, so the bound stays a bound.
      const double c = world::clearance(layout, q);
      float f = static_cast<float>(c);
      if (static_cast<double>(f) > c) f = std::nextafter(f, 0.0f);
      c_[static_cast<std::size_t>(j) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(i)] = f;
    }
  }
}

double ClearanceGrid::lower_bound(world::Vec2 p) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return -1;
  const int i = static_cast<int>(std::lround(p.x / cell_));
  const int j = static_cast<int>(std::lround(p.y / cell_));
  if (i < 0 || j < 0 || i >= n_ || j >= n_) return -1;
  const world::Vec2 node{i * cell_, j * cell_};
  const double c =
      static_cast<double>(c_[static_cast<std::size_t>(j) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(i)]);
  return c - world::norm(p - node);
}

MapShield::MapShield(FlightComputer& pilot, const world::Layout& layout, const Dynamics& dyn,
                     const MapShieldOptions& opt)
    : pilot_(pilot), dyn_(dyn), opt_(opt), grid_(layout, opt.grid_cell_m), need_(world::kDMin1 + opt.margin_m) {
  full_lat_ = through_codec(fw::lat_acc_from_action(1.0f, fp_));
  full_turn_ = static_cast<double>(fw::heading_change_from_lat_acc(full_lat_, fp_));
}

float MapShield::command_for(double heading_change) const {
  if (heading_change == 0) return 0.0f;
  return heading_change > 0 ? full_lat_ : -full_lat_;
}

bool MapShield::chord_clear(world::Vec2 a, world::Vec2 b) const {
  const double len = world::norm(b - a);
  const int k = std::max(1, static_cast<int>(std::ceil(len / opt_.grid_cell_m)));
  const double half_gap = 0.5 * len / k;  // every point of the chord is this close to a sample
  for (int i = 0; i <= k; ++i) {
    const double t = static_cast<double>(i) / k;
    if (grid_.lower_bound(a + t * (b - a)) - half_gap < need_) return false;
  }
  return true;
}

EscapePlan EscapePlan::next() const {
  EscapePlan n = *this;
  if (n.turn > 0) {
    --n.turn;
  } else if (n.straight > 0) {
    --n.straight;
  }
  return n;
}

bool MapShield::orbit_clear(const world::UavState& s, int side) const {
  // s is a vertex of the full-turn polygon; all its vertices lie on one circle
  // (closed or not), so a clear disc around the centre clears it for ever.
  const double step = cfg::kSpeed * cfg::kDt;
  const double apothem = 0.5 * step / std::tan(0.5 * full_turn_);
  const double circum = 0.5 * step / std::sin(0.5 * full_turn_);
  const double h = s.psi + side * full_turn_;
  const world::Vec2 mid{s.x + 0.5 * step * std::cos(h), s.y + 0.5 * step * std::sin(h)};
  const double n = h + side * 0.5 * cfg::kPi;
  const world::Vec2 centre{mid.x + apothem * std::cos(n), mid.y + apothem * std::sin(n)};
  return grid_.lower_bound(centre) >= circum + need_;
}

EscapePlan MapShield::find_straight_plan(world::UavState s, int prefer) const {
  const int first = prefer < 0 ? -1 : 1;
  for (std::uint32_t j = 0; j <= opt_.straight_max; ++j) {
    for (const int side : {first, -first}) {
      if (orbit_clear(s, side)) return {0, 0, j, side};
    }
    const world::UavState next = world::kinematic_step(s, 0.0);
    if (!chord_clear({s.x, s.y}, {next.x, next.y})) break;
    s = next;
  }
  return {};
}

EscapePlan MapShield::find_plan(const world::UavState& s0, int prefer) const {
  EscapePlan p = find_straight_plan(s0, prefer);
  if (p.valid()) return p;
  const int first = prefer < 0 ? -1 : 1;
  for (const int ts : {first, -first}) {
    world::UavState s = s0;
    for (std::uint32_t k = 1; k <= opt_.turn_max; ++k) {
      const world::UavState next = world::kinematic_step(s, ts * full_turn_);
      if (!chord_clear({s.x, s.y}, {next.x, next.y})) break;
      s = next;
      p = find_straight_plan(s, prefer);
      if (p.valid()) return {k, ts, p.straight, p.side};
    }
  }
  return {};
}

fw::Command MapShield::exchange(const fw::SensorSet& sensors, std::uint32_t sim_time_ms, bool new_episode) {
  fw::Command cmd = pilot_.exchange(sensors, sim_time_ms, new_episode);
  const world::UavState s = dyn_.state();
  if (new_episode) {
    overrides_ = 0;
    plan_ = find_plan(s, 0);
    start_unprotected_ = !plan_.valid();
  }
  // The candidate flies when its chord is clear and a plan is clear after it.
  const auto passes = [&](double a, EscapePlan& found) {
    if (!std::isfinite(a)) return false;
    const world::UavState next = world::kinematic_step(s, a);
    if (!chord_clear({s.x, s.y}, {next.x, next.y})) return false;
    found = find_plan(next, plan_.valid() ? plan_.side : 0);
    return found.valid();
  };
  EscapePlan found;
  const double a = static_cast<double>(fw::heading_change_from_lat_acc(cmd.a_lat_mps2, fp_));
  if (passes(a, found)) {
    plan_ = found;
    return cmd;
  }
  ++overrides_;
  if (plan_.valid()) {
    // The committed plan's first action; what is left of it holds from there.
    cmd.a_lat_mps2 = command_for(plan_.first() * full_turn_);
    plan_ = plan_.next();
    return cmd;
  }
  // No plan held (the start broke the model): any action that gains one.
  for (const double rec : {full_turn_, -full_turn_, 0.0}) {
    if (passes(rec, found)) {
      plan_ = found;
      cmd.a_lat_mps2 = command_for(rec);
      return cmd;
    }
  }
  --overrides_;  // nothing better known: the pilot's command flies
  return cmd;
}

}  // namespace arcpilot::sil
