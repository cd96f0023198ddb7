#include "arcpilot/sil/map_shield.hpp"

#include <algorithm>
#include <cmath>

#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/kinematics.hpp"
#include "arcpilot/world/world_config.hpp"

namespace arcpilot::sil {

ClearanceGrid::ClearanceGrid(const world::Layout& layout, double cell_m)
    : layout_(layout), cell_(cell_m), n_(static_cast<int>(std::ceil(layout.size / cell_m)) + 1) {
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

void RayEvidence::observe(const fw::SensorSet& s, const world::UavState& u) {
  const world::Vec2 here{u.x, u.y};
  std::erase_if(segs_,
                [&](const Seg& g) { return world::norm(g.a - here) > keep_ && world::norm(g.b - here) > keep_; });
  std::array<world::Vec2, arch::kRays> hit{};
  std::array<bool, arch::kRays> is_hit{};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    const double d = static_cast<double>(s.ranges_m[i]);
    is_hit[i] = d < static_cast<double>(fw::FlightParams{}.ray_range_m) - 1e-3;  // d_max: nothing hit
    const double b = static_cast<double>(s.psi_rad) + cfg::ray_angle(i);
    hit[i] = here + d * world::Vec2{std::cos(b), std::sin(b)};
  }
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    if (!is_hit[i]) continue;
    const bool left = i + 1 < arch::kRays && is_hit[i + 1] && world::norm(hit[i + 1] - hit[i]) < join_;
    const bool right = i > 0 && is_hit[i - 1] && world::norm(hit[i - 1] - hit[i]) < join_;
    if (left) segs_.push_back({hit[i], hit[i + 1]});
    if (!left && !right) segs_.push_back({hit[i], hit[i]});
  }
}

double RayEvidence::lower_bound(world::Vec2 p) const {
  double best = 1e9;
  for (const Seg& g : segs_) {
    const world::Vec2 ab = g.b - g.a;
    const double len2 = world::dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(world::dot(p - g.a, ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, world::norm(p - (g.a + t * ab)));
  }
  return best;
}

SeenGrid::SeenGrid(double size_m, double fan_shrink, double cap_m)
    : n_(static_cast<int>(std::ceil(size_m)) + 1), fan_(fan_shrink), cap_(cap_m) {
  cell_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), kUnknown);
}

void SeenGrid::reset() {
  std::fill(cell_.begin(), cell_.end(), kUnknown);
  have_prev_ = false;
}

void SeenGrid::mark(world::Vec2 p, std::uint8_t v) {
  const int i = static_cast<int>(std::floor(p.x)), j = static_cast<int>(std::floor(p.y));
  if (i < 0 || j < 0 || i >= n_ || j >= n_) return;
  std::uint8_t& c = cell_[static_cast<std::size_t>(j) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(i)];
  if (c != kHit) c = v;
}

void SeenGrid::fill(world::Vec2 a, world::Vec2 b, world::Vec2 c, world::Vec2 d) {
  // a-b and d-c are the long sides (rays); sampled finer than a cell both ways.
  const double along = std::max(world::norm(b - a), world::norm(c - d));
  const double across = std::max(world::norm(d - a), world::norm(c - b));
  const int na = std::max(1, static_cast<int>(std::ceil(along / 0.4)));
  const int nc = std::max(1, static_cast<int>(std::ceil(across / 0.4)));
  for (int k = 0; k <= nc; ++k) {
    const double v = static_cast<double>(k) / nc;
    const world::Vec2 p0 = a + v * (d - a), p1 = b + v * (c - b);
    for (int m = 0; m <= na; ++m) mark(p0 + (static_cast<double>(m) / na) * (p1 - p0), kFree);
  }
}

