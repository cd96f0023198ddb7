// Aggregate of a run of episodes, reported the same way by `arcpilot eval` and
// `arcpilot sil` (SPEC §3): success rate with its 95 % Wilson interval, collision
// and timeout rates, and in tracking mode the tracking figures.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/orbit_tracker.hpp"
#include "arcpilot/sil/episode.hpp"

namespace arcpilot::sil {

// Wilson score interval for k successes in n trials (z = 1.96: 95 %); n = 0 gives [0, 1].
std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z = 1.959963984540054);

struct Summary {
  std::string scenario;
  EvalMode mode = EvalMode::kCapture;
  fw::TrackerKind tracker = fw::TrackerKind::kOrbit;
  fw::ControllerKind controller = fw::ControllerKind::kPolicy;  // who flew APPROACH
  std::uint64_t episodes = 0;
  std::uint64_t successes = 0;
  std::uint64_t collisions = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t ticks = 0;
  double wall_seconds = 0;
  // Tracking figures, over the episodes that captured at least once.
  std::uint64_t captured_once = 0;
  double first_capture_tick_sum = 0;
  std::uint64_t ticks_after_capture = 0;
  std::uint64_t near_ticks_after_capture = 0;
  double d0_sum_after_capture = 0;
  double d0_max_after_capture = 0;
  // The shield flown ("off", "on": the firmware's, or the reference monitor's
  // map name): overridden ticks, and the monitor's starts it could not hold.
  std::string shield = "off";
  std::uint64_t interventions = 0;
  std::array<std::uint64_t, fw::kShieldReasonCount> override_reasons{};  // the firmware's shield
  std::uint64_t unprotected_starts = 0;
  std::uint64_t unprotected_collisions = 0;  // collisions on a tick flown with no plan held

  void add(const EpisodeResult& r);
  double success_rate() const { return episodes ? static_cast<double>(successes) / static_cast<double>(episodes) : 0; }
  // The keys of `eval --json` (SPEC §3); callers add their own.
  nlohmann::json to_json() const;
};

nlohmann::json episode_json(const EpisodeResult& r);
// Every field of the result (episode_json plus the tracking sums), for files
// that are added up again later (campaign shards); doubles round-trip exactly.
nlohmann::json episode_record(const EpisodeResult& r);
// The inverse; a malformed record throws tools::Error naming the missing field.
EpisodeResult episode_from_record(const nlohmann::json& j);

}  // namespace arcpilot::sil
