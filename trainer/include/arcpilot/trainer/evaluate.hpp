// In-process evaluation (SPEC §3): the blob through the firmware's controller
// (observation, history, fw::Policy, limiter), the CAN fields' rounding, and
// the kinematic model; starts from world::episode_start so the SIL draws the same.
#pragma once

#include <cstdint>
#include <ostream>
#include <span>
#include <string>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::trainer {

enum class EvalMode { kCapture, kTracking };

struct EvalOptions {
  std::uint32_t episodes = 1000;
  std::uint64_t seed = 0;
  EvalMode mode = EvalMode::kCapture;
  std::uint32_t max_ticks = 500;
  std::ostream* trajectories = nullptr;  // CSV rows (header written by the caller)
  std::uint32_t trajectory_episodes = 10; // the first episodes get rows
};

struct EvalSummary {
  std::uint32_t episodes = 0;
  std::uint32_t successes = 0;   // capture mode: captured without collision in time
  std::uint32_t collisions = 0;
  std::uint32_t timeouts = 0;
  std::uint64_t ticks = 0;
  double wall_seconds = 0;
  // Tracking mode (episodes that captured at least once).
  std::uint32_t captured_once = 0;
  double mean_first_capture_tick = 0;
  double tracking_ratio = 0;     // ticks with d0 <= d_min2 after the first capture / ticks after it
  double mean_d0_after_capture = 0;
  double max_d0_after_capture = 0;
};

// The CSV columns shared with the SIL's trajectory logs.
std::string trajectory_header();

// Loads the blob into the firmware controller; a blob that fails a check
// throws std::runtime_error naming the blob error.
EvalSummary evaluate(std::span<const std::uint8_t> blob, const world::Layout& layout, const EvalOptions& opt);

}  // namespace arcpilot::trainer