void SeenGrid::observe(const fw::SensorSet& s, const world::UavState& u) {
  const world::Vec2 here{u.x, u.y};
  const double dmax = static_cast<double>(fw::FlightParams{}.ray_range_m);
  std::array<world::Vec2, arch::kRays> e{}, dir{};
  std::array<double, arch::kRays> d{};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    d[i] = std::min(static_cast<double>(s.ranges_m[i]), dmax);
    const double b = static_cast<double>(s.psi_rad) + cfg::ray_angle(i);
    dir[i] = {std::cos(b), std::sin(b)};
    e[i] = here + d[i] * dir[i];
  }
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    fill(here, e[i], e[i], here);
    // The strip to the same ray a tick earlier, out to the shorter of the two: past
    // that, one of them ended on a surface that may reach across.
    if (have_prev_) {
      const double m = std::min(d[i], prev_d_[i]);
      fill(prev_p_, prev_p_ + m * prev_dir_[i], here + m * dir[i], here);
    }
    if (fan_ > 0 && i + 1 < arch::kRays) {
      const double r = fan_ * std::min(d[i], d[i + 1]);
      fill(here, here + r * dir[i], here + r * dir[i + 1], here);
    }
  }
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    if (d[i] < dmax - 1e-3) {
      const std::size_t k = static_cast<std::size_t>(std::floor(e[i].y)) * static_cast<std::size_t>(n_) +
                            static_cast<std::size_t>(std::floor(e[i].x));
      if (e[i].x >= 0 && e[i].y >= 0 && k < cell_.size()) cell_[k] = kHit;
    }
  }
  have_prev_ = true;
  prev_p_ = here;
  prev_d_ = d;
  prev_dir_ = dir;
}

double SeenGrid::nearest_unfree(world::Vec2 p, double radius, double enough) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return -1;
  const int r = static_cast<int>(std::ceil(radius)) + 1;
  const int ci = static_cast<int>(std::floor(p.x)), cj = static_cast<int>(std::floor(p.y));
  double best = radius;
  for (int j = cj - r; j <= cj + r; ++j) {
    for (int i = ci - r; i <= ci + r; ++i) {
      const bool inside = i >= 0 && j >= 0 && i < n_ && j < n_;
      if (inside &&
          cell_[static_cast<std::size_t>(j) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(i)] == kFree)
        continue;
      // Distance from p to the cell's square.
      const double dx = std::max({static_cast<double>(i) - p.x, 0.0, p.x - static_cast<double>(i + 1)});
      const double dy = std::max({static_cast<double>(j) - p.y, 0.0, p.y - static_cast<double>(j + 1)});
      best = std::min(best, std::sqrt(dx * dx + dy * dy));
      if (best < enough) return best;
    }
  }
  return best;
}

bool SeenGrid::clear_by(world::Vec2 p, double need) const { return nearest_unfree(p, need, need) >= need; }

double SeenGrid::lower_bound(world::Vec2 p) const { return nearest_unfree(p, cap_, -1); }

namespace {
constexpr int kLadder = 9;  // recovery actions a_n = -1, -0.75, ..., 1
double ladder_an(int k) { return -1.0 + 0.25 * k; }

std::unique_ptr<ShieldMap> make_map(const world::Layout& layout, const MapShieldOptions& o) {
  if (o.map == ShieldMapKind::kRays) return std::make_unique<RayEvidence>(o.join_m, o.keep_m);
  if (o.map == ShieldMapKind::kSeen)
    return std::make_unique<SeenGrid>(layout.size, o.fan_shrink, world::kDMin1 + o.margin_m + 1.0);
  return std::make_unique<ClearanceGrid>(layout, o.grid_cell_m);
}
}  // namespace

bool ClearanceGrid::clear_by(world::Vec2 p, double need) const {
  const double lb = lower_bound(p);
  if (lb >= need) return true;
  if (lb < 0 || lb + std::sqrt(2.0) * cell_ < need) return false;
  return world::clearance(layout_, p) >= need;
}

MapShield::MapShield(FlightComputer& pilot, const world::Layout& layout, const Dynamics& dyn,
                     const MapShieldOptions& opt)
    : pilot_(pilot), dyn_(dyn), opt_(opt), map_(make_map(layout, opt)), need_(world::kDMin1 + opt.margin_m) {
  full_lat_ = through_codec(fw::lat_acc_from_action(1.0f, fp_));
  full_turn_ = static_cast<double>(fw::heading_change_from_lat_acc(full_lat_, fp_));
  sagitta_ = cfg::kSpeed * cfg::kDt / full_turn_ * (1 - std::cos(0.5 * full_turn_));
}

float MapShield::command_for(double heading_change) const {
  if (heading_change == 0) return 0.0f;
  return heading_change > 0 ? full_lat_ : -full_lat_;
}

