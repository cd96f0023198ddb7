#include "arcpilot/fw/orbit_tracker.hpp"

#include <cmath>

#include "arcpilot/fw/det_math.hpp"
#include "arcpilot/fw/observation.hpp"

namespace arcpilot::fw {
namespace {

constexpr float kPi = static_cast<float>(cfg::kPi);

constexpr bool ascending(const auto& v) {
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (v[i] <= v[i - 1]) return false;
  }
  return true;
}
static_assert(ascending(cfg::kRuleStraightTicks), "passes_later stops at the first plan beyond the look-ahead");

float clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

using Vec = OrbitTracker::Vec;
Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y}; }
Vec operator+(Vec a, Vec b) { return {a.x + b.x, a.y + b.y}; }
Vec operator*(float k, Vec a) { return {k * a.x, k * a.y}; }
float dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y; }
float cross(Vec a, Vec b) { return a.x * b.y - a.y * b.x; }
float norm2(Vec a) { return dot(a, a); }

float point_segment_distance2(Vec p, Vec a, Vec b) {
  const Vec ab = b - a;
  const float len2 = norm2(ab);
  const float t = len2 > 0.0f ? clamp(dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
  return norm2(p - (a + t * ab));
}

float point_segment_distance(Vec p, Vec a, Vec b) { return std::sqrt(point_segment_distance2(p, a, b)); }

// The box tests below only skip what surely passes: a box gap beyond a limit plus
// this slack (m) keeps the exact distance beyond the limit whatever the rounding.
constexpr float kSlack = 0.5f;

float lo(float a, float b) { return a < b ? a : b; }
float hi(float a, float b) { return a < b ? b : a; }

// Squared gap between the boxes [ax0, ax1] x [ay0, ay1] and [bx0, bx1] x [by0, by1].
float box_gap2(float ax0, float ax1, float ay0, float ay1, float bx0, float bx1, float by0, float by1) {
  const float gx = hi(hi(bx0 - ax1, ax0 - bx1), 0.0f);
  const float gy = hi(hi(by0 - ay1, ay0 - by1), 0.0f);
  return gx * gx + gy * gy;
}

// point_segment_distance2(p, a, b) <= lim * lim (lim2), the box test first.
bool within(Vec p, Vec a, Vec b, float lim, float lim2) {
  const float s = lim + kSlack;
  if (p.x < lo(a.x, b.x) - s || p.x > hi(a.x, b.x) + s || p.y < lo(a.y, b.y) - s || p.y > hi(a.y, b.y) + s) {
    return false;
  }
  return point_segment_distance2(p, a, b) <= lim2;
}

bool crossing(Vec p, Vec q, Vec a, Vec b) {
  const float d1 = cross(q - p, a - p);
  const float d2 = cross(q - p, b - p);
  const float d3 = cross(b - a, p - a);
  const float d4 = cross(b - a, q - a);
  return ((d1 > 0.0f && d2 < 0.0f) || (d1 < 0.0f && d2 > 0.0f)) &&
         ((d3 > 0.0f && d4 < 0.0f) || (d3 < 0.0f && d4 > 0.0f));
}

// 0 when p-q and a-b cross; else the least of the four end-to-segment distances.
float segment_distance(Vec p, Vec q, Vec a, Vec b) {
  if (crossing(p, q, a, b)) return 0.0f;
  return std::fmin(std::fmin(point_segment_distance(p, a, b), point_segment_distance(q, a, b)),
                   std::fmin(point_segment_distance(a, p, q), point_segment_distance(b, p, q)));
}

// The arc airframe's heading change for action a: the limiter's a_lat = 2 V tan(a / 2) / dt
// held for the tick.
float turn_of(float a) { return 2.0f * det::tan(0.5f * a); }

// The ray body angles in float, folded at compile time (cfg::ray_angle at run
// time would be soft double on the Cortex-M4F).
constexpr std::array<float, arch::kRays> kRayAngle = [] {
  std::array<float, arch::kRays> a{};
  for (std::size_t i = 0; i < arch::kRays; ++i) a[i] = static_cast<float>(cfg::ray_angle(i));
  return a;
}();

// The fixed actions a_n = -1 .. +1.
float candidate(std::size_t k) {
  return -1.0f + 2.0f * static_cast<float>(k) / static_cast<float>(arch::kTrackCandidates - 1);
}

}  // namespace

