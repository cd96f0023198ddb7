// Running a campaign (campaign_file.hpp) shard by shard, and merging shards.
// A shard's folder (docs/CAMPAIGN_FORMAT.md, "Output folders"):
//   shard.json        what it is: the campaign (file and blob SHA-256, cells) and k/N
//   units/U.jsonl     one per finished work unit, written whole or not at all
//   .lock             held (flock) by the run working in the folder
// A complete set of shards merges into summary.json (byte for byte the same
// however the work was split), episodes.jsonl, summary.md and summary.png; an unsharded run
// (1/1) writes them into its own folder when it ends.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "arcpilot/sil/campaign_file.hpp"
#include "arcpilot/sil/episode.hpp"

namespace arcpilot::sil {

// Stopped by a signal: finished units are kept, a rerun continues.
struct CampaignShardInterrupted : tools::Error {
  CampaignShardInterrupted(int s, const std::string& what) : tools::Error(what), sig(s) {}
  int sig;
};

inline constexpr unsigned kMaxCampaignJobs = 256;

struct ShardRunOptions {
  Shard shard;
  unsigned jobs = 1;  // worker processes
  std::filesystem::path out;
  std::ostream* progress = nullptr;  // progress and ETA; nullptr: quiet
  const std::atomic<int>* stop = nullptr;
  bool plots = true;  // an unsharded run's summary.png
};

struct ShardRunResult {
  std::size_t units = 0;          // of this shard
  std::size_t units_skipped = 0;  // already done by an earlier run
  std::uint64_t episodes_run = 0;
  std::uint64_t ticks_run = 0;
  double wall_seconds = 0;
  bool merged = false;       // an unsharded run wrote summary.json
  std::string plot_warning;  // why summary.png was not drawn (the results are complete)
};

// "H:MM:SS", for progress lines and estimates.
std::string format_hms(double seconds);

ShardRunResult run_campaign_shard(const Campaign& c, const ShardRunOptions& opt);

// One unit's episodes, in episode order: what a worker runs. A cell with bus
// faults flies over the loopback bus; `faults` gets its fault counts added.
std::vector<EpisodeResult> run_work_unit(const Campaign& c, const WorkUnit& u, const std::atomic<int>* stop = nullptr,
                                         std::atomic<std::uint64_t>* episodes_done = nullptr,
                                         std::array<FaultCounters, 2>* faults = nullptr);

// Refuses shards of different campaigns (file or blob hashes), shards given
// twice, missing shards and unfinished ones, each with the folder it is about.
// Returns why summary.png was not drawn ("" when it was, or plots is false).
std::string merge_campaign_shards(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                                  bool plots = true);

struct ShardState {
  std::filesystem::path dir;
  Shard shard;
  std::size_t units_done = 0, units = 0;
  bool running = false;  // a run holds its lock
};
struct CampaignState {
  std::string name, sha256;
  std::uint32_t shard_count = 0;
  std::vector<ShardState> shards;      // as found, in shard order
  std::vector<std::uint32_t> missing;  // shard indices no folder holds
  bool complete() const;
};
// Folders that are not shards of one campaign are errors, as in merge.
CampaignState campaign_state(const std::vector<std::filesystem::path>& dirs);

}  // namespace arcpilot::sil
