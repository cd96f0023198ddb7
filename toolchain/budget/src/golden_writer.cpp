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