const char* flight_mode_name(FlightMode m) { return m == FlightMode::kTrack ? "TRACK" : "APPROACH"; }

FlightMode FlightModeSwitch::update(float d0_m) {
  if (mode_ == FlightMode::kApproach && d0_m <= static_cast<float>(cfg::kCaptureRadius)) {
    mode_ = FlightMode::kTrack;
  } else if (mode_ == FlightMode::kTrack && d0_m > static_cast<float>(cfg::kTrackRelease)) {
    mode_ = FlightMode::kApproach;
  }
  return mode_;
}

void OrbitTracker::configure(const FlightParams& p) {
  p_ = p;
  step_m_ = p.speed_mps * p.dt_s;
  apothem_m_ = 0.5f * step_m_ / det::tan(0.5f * p.action_max_rad);
  circum_m_ = 0.5f * step_m_ / det::sin(0.5f * p.action_max_rad);
  // The chord stays within V dt of here, an orbit within 2 R: beyond both (and the
  // clearances, with slack) a surface cannot fail a check.
  const float chord = hi(static_cast<float>(cfg::kTrackChordClear), p.shield_chord_clear_m);
  const float orbit = hi(static_cast<float>(cfg::kTrackOrbitClear), p.shield_orbit_clear_m);
  const float reach = hi(step_m_ + chord, 2.0f * circum_m_ + orbit) + 2.0f * kSlack;
  reach2_ = reach * reach;
  const float later = reach + step_m_ * static_cast<float>(p.shield_lookahead_ticks);
  later_reach2_ = later * later;
  reset();
}

void OrbitTracker::reset() {
  side_ = 0;
  detour_ = 0;
  hits_n_ = 0;
  have_prev_ = false;
  model_ = kKinematic;
  vx_.fill(0.0f);
  vy_.fill(0.0f);
  err_.fill(0.0f);
}

void OrbitTracker::remember_hits(const SensorSet& s, bool continuous, Vec move) {
  if (!continuous) hits_n_ = 0;
  // The memory is kept relative to the UAV: this tick's move shifts it back, and
  // what no escape orbit from here can reach is forgotten.
  const Vec here{0.0f, 0.0f};
  const float keep = static_cast<float>(cfg::kTrackKeep);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < hits_n_; ++i) {
    const Seg g{hits_[i].a - move, hits_[i].b - move};
    const float d2 = point_segment_distance2(here, g.a, g.b);
    if (d2 <= keep * keep) {
      near2_[kept] = d2;
      hits_[kept++] = g;
    }
  }
  hits_n_ = kept;
  std::array<Vec, arch::kRays> at{};
  std::array<bool, arch::kRays> hit{};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    hit[i] = s.ranges_m[i] < p_.ray_range_m;
    if (!hit[i]) continue;  // a ray that saw nothing has no point
    const float b = s.psi_rad + kRayAngle[i];
    at[i] = {s.ranges_m[i] * det::cos(b), s.ranges_m[i] * det::sin(b)};
  }
  // Two neighbouring hits close together are one surface (a wall, an obstacle's
  // face): the segment between them stands for the part no ray sampled.
  const float join2 = static_cast<float>(cfg::kTrackJoin * cfg::kTrackJoin);
  std::array<bool, arch::kRays> used{};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    if (!hit[i]) continue;
    const bool join = i + 1 < arch::kRays && hit[i + 1] && norm2(at[i + 1] - at[i]) <= join2;
    if (join) {
      push({at[i], at[i + 1]});
      used[i] = used[i + 1] = true;
    } else if (!used[i]) {
      push({at[i], at[i]});
    }
  }
}

