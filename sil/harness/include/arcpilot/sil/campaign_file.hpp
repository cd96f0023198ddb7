// Campaign files (docs/CAMPAIGN_FORMAT.md): a Monte Carlo sweep as the cross
// product of its axes (blobs x scenarios x dynamics x modes), each cell run for
// the same number of episodes, cut into work units that shards share out
// (and the optional axes tracker, shield and faults).
// Every result of a cell's episode e is a function of (seed, cell, e) only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "arcpilot/sil/dynamics.hpp"
#include "arcpilot/sil/episode.hpp"
#include "arcpilot/sil/fault_bus.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::sil {

inline constexpr std::int64_t kCampaignVersion = 1;
inline constexpr std::size_t kCampaignMaxFileBytes = 1u << 20;
inline constexpr std::size_t kCampaignNameMaxBytes = 64;
inline constexpr std::uint32_t kCampaignMaxEpisodes = 100'000'000;  // per cell
inline constexpr std::uint32_t kCampaignDefaultUnitEpisodes = 100;
inline constexpr std::size_t kCampaignMaxCells = 100'000;
inline constexpr std::int64_t kCampaignMaxFamilyLayouts = 10'000;  // per "family:" entry
inline constexpr std::size_t kCampaignMaxUnits = 10'000'000;       // cells x units per cell
// Relative cost of an episode, to balance shards (docs/BENCHMARKS.md: ODE is
// about 7.4 times slower than kinematic; tracking flies 500 ticks, capture ~80).
inline constexpr double kUnitCostOde = 8.0;
inline constexpr double kUnitCostTracking = 6.0;
// A cell with bus faults flies the firmware over the loopback bus, a fresh
// FlightApp per episode (campaign.hpp, run_faulty_episode).
inline constexpr double kUnitCostFaults = 1.5;

struct CampaignBlob {
  std::string label;           // as written in the file
  std::filesystem::path path;  // resolved against the file's folder
};

struct CampaignScenario {
  std::string label;  // "env7", a path as written, or "family:dense:3" (one layout)
  world::Layout layout;
};

struct CampaignCell {
  std::size_t blob = 0, scenario = 0;
  DynamicsKind dynamics = DynamicsKind::kKinematic;
  EvalMode mode = EvalMode::kCapture;
  fw::TrackerKind tracker = fw::TrackerKind::kOrbit;
  bool shield = true;      // the firmware's shield (SPEC §7)
  std::size_t faults = 0;  // index into Campaign::faults
};

// [begin, end) episodes of one cell.
struct WorkUnit {
  std::size_t cell = 0;
  std::uint32_t begin = 0, end = 0;
};

struct Campaign {
  std::filesystem::path file;
  std::string sha256;  // of the file's bytes
  std::string name;
  std::uint64_t seed = 0;
  std::uint32_t episodes = 0;  // per cell
  std::uint32_t unit_episodes = kCampaignDefaultUnitEpisodes;
  std::vector<CampaignBlob> blobs;
  std::vector<CampaignScenario> scenarios;
  std::vector<DynamicsKind> dynamics;
  std::vector<EvalMode> modes;
  // The optional axes; absent, a cell flies the orbit tracker without faults
  // and its labels and JSON say nothing of them (as before they existed). The
  // shield, absent, is on, as wherever a user flies; labels and JSON always say.
  bool tracker_axis = false, faults_axis = false;
  std::vector<fw::TrackerKind> trackers{fw::TrackerKind::kOrbit};
  std::vector<bool> shields{true};
  std::vector<FaultSpec> faults{FaultSpec{}};
  std::vector<std::string> fault_labels{"none"};  // as written in the file
  // Cross product, blob-major: blob, scenario, dynamics, mode, tracker, shield, faults.
  std::vector<CampaignCell> cells;
  // Cell-major, each cell's episodes in order, unit_episodes at a time.
  std::vector<WorkUnit> units;

  std::uint64_t total_episodes() const { return static_cast<std::uint64_t>(episodes) * cells.size(); }
  // "blob=... scenario=... dynamics=... mode=... shield=..." (+ " tracker=...
  // faults=..." with those axes): what a cell is, for tables and JSON.
  std::string cell_label(std::size_t cell) const;
};

// What is wrong throws tools::Error "FILE:LINE: what" (a missing or unreadable
// file: "FILE: what"). Blobs must exist and parse; scenarios must load.
Campaign load_campaign(const std::filesystem::path& file);
// `name` stands for the file in messages; relative paths resolve against `base`.
Campaign load_campaign_text(std::string_view text, std::string_view name, const std::filesystem::path& base);

// A shard "k/N" (1 <= k <= N) of the work units: the N shards split them by
// estimated cost (shard_units), so their run times stay alike.
struct Shard {
  std::uint32_t index = 1, count = 1;
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};
inline constexpr std::uint32_t kMaxShards = 100'000;
// "k/N"; what is wrong throws tools::Error("--shard: ...").
Shard parse_shard(std::string_view text);
// The units of shard k/N, ascending: the costliest unit first to the least
// loaded shard (ties: the lower k), a function of the campaign and N only.
std::vector<std::size_t> shard_units(const Campaign& c, Shard shard);
// Estimated cost of a unit (episodes x kUnitCost* of its cell).
double unit_cost(const Campaign& c, const WorkUnit& u);

}  // namespace arcpilot::sil
