// How a tick ends (collision, capture) and what it earns (SPEC §1, §2).
#pragma once

#include <cstdint>
#include <string_view>

#include "arcpilot/world/sensors.hpp"

namespace arcpilot::world {

enum class Outcome { kRunning, kCollision, kCapture, kTimeout };
std::string_view outcome_name(Outcome o);  // "running", "collision", "capture", "timeout"

// The tick moved the UAV from prev to now; target is the target's position after
// the tick. Collision (clearance(now) <= d_min1 or the segment blocked) wins over
// capture (|target - now| <= d_min2). Never returns kTimeout.
Outcome step_outcome(const Layout& layout, Vec2 prev, Vec2 now, Vec2 target);
// The same, and kTimeout when neither happened and ticks_done >= max_ticks.
Outcome step_outcome(const Layout& layout, Vec2 prev, Vec2 now, Vec2 target, std::uint32_t ticks_done,
                     std::uint32_t max_ticks = kMaxTicks);

struct RewardTerms {
  double los = 0;
  double obstacle = 0;
  double terminal = 0;
  double action = 0;
  double total = 0;
};

// SPEC §2 for one step, from the sensors and heading after the action.
// Terminal: -k on kCollision, +k on kCapture, 0 otherwise.
RewardTerms reward(const Sensors& after, double psi_after, Outcome outcome, double a_n, double a_n_prev);

}  // namespace arcpilot::world