void OrbitTracker::push(const Seg& g) {
  // Flying past the same surface sees it again: a near copy adds nothing.
  const float merge2 = static_cast<float>(cfg::kTrackMerge * cfg::kTrackMerge);
  const Vec here{0.0f, 0.0f};
  std::size_t farthest = 0;
  float far_d2 = -1.0f;
  const float merge = static_cast<float>(cfg::kTrackMerge);
  // A copy lies within merge of both ends, so it is no farther from here than the
  // nearer end plus merge: beyond that (with slack) no within() can hold.
  const float copy = std::sqrt(std::fmin(norm2(g.a), norm2(g.b))) + merge + kSlack;
  const float copy2 = copy * copy;
  for (std::size_t i = 0; i < hits_n_; ++i) {
    const Seg& h = hits_[i];
    const float d2 = near2_[i];
    if (d2 <= copy2 && within(g.a, h.a, h.b, merge, merge2) && within(g.b, h.a, h.b, merge, merge2)) return;
    if (d2 > far_d2) {
      far_d2 = d2;
      farthest = i;
    }
  }
  const float g_d2 = point_segment_distance2(here, g.a, g.b);
  if (hits_n_ < arch::kTrackHits) {
    near2_[hits_n_] = g_d2;
    hits_[hits_n_++] = g;
  } else if (g_d2 < far_d2) {
    near2_[farthest] = g_d2;
    hits_[farthest] = g;  // full: the farthest gives way to a nearer one
  }
}

OrbitTracker::Tick OrbitTracker::tick_after(float psi, float a) const {
  // The full-turn orbits from the state after the tick lie in the annulus rho..R
  // around their centres, base +- rho n'. Eq. 14: a straight move along psi + a,
  // base (s/2) u'. The arc model: the arc's chord (it bulges s delta / 8 < 0.1 m),
  // base its end.
  const float step = p_.speed_mps * p_.dt_s;
  const float delta = model_ == kArc ? turn_of(a) : a;
  const float h = psi + delta;
  Tick t;
  t.u = {det::cos(h), det::sin(h)};
  t.n = {-t.u.y, t.u.x};
  if (model_ == kArc) {
    t.end = std::fabs(delta) < 1e-4f ? step * t.u : (step / delta) * Vec{-t.n.x - det::sin(psi), det::cos(psi) - t.n.y};
    t.base = t.end;
  } else {
    t.end = step * t.u;
    t.base = (0.5f * step) * t.u;
  }
  return t;
}

OrbitTracker::Check OrbitTracker::passes(float psi, float a, const Near& near, Killers& kill, bool rule) const {
  // The tick's move 0 -> end, and the full-turn orbits from the state after it.
  const Tick t = tick_after(psi, a);
  const Vec end = t.end;
  const Vec left = t.base + apothem_m_ * t.n;
  const Vec right = t.base - apothem_m_ * t.n;
  const float need_chord = rule ? p_.shield_chord_clear_m : static_cast<float>(cfg::kTrackChordClear);
  const float need_orbit = rule ? p_.shield_orbit_clear_m : static_cast<float>(cfg::kTrackOrbitClear);
  // Box gaps beyond these (squared) pass the chord and the orbit checks.
  const float chord_skip = need_chord + kSlack;
  const float orbit_skip = circum_m_ + need_orbit + kSlack;
  const float cx0 = lo(0.0f, end.x), cx1 = hi(0.0f, end.x), cy0 = lo(0.0f, end.y), cy1 = hi(0.0f, end.y);
  bool left_ok = true;
  bool right_ok = true;
  // The result is an AND over the surfaces, so any order gives it: the ones that
  // failed a neighbouring heading first (they usually fail this one too), then all.
  for (std::size_t j = 0; j < kill.size() + near.n && (left_ok || right_ok); ++j) {
    const std::size_t i = j < kill.size() ? kill[j] : near.i[j - kill.size()];
    if (i >= hits_n_) continue;  // no such killer yet
    const Seg& g = hits_[i];
    const float gx0 = lo(g.a.x, g.b.x), gx1 = hi(g.a.x, g.b.x), gy0 = lo(g.a.y, g.b.y), gy1 = hi(g.a.y, g.b.y);
    if (box_gap2(cx0, cx1, cy0, cy1, gx0, gx1, gy0, gy1) > chord_skip * chord_skip) {
      if (crossing({0.0f, 0.0f}, end, g.a, g.b)) {
        kill[0] = static_cast<std::uint8_t>(i);
        return Check::kChord;
      }
    } else if (segment_distance({0.0f, 0.0f}, end, g.a, g.b) < need_chord) {
      kill[0] = static_cast<std::uint8_t>(i);
      return Check::kChord;
    }
    if (left_ok && box_gap2(left.x, left.x, left.y, left.y, gx0, gx1, gy0, gy1) <= orbit_skip * orbit_skip) {
      left_ok = annulus_clearance(left, g) >= need_orbit;
      if (!left_ok) kill[1] = static_cast<std::uint8_t>(i);
    }
    if (right_ok && box_gap2(right.x, right.x, right.y, right.y, gx0, gx1, gy0, gy1) <= orbit_skip * orbit_skip) {
      right_ok = annulus_clearance(right, g) >= need_orbit;
      if (!right_ok) kill[2] = static_cast<std::uint8_t>(i);
    }
  }
  return left_ok || right_ok ? Check::kClear : Check::kOrbit;
}

