// One episode of SPEC §3's evaluation: a start from world::episode_start, the
// firmware reached through a FlightComputer, the UAV moved by a Dynamics model.
// `arcpilot eval` (in process, kinematic) and `arcpilot sil` (over CAN,
// kinematic or ODE) both run this loop.
#pragma once

#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>

#include "arcpilot/fw/controller.hpp"
#include "arcpilot/sil/dynamics.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/world/world.hpp"

namespace arcpilot::sil {

enum class EvalMode { kCapture, kTracking };
bool parse_mode(std::string_view name, EvalMode& out);  // "capture" / "tracking"
const char* mode_name(EvalMode);

struct EpisodeOptions {
  std::uint64_t seed = 0;
  EvalMode mode = EvalMode::kCapture;
  std::uint32_t max_ticks = world::kMaxTicks;
};

struct EpisodeResult {
  std::uint64_t episode = 0;
  world::Outcome outcome = world::Outcome::kTimeout;  // tracking: timeout unless a collision
  std::uint32_t steps = 0;
  std::int64_t first_capture_tick = -1;        // first tick ending with d0 <= d_min2
  std::uint32_t ticks_after_capture = 0;       // ticks after the first capture
  std::uint32_t near_ticks_after_capture = 0;  // ... of which with d0 <= d_min2
  double d0_sum_after_capture = 0;
  double d0_max_after_capture = 0;
  double total_reward = 0;
  bool success = false;  // capture: captured in time without collision; tracking: captured, no collision
  // Under a shield (SPEC §7): ticks the recovery flew, and whether the start left it nothing to hold.
  std::uint32_t interventions = 0;
  // The firmware's shield: those ticks by fw::ShieldReason ([0] stays 0).
  std::array<std::uint32_t, fw::kShieldReasonCount> override_reasons{};
  bool unprotected_start = false;
  bool ended_unprotected = false;  // the last tick flew with no plan held
};

// The trajectory CSV (SPEC §5): one row per UAV per tick, the same columns
// whoever writes it.
std::string trajectory_header();

EpisodeResult run_episode(const world::Layout& layout, Dynamics& dyn, FlightComputer& fc, std::uint64_t episode,
                          const EpisodeOptions& opt, std::ostream* trajectory = nullptr);

}  // namespace arcpilot::sil
