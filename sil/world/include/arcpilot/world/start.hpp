// Start states (SPEC §1) and the per-episode draws that eval and SIL share.
#pragma once

#include <cstdint>

#include "arcpilot/tools/rng.hpp"
#include "arcpilot/world/kinematics.hpp"
#include "arcpilot/world/target.hpp"

namespace arcpilot::world {

using tools::Rng;

// The start rule: inside the rule's region, clearance >= min_clearance,
// distance to the target start >= min_target_distance, and one of the two
// full-turn circles (centre rho left or right of the heading) has its centre at
// clearance >= rho + d_min1 + kTurnCircleMargin.
bool start_allowed(const Layout& layout, const UavState& s);
// Whether some heading makes position p allowed (checks `headings` evenly spaced).
bool start_position_allowed(const Layout& layout, Vec2 p, int headings = 32);

// Uniform position in the region, uniform heading, redrawn (both) until allowed.
// Throws tools::Error after kStartMaxAttempts draws.
UavState sample_start(const Layout& layout, Rng& rng);

// Order-sensitive splitmix-style mix of two words.
std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b);

// Pure functions of their arguments: the same (seed, episode, uav) gives the same
// start everywhere (trainer eval, SIL).
UavState episode_start(const Layout& layout, std::uint64_t seed, std::uint64_t episode, std::uint32_t uav = 0);
// Target at its start; a moving target with random_heading gets a drawn heading.
TargetState episode_target(const Layout& layout, std::uint64_t seed, std::uint64_t episode);

}  // namespace arcpilot::world