bool OrbitTracker::passes_later(float psi, float a, const Near& near) const {
  // The tick as in passes(), then k straight ticks along the new heading: the
  // orbit centres shift by k V dt u'.
  const float step = p_.speed_mps * p_.dt_s;
  const Tick t = tick_after(psi, a);
  const Vec end = t.end;
  const float need_chord = p_.shield_chord_clear_m;
  const float need_orbit = p_.shield_orbit_clear_m;
  // Box gaps beyond these pass, as in passes(). The tick's own move 0 -> end is
  // checked again: passes() stops at the first surface that leaves no orbit, so
  // it may not have seen them all.
  const float cx0 = lo(0.0f, end.x), cx1 = hi(0.0f, end.x), cy0 = lo(0.0f, end.y), cy1 = hi(0.0f, end.y);
  const float chord_skip2 = (need_chord + kSlack) * (need_chord + kSlack);
  const float orbit_skip2 = (circum_m_ + need_orbit + kSlack) * (circum_m_ + need_orbit + kSlack);
  for (const std::uint8_t k : cfg::kRuleStraightTicks) {
    if (k > p_.shield_lookahead_ticks) break;  // ascending: the rest look further still
    const Vec shift = (step * static_cast<float>(k)) * t.u;
    const Vec stop = end + shift;
    const Vec left = t.base + shift + apothem_m_ * t.n;
    const Vec right = t.base + shift - apothem_m_ * t.n;
    const float sx0 = lo(end.x, stop.x), sx1 = hi(end.x, stop.x), sy0 = lo(end.y, stop.y), sy1 = hi(end.y, stop.y);
    bool clear = true;
    bool left_ok = true;
    bool right_ok = true;
    for (std::size_t j = 0; j < near.n && clear && (left_ok || right_ok); ++j) {
      const Seg& g = hits_[near.i[j]];
      const float gx0 = lo(g.a.x, g.b.x), gx1 = hi(g.a.x, g.b.x), gy0 = lo(g.a.y, g.b.y), gy1 = hi(g.a.y, g.b.y);
      if (box_gap2(cx0, cx1, cy0, cy1, gx0, gx1, gy0, gy1) <= chord_skip2) {
        clear = segment_distance({0.0f, 0.0f}, end, g.a, g.b) >= need_chord;
      }
      if (clear && box_gap2(sx0, sx1, sy0, sy1, gx0, gx1, gy0, gy1) <= chord_skip2) {
        clear = segment_distance(end, stop, g.a, g.b) >= need_chord;
      }
      if (left_ok && box_gap2(left.x, left.x, left.y, left.y, gx0, gx1, gy0, gy1) <= orbit_skip2) {
        left_ok = annulus_clearance(left, g) >= need_orbit;
      }
      if (right_ok && box_gap2(right.x, right.x, right.y, right.y, gx0, gx1, gy0, gy1) <= orbit_skip2) {
        right_ok = annulus_clearance(right, g) >= need_orbit;
      }
    }
    if (clear && (left_ok || right_ok)) return true;
    // A longer run's straight path holds this one's: blocked here, blocked there.
    if (!clear) return false;
  }
  return false;
}

