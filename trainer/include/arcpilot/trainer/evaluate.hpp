// In-process evaluation (SPEC §3): the blob in the firmware's controller, every
// value rounded through the CAN fields, the kinematic model, starts from
// world::episode_start. It is the SIL's own episode loop (sil/harness) with the
// firmware called directly, so `arcpilot eval` and `arcpilot sil` agree tick for tick.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <ostream>
#include <span>
#include <vector>

#include "arcpilot/sil/episode.hpp"
#include "arcpilot/sil/hostile_pilot.hpp"
#include "arcpilot/sil/map_shield.hpp"
#include "arcpilot/sil/summary.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::trainer {

using EvalMode = sil::EvalMode;

struct EvalOptions {
  std::uint32_t episodes = 1000;
  std::uint64_t seed = 0;
  EvalMode mode = EvalMode::kCapture;
  fw::TrackerKind tracker = fw::TrackerKind::kOrbit;            // who flies TRACK
  fw::ControllerKind controller = fw::ControllerKind::kPolicy;  // who flies APPROACH
  bool fw_shield = false;                                       // the firmware's shield (Controller::set_shield)
  // A hostile pilot in place of the blob's policy (SPEC §7); the blob is still checked.
  std::optional<sil::HostileKind> hostile;
  // The reference monitor with the true map (sil/map_shield.hpp), when set.
  std::optional<sil::MapShieldOptions> map_shield;
  std::uint32_t max_ticks = 500;
  std::ostream* trajectories = nullptr;    // CSV rows (header written by the caller)
  std::uint32_t trajectory_episodes = 10;  // the first episodes get rows
  // A signal number set from a signal handler (0: run on); checked every episode.
  const std::atomic<int>* stop = nullptr;
};

struct EvalResult {
  sil::Summary summary;
  std::vector<sil::EpisodeResult> episodes;
  int stopped_by = 0;  // the signal that ended the evaluation early, 0 when complete
};

// A blob that fails a check throws tools::Error naming the blob error.
EvalResult evaluate(std::span<const std::uint8_t> blob, const world::Layout& layout, const EvalOptions& opt);

}  // namespace arcpilot::trainer
