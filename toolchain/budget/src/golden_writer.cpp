#include "arcpilot/target/golden_writer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <span>

#include "arcpilot/fw/byte_order.hpp"
#include "arcpilot/fw/crc32.hpp"
#include "arcpilot/tools/rng.hpp"

namespace arcpilot::target {
namespace {

constexpr double kPi = cfg::kPi;

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

using fw::put_u16;
using fw::put_u32;

}  // namespace

std::vector<GoldenRecord> make_flight_sequence(std::uint64_t seed, std::size_t ticks) {
  tools::Rng rng(seed);
  std::vector<GoldenRecord> out;
  out.reserve(ticks);
  double psi = rng.uniform(-kPi, kPi), chi = rng.uniform(-kPi, kPi);
  double d0 = rng.uniform(100.0, 600.0);
  // One obstacle at a time drifting across the field of view.
  double obs_angle = rng.uniform(-kPi / 2, kPi / 2), obs_dist = rng.uniform(10.0, 60.0);
  const std::size_t rearm_at = ticks / 2;
  const std::size_t fault_at = ticks / 3;
  const std::size_t stale_run_at = (2 * ticks) / 3;  // 4 missing sets: FAILSAFE, then back
  for (std::size_t i = 0; i < ticks; ++i) {
    GoldenRecord r;
    r.set.tick = static_cast<std::uint32_t>(i + 1);
    if (i == rearm_at) {
      r.kind = golden::Kind::kRearm;
      out.push_back(r);
      continue;
    }
    psi = wrap(psi + rng.uniform(-kPi / 20, kPi / 20));
    chi = wrap(chi + 0.05 * rng.normal());
    d0 = std::clamp(d0 - 3.0 * std::cos(wrap(chi - psi)) + 0.5 * rng.normal(), 0.0, 800.0);
    obs_angle = wrap(obs_angle + 0.1 * rng.normal());
    obs_dist = obs_dist - 2.0 + 1.5 * rng.normal();
    if (obs_dist < 3.0 || obs_dist > 70.0) {
      obs_angle = rng.uniform(-kPi / 2, kPi / 2);
      obs_dist = rng.uniform(20.0, 70.0);
    }
    r.set.psi_rad = static_cast<float>(psi);
    r.set.speed_mps = static_cast<float>(3.0 + 0.05 * rng.normal());
    r.set.chi_rad = static_cast<float>(chi);
    r.set.d0_m = static_cast<float>(d0);
    for (std::size_t k = 0; k < arch::kRays; ++k) {
      const double beta = -kPi / 2 + static_cast<double>(k) * kPi / 8;
      const double off = std::abs(wrap(beta - obs_angle));
      double range = 50.0;
      if (off < 0.4) range = std::min(50.0, std::max(0.5, obs_dist / std::cos(off)));
      r.set.ranges_m[k] = static_cast<float>(range);
    }
    const bool dropped = (i >= stale_run_at && i < stale_run_at + 4) || rng.uniform() < 0.02;
    if (dropped) r.kind = golden::Kind::kStale;
    if (i == fault_at) r.set.ranges_m[4] = -1.0f;  // outside the physical range
    out.push_back(r);
  }
  return out;
}

namespace {

struct P {
  double x, y;
};
P operator-(P a, P b) { return {a.x - b.x, a.y - b.y}; }
double cross(P a, P b) { return a.x * b.y - a.y * b.x; }

// Distance along the unit ray o + t u to the segment a-b, or `none`.
double ray_segment(P o, P u, P a, P b, double none) {
  const P e = b - a, w = a - o;
  const double den = cross(u, e);
  if (std::abs(den) < 1e-12) return none;
  const double t = cross(w, e) / den, s = cross(w, u) / den;
  return t >= 0.0 && s >= 0.0 && s <= 1.0 ? t : none;
}

// Likewise to the circle around c of radius r (from inside: 0).
double ray_circle(P o, P u, P c, double r, double none) {
  const P w = c - o;
  const double along = w.x * u.x + w.y * u.y;
  const double off2 = w.x * w.x + w.y * w.y - along * along;
  if (w.x * w.x + w.y * w.y <= r * r) return 0.0;
  if (along < 0.0 || off2 > r * r) return none;
  return along - std::sqrt(r * r - off2);
}

}  // namespace

std::vector<GoldenRecord> make_track_sequence(std::uint64_t seed, std::size_t ticks, std::uint32_t first_tick) {
  tools::Rng rng(seed ^ 0x7472616b6bULL);
  std::vector<GoldenRecord> out;
  out.reserve(ticks + 1);
  GoldenRecord rearm;
  rearm.kind = golden::Kind::kRearm;
  rearm.set.tick = first_tick;
  out.push_back(rearm);
  // World frame around the target's start; two walls cut the capture orbit (R ~ 19 m).
  const double wall_y = rng.uniform(11.0, 15.0), wall_x = rng.uniform(-17.0, -13.0);
  const std::vector<std::pair<P, P>> walls = {{{-45.0, wall_y}, {45.0, wall_y}}, {{wall_x, -45.0}, {wall_x, 5.0}}};
  std::vector<std::pair<P, double>> posts;
  for (int k = 0; k < 14; ++k) {
    const double a = rng.uniform(-kPi, kPi), d = rng.uniform(22.0, 55.0);
    posts.push_back({{d * std::cos(a), d * std::sin(a)}, rng.uniform(1.0, 3.5)});
  }
  const double tgt_dir = rng.uniform(-kPi, kPi), tgt_speed = rng.uniform(0.1, 0.4);
  P tgt{0.0, 0.0};
  const double start = rng.uniform(-kPi, kPi);
  P uav{32.0 * std::cos(start), 32.0 * std::sin(start)};
  double psi = wrap(start + kPi + rng.uniform(-0.3, 0.3));
  const double side = rng.uniform() < 0.5 ? 1.0 : -1.0;
  const double turn_max = cfg::kActionMax;
  const double range_max = cfg::kRayRange;
  for (std::size_t i = 0; i < ticks; ++i) {
    GoldenRecord r;
    r.set.tick = first_tick + 1 + static_cast<std::uint32_t>(i);
    const double speed = cfg::kSpeed + 0.05 * rng.normal();
    // Steer along the tangent of a ~17 m circle round the target, at most a_max per tick.
    P rel = tgt - uav;
    double d0 = std::hypot(rel.x, rel.y), bearing = std::atan2(rel.y, rel.x);
    const double want = wrap(bearing - side * std::asin(std::min(1.0, 17.0 / std::max(d0, 1e-6))));
    const double turn = std::clamp(wrap(want - psi) + 0.05 * rng.normal(), -turn_max, turn_max);
    const double before = psi;
    psi = wrap(psi + turn);
    // The move into this record: in the first half as eq. 14 (along the new heading),
    // in the second on the arc of a real airframe (the tracker's two turn models).
    if (i < ticks / 2 || std::fabs(turn) < 1e-9) {
      uav = {uav.x + speed * cfg::kDt * std::cos(psi), uav.y + speed * cfg::kDt * std::sin(psi)};
    } else {
      const double rad = speed * cfg::kDt / turn;
      uav = {uav.x + rad * (std::sin(psi) - std::sin(before)), uav.y + rad * (std::cos(before) - std::cos(psi))};
    }
    tgt = {tgt.x + tgt_speed * cfg::kDt * std::cos(tgt_dir), tgt.y + tgt_speed * cfg::kDt * std::sin(tgt_dir)};
    rel = tgt - uav;
    d0 = std::hypot(rel.x, rel.y);
    bearing = std::atan2(rel.y, rel.x);
    r.set.psi_rad = static_cast<float>(psi);
    r.set.speed_mps = static_cast<float>(speed);
    r.set.chi_rad = static_cast<float>(bearing);
    r.set.d0_m = static_cast<float>(d0);
    for (std::size_t k = 0; k < arch::kRays; ++k) {
      const double beta = psi + cfg::ray_angle(k);
      const P u{std::cos(beta), std::sin(beta)};
      double range = range_max;
      for (const auto& [a, b] : walls) range = std::min(range, ray_segment(uav, u, a, b, range_max));
      for (const auto& [c, rad] : posts) range = std::min(range, ray_circle(uav, u, c, rad, range_max));
      r.set.ranges_m[k] = static_cast<float>(std::max(range, 0.5));
    }
    if (i == ticks / 2) r.kind = golden::Kind::kStale;  // one gap: the tracker's memory starts again
    out.push_back(r);
  }
  return out;
}

std::vector<GoldenRecord> make_budget_sequence(std::uint64_t seed, std::size_t ticks, std::size_t track_ticks) {
  auto out = make_flight_sequence(seed, ticks);
  if (track_ticks == 0) return out;
  const std::uint32_t next = out.empty() ? 1u : out.back().set.tick + 1u;
  const auto track = make_track_sequence(seed, track_ticks, next);
  out.insert(out.end(), track.begin(), track.end());
  return out;
}

std::vector<std::uint8_t> serialise_golden(const std::vector<GoldenRecord>& records) {
  using namespace golden;
  std::vector<std::uint8_t> b(kHeaderSize + records.size() * kRecordSize, 0);
  put_u32(b, kOffMagic, kMagic);
  put_u16(b, kOffVersion, kVersion);
  put_u16(b, kOffHeaderSize, static_cast<std::uint16_t>(kHeaderSize));
  put_u32(b, kOffCount, static_cast<std::uint32_t>(records.size()));
  put_u32(b, kOffRecordSize, static_cast<std::uint32_t>(kRecordSize));
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    const std::size_t base = kHeaderSize + i * kRecordSize;
    put_u32(b, base + kRecOffTick, r.set.tick);
    put_u32(b, base + kRecOffKind, static_cast<std::uint32_t>(r.kind));
    const float f[kRecFloats] = {r.set.psi_rad,     r.set.speed_mps,   r.set.chi_rad,     r.set.d0_m,
                                 r.set.ranges_m[0], r.set.ranges_m[1], r.set.ranges_m[2], r.set.ranges_m[3],
                                 r.set.ranges_m[4], r.set.ranges_m[5], r.set.ranges_m[6], r.set.ranges_m[7],
                                 r.set.ranges_m[8]};
    for (std::size_t k = 0; k < kRecFloats; ++k)
      put_u32(b, base + kRecOffFloats + 4 * k, std::bit_cast<std::uint32_t>(f[k]));
  }
  put_u32(b, kOffCrc, fw::crc32(std::span<const std::uint8_t>(b).subspan(kHeaderSize)));
  return b;
}

}  // namespace arcpilot::target