float OrbitTracker::annulus_clearance(Vec c, const Seg& g) const {
  const float near = point_segment_distance(c, g.a, g.b);
  const float far = std::sqrt(std::fmax(norm2(g.a - c), norm2(g.b - c)));
  if (near >= circum_m_) return near - circum_m_;
  if (far <= apothem_m_) return apothem_m_ - far;
  return -std::fmin(circum_m_ - near, far - apothem_m_);  // inside the annulus: how deep
}

void OrbitTracker::observe(const SensorSet& s) {
  const bool continuous = have_prev_ && s.tick == prev_tick_ + 1u;
  const float cos_psi = det::cos(s.psi_rad);
  const float sin_psi = det::sin(s.psi_rad);
  const float rx = s.d0_m * det::cos(s.chi_rad);
  const float ry = s.d0_m * det::sin(s.chi_rad);
  // Target motion: its displacement is the change of its relative position plus the
  // UAV's own move since the previous tick: along this tick's heading (eq. 14), or
  // the chord of the arc from the previous heading to this one.
  if (continuous) {
    const float moved = s.speed_mps * p_.dt_s;
    const float turn = wrap_angle(s.psi_rad - prev_psi_);
    std::array<Vec, 2> move{};
    move[kKinematic] = {moved * cos_psi, moved * sin_psi};
    if (std::fabs(turn) < 1e-4f) {
      move[kArc] = move[kKinematic];
    } else {
      const float r = moved / turn;  // signed turn radius
      move[kArc] = {r * (sin_psi - det::sin(prev_psi_)), r * (det::cos(prev_psi_) - cos_psi)};
    }
    const float g = static_cast<float>(cfg::kTrackVelocityGain);
    const float forget = static_cast<float>(cfg::kTrackModelForget);
    const float vmax = static_cast<float>(cfg::kTrackTargetSpeedMax);
    for (std::size_t m = 0; m < 2; ++m) {
      const float ex = (rx - prev_rx_ + move[m].x) / p_.dt_s - vx_[m];
      const float ey = (ry - prev_ry_ + move[m].y) / p_.dt_s - vy_[m];
      err_[m] = forget * err_[m] + (1.0f - forget) * (ex * ex + ey * ey);
      vx_[m] += g * ex;
      vy_[m] += g * ey;
      const float v = std::sqrt(vx_[m] * vx_[m] + vy_[m] * vy_[m]);
      if (v > vmax) {
        vx_[m] *= vmax / v;
        vy_[m] *= vmax / v;
      }
    }
    // Hysteresis: a target's bounce jolts both estimates alike and must not flip it.
    const float h = static_cast<float>(cfg::kTrackModelSwitch);
    if (err_[kArc] < h * err_[kKinematic]) model_ = kArc;
    if (err_[kKinematic] < h * err_[kArc]) model_ = kKinematic;
    remember_hits(s, true, move[model_]);
  } else {
    remember_hits(s, false, {});
  }
  have_prev_ = true;
  prev_psi_ = s.psi_rad;
  prev_tick_ = s.tick;
  prev_rx_ = rx;
  prev_ry_ = ry;
}

TrackCommand OrbitTracker::act(const SensorSet& s) {
  if (side_ == 0) side_ = wrap_angle(s.chi_rad - s.psi_rad) >= 0.0f ? 1 : -1;
  const float want = desired(s.psi_rad, prev_rx_ + vx_[model_] * p_.dt_s, prev_ry_ + vy_[model_] * p_.dt_s);
  return guarded(s, want, false);
}

TrackCommand OrbitTracker::approach(const SensorSet& s) { return guarded(s, approach_heading(s), true); }

