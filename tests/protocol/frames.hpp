// Test helper: the frames a SIL sends for one tick.
#pragma once

#include <array>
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
  std::array<hal::CanFrame, fw::proto::kSensorFrames> out;
  (void)fw::proto::encode_sensor_frames(s, s.tick, out);
  return {out.begin(), out.end()};
}

inline hal::CanFrame sync_frame(std::uint32_t tick, std::uint8_t flags = 0) {
  hal::CanFrame f;
  (void)fw::proto::encode(fw::proto::SyncMsg{tick, tick * 1000u & 0xFFFFFFu, flags}, f);
  return f;
}

}  // namespace arcpilot::test