bool MapShield::chord_clear(world::Vec2 a, world::Vec2 b) const {
  const double len = world::norm(b - a);
  const int k = std::max(1, static_cast<int>(std::ceil(len / opt_.grid_cell_m)));
  // Every point of the chord is this close to a sample; an arc's bulge adds its sagitta.
  const double half_gap = 0.5 * len / k + (opt_.arc_model ? sagitta_ : 0.0);
  for (int i = 0; i <= k; ++i) {
    const double t = static_cast<double>(i) / k;
    if (!map_->clear_by(a + t * (b - a), need_ + half_gap)) return false;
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

world::UavState MapShield::advance(const world::UavState& s, double a) const {
  if (!opt_.arc_model) return world::kinematic_step(s, a);
  // A constant lateral acceleration through the tick: an arc, whose chord points
  // half the turn on and is shorter than the arc by sinc(a/2).
  const double step = cfg::kSpeed * cfg::kDt;
  const double half = 0.5 * a;
  const double chord = std::abs(half) > 1e-12 ? step * std::sin(half) / half : step;
  return {s.x + chord * std::cos(s.psi + half), s.y + chord * std::sin(s.psi + half), world::wrap_angle(s.psi + a)};
}

bool MapShield::orbit_clear(const world::UavState& s, int side) const {
  const double step = cfg::kSpeed * cfg::kDt;
  world::Vec2 centre;
  double reach = 0;
  if (opt_.arc_model) {
    // The airframe's full turn is a circle through s, tangent to the heading.
    const double r = step / full_turn_;
    const double n = s.psi + side * 0.5 * cfg::kPi;
    centre = {s.x + r * std::cos(n), s.y + r * std::sin(n)};
    reach = r;
  } else {
    // s is a vertex of the full-turn polygon; all its vertices lie on one circle
    // (closed or not), so a clear disc around the centre clears it for ever.
    const double apothem = 0.5 * step / std::tan(0.5 * full_turn_);
    reach = 0.5 * step / std::sin(0.5 * full_turn_);
    const double h = s.psi + side * full_turn_;
    const world::Vec2 mid{s.x + 0.5 * step * std::cos(h), s.y + 0.5 * step * std::sin(h)};
    const double n = h + side * 0.5 * cfg::kPi;
    centre = {mid.x + apothem * std::cos(n), mid.y + apothem * std::sin(n)};
  }
  if (map_->far_lookups()) return map_->clear_by(centre, reach + need_);
  // One lap, chord by chord (a lap of 40 closes to within rounding).
  world::UavState q = s;
  for (int k = 0; k <= 40; ++k) {
    const world::UavState next = advance(q, side * full_turn_);
    if (!chord_clear({q.x, q.y}, {next.x, next.y})) return false;
    q = next;
  }
  return true;
}

EscapePlan MapShield::find_straight_plan(world::UavState s, int prefer) const {
  const int first = prefer < 0 ? -1 : 1;
  for (std::uint32_t j = 0; j <= opt_.straight_max; ++j) {
    for (const int side : {first, -first}) {
      if (orbit_clear(s, side)) return {0, 0, j, side};
    }
    const world::UavState next = advance(s, 0.0);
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
      const world::UavState next = advance(s, ts * full_turn_);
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
  if (new_episode) map_->reset();
  map_->observe(sensors, s);
  if (new_episode) overrides_ = 0;
  overrides_before_ = overrides_;
  if (new_episode) {
    plan_ = find_plan(s, 0);
    start_unprotected_ = !plan_.valid();
  }
  // The candidate flies when its chord is clear and a plan is clear after it.
  const auto passes = [&](double a, EscapePlan& found) {
    if (!std::isfinite(a)) return false;
    const world::UavState next = advance(s, a);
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
  if (opt_.nearest) {
    // The action nearest the pilot's that keeps a plan (minimal intervention).
    const double want = std::isfinite(cmd.a_lat_mps2) ? a / full_turn_ : 0.0;
    std::array<int, kLadder> order{};
    for (int k = 0; k < kLadder; ++k) order[static_cast<std::size_t>(k)] = k;
    // Ties go to the lower a_n, so the order is the same with any sort.
    std::sort(order.begin(), order.end(), [&](int x, int y) {
      const double dx = std::abs(ladder_an(x) - want), dy = std::abs(ladder_an(y) - want);
      return dx < dy || (dx == dy && x < y);
    });
    for (const int k : order) {
      const float lat = through_codec(fw::lat_acc_from_action(static_cast<float>(ladder_an(k)), fp_));
      if (passes(static_cast<double>(fw::heading_change_from_lat_acc(lat, fp_)), found)) {
        plan_ = found;
        cmd.a_lat_mps2 = lat;
        return cmd;
      }
    }
  }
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
  // Nothing better known: the pilot's command flies, unless it is no command at all.
  if (std::isfinite(cmd.a_lat_mps2)) {
    --overrides_;
  } else {
    cmd.a_lat_mps2 = 0.0f;
  }
  return cmd;
}

}  // namespace arcpilot::sil