float OrbitTracker::approach_heading(const SensorSet& s) {
  const float amax = p_.action_max_rad;
  const float goal = wrap_angle(s.chi_rad - s.psi_rad);  // the target's body angle
  const float half = 0.5f * kPi;
  if (std::fabs(goal) > half) {
    // Behind: turn toward it the short way.
    return goal >= 0.0f ? amax : -amax;
  }
  // A direction is open when the ranges reach the target or cfg::kRuleOpen. The
  // target's own direction reads the nearer of the two rays around it.
  const float need = std::fmin(s.d0_m, static_cast<float>(cfg::kRuleOpen));
  const float fan = kRayAngle[1] - kRayAngle[0];
  const float pos = (goal + half) / fan;  // in [0, kRays - 1]
  const std::size_t i0 = pos >= static_cast<float>(arch::kRays - 1) ? arch::kRays - 2 : static_cast<std::size_t>(pos);
  if (std::fmin(s.ranges_m[i0], s.ranges_m[i0 + 1]) >= need) {
    detour_ = 0;
    return clamp(goal, -amax, amax);
  }
  // Else the open ray nearest the target's direction (ties: the detour's side).
  float best = 0.0f;
  float best_gap = -1.0f;
  int best_side = 0;
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    if (!(s.ranges_m[i] >= need)) continue;
    const float beta = kRayAngle[i];
    const float gap = std::fabs(beta - goal);
    const int side = beta >= goal ? 1 : -1;
    if (best_gap < 0.0f || gap < best_gap - 1e-6f || (gap <= best_gap + 1e-6f && side == detour_)) {
      best = beta;
      best_gap = gap;
      best_side = side;
    }
  }
  if (best_gap < 0.0f) {
    // Nothing open: the longest range (ties: the detour's side, else the left).
    float far = -1.0f;
    for (std::size_t i = 0; i < arch::kRays; ++i) {
      const float beta = kRayAngle[i];
      const int side = beta >= 0.0f ? 1 : -1;
      if (s.ranges_m[i] > far || (s.ranges_m[i] >= far && side == detour_)) {
        far = s.ranges_m[i];
        best = beta;
        best_side = side;
      }
    }
  }
  detour_ = best_side;
  return clamp(best, -amax, amax);
}

void OrbitTracker::within_reach(bool later, Near& near, Near& far) const {
  for (std::size_t i = 0; i < hits_n_; ++i) {
    if (near2_[i] <= reach2_) near.i[near.n++] = static_cast<std::uint8_t>(i);
    if (later && near2_[i] <= later_reach2_) far.i[far.n++] = static_cast<std::uint8_t>(i);
  }
}

Refusal OrbitTracker::refusal(const SensorSet& s, float a_n) {
  if (!std::isfinite(a_n)) return Refusal::kNonFinite;
  Near near;
  Near far;
  within_reach(true, near, far);
  Killers kill;
  kill.fill(static_cast<std::uint8_t>(arch::kTrackHits));
  const float a = clamp(a_n, -1.0f, 1.0f) * p_.action_max_rad;
  const Check c = passes(s.psi_rad, a, near, kill, true);
  if (c == Check::kClear) return Refusal::kNone;
  if (c == Check::kChord) return Refusal::kChord;  // the longer plans share that move
  return passes_later(s.psi_rad, a, far) ? Refusal::kNone : Refusal::kNoEscape;
}

TrackCommand OrbitTracker::guarded(const SensorSet& s, float want, bool rule) {
  // Once per tick: the surfaces within reach of any check of passes() (and of passes_later()).
  Near near;
  Near far;
  within_reach(rule, near, far);
  Killers kill;
  kill.fill(static_cast<std::uint8_t>(arch::kTrackHits));
  const auto ok = [&](float a) {
    const Check c = passes(s.psi_rad, a, near, kill, rule);
    return c == Check::kClear || (rule && c == Check::kOrbit && passes_later(s.psi_rad, a, far));
  };
  // The wanted action if it keeps an escape orbit clear of the remembered surfaces,
  // else the nearest of the fixed actions that does.
  if (ok(want)) return {want / p_.action_max_rad, true};
  // Nearest first (ties: the lower k), so the first that passes is the answer.
  const float gap_max = 3.0f * p_.action_max_rad;
  std::array<float, arch::kTrackCandidates> gap{};
  std::array<std::size_t, arch::kTrackCandidates> order{};
  std::size_t n = 0;
  for (std::size_t k = 0; k < arch::kTrackCandidates; ++k) {
    const float g = std::fabs(candidate(k) * p_.action_max_rad - want);
    if (!(g < gap_max)) continue;
    std::size_t j = n++;
    for (; j > 0 && gap[j - 1] > g; --j) {
      gap[j] = gap[j - 1];
      order[j] = order[j - 1];
    }
    gap[j] = g;
    order[j] = k;
  }
  for (std::size_t j = 0; j < n; ++j) {
    const float a_n = candidate(order[j]);
    if (ok(a_n * p_.action_max_rad)) return {a_n, true};
  }
  return {escape(s, want), false};
}

