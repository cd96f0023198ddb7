// Test helper: the frames a SIL sends for one tick.
#pragma once

#include <vector>

#include "arcpilot/fw/can_codec.hpp"

namespace arcpilot::test {

inline fw::SensorSet make_set(std::uint32_t tick) {
  fw::SensorSet s;
  s.tick = tick;
  s.psi_rad = -1.5f + 0.001f * static_cast<float>(tick % 1000);
  s.speed_mps = 3.0f;
  s.chi_rad = 0.25f;
  s.d0_m = 400.0f - 0.5f * static_cast<float>(tick % 100);
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) s.ranges_m[i] = 10.0f + static_cast<float>(i);
  return s;
}

// nav, target, ranges A/B/C (in that order), without SYNC.
inline std::vector<hal::CanFrame> sensor_frames(const fw::SensorSet& s) {
  namespace p = fw::proto;
  std::vector<hal::CanFrame> out(5);
  const auto t16 = p::tick16(s.tick);
  (void)p::encode(p::NavMsg{t16, s.psi_rad, s.speed_mps}, out[0]);
  (void)p::encode(p::TargetMsg{t16, s.chi_rad, s.d0_m}, out[1]);
  for (std::size_t g = 0; g < 3; ++g) {
    p::RangesMsg r{static_cast<std::uint8_t>(g), t16, {s.ranges_m[3 * g], s.ranges_m[3 * g + 1], s.ranges_m[3 * g + 2]}};
    (void)p::encode(r, out[2 + g]);
  }
  return out;
}

inline hal::CanFrame sync_frame(std::uint32_t tick, std::uint8_t flags = 0) {
  hal::CanFrame f;
  (void)fw::proto::encode(fw::proto::SyncMsg{tick, tick * 1000u & 0xFFFFFFu, flags}, f);
  return f;
}

}  // namespace arcpilot::test
