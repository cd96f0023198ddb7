// Arbitrary finite sensor sets for the property tests of the tracker and the rule
// controller: ticks that repeat and step, any angles, d0 up to 800 m (0 every 11th),
// any speed up to 10 m/s and ranges up to 50 m.
#pragma once

#include <random>

#include "arcpilot/fw/types.hpp"

namespace arcpilot::test {

inline fw::SensorSet random_sensor_set(std::mt19937& rng, int i) {
  std::uniform_real_distribution<float> angle(-3.14159f, 3.14159f);
  std::uniform_real_distribution<float> dist(0.0f, 800.0f);
  std::uniform_real_distribution<float> range(0.0f, 50.0f);
  fw::SensorSet s;
  s.tick = static_cast<std::uint32_t>(i / 3);
  s.psi_rad = angle(rng);
  s.chi_rad = angle(rng);
  s.d0_m = i % 11 == 0 ? 0.0f : dist(rng);
  s.speed_mps = range(rng) / 5.0f;
  for (float& r : s.ranges_m) r = range(rng);
  return s;
}

}  // namespace arcpilot::test