float OrbitTracker::escape(const SensorSet& s, float want) const {
  // Away from the near rays: the side of the ranges' repulsion (eq. 20's weights), full turn.
  const float floor = static_cast<float>(cfg::kTrackEscapeNear);
  float lateral = 0.0f;
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    const float w = 1.0f / hi(s.ranges_m[i], floor) - 1.0f / p_.ray_range_m;
    lateral += w * det::sin(kRayAngle[i]);
  }
  if (lateral > 0.0f) return -1.0f;
  if (lateral < 0.0f) return 1.0f;
  return want >= 0.0f ? 1.0f : -1.0f;
}

float OrbitTracker::desired(float psi, float px, float py) const {
  // (px, py): where the target will be at the end of this tick, from here.
  const float d = std::sqrt(px * px + py * py);
  const float bearing = det::atan2(py, px);
  const float sg = static_cast<float>(side_);
  if (model_ == kArc) {
    float a = 0.0f;
    if (arc_lock(psi, px, py, a)) return a;
  }
  // Lock: the action whose full-turn orbit (centre R away, at body angle
  // a + side (pi/2 - a_max/2)) is centred on the target, when one is in range.
  const float lock = wrap_angle(bearing - psi - sg * (0.5f * kPi - 0.5f * p_.action_max_rad));
  if (model_ == kKinematic && std::fabs(d - circum_m_) <= static_cast<float>(cfg::kTrackLockError) &&
      std::fabs(lock) <= p_.action_max_rad) {
    return lock;
  }
  const float off = d > apothem_m_ ? det::asin(apothem_m_ / d) : 0.5f * kPi;
  const float want = wrap_angle(bearing - sg * off);
  return clamp(wrap_angle(want - psi), -p_.action_max_rad, p_.action_max_rad);
}

bool OrbitTracker::arc_lock(float psi, float px, float py, float& a) const {
  // After action a the tick is an arc of curvature a_lat / V^2 (heading change
  // delta = 2 tan(a / 2), the limiter's a_lat over V dt), then the full turn on the
  // side is the rho-circle around c = p' + side rho n(psi + delta).
  const float step = p_.speed_mps * p_.dt_s;
  const float sg = static_cast<float>(side_);
  const float s0 = det::sin(psi);
  const float c0 = det::cos(psi);
  float best2 = -1.0f;
  for (std::size_t k = 0; k < cfg::kTrackLockSteps; ++k) {
    const float an = -1.0f + 2.0f * static_cast<float>(k) / static_cast<float>(cfg::kTrackLockSteps - 1);
    const float delta = turn_of(an * p_.action_max_rad);
    const float s1 = det::sin(psi + delta);
    const float c1 = det::cos(psi + delta);
    Vec end{step * c1, step * s1};
    if (std::fabs(delta) >= 1e-4f) {
      const float r = step / delta;
      end = {r * (s1 - s0), r * (c0 - c1)};
    }
    const Vec c{end.x - sg * apothem_m_ * s1, end.y + sg * apothem_m_ * c1};
    const float e2 = (c.x - px) * (c.x - px) + (c.y - py) * (c.y - py);
    if (best2 < 0.0f || e2 < best2) {
      best2 = e2;
      a = an * p_.action_max_rad;
    }
  }
  const float lim = static_cast<float>(cfg::kTrackLockError);
  return best2 <= lim * lim;
}

}  // namespace arcpilot::fw
