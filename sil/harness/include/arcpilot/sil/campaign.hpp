// A SIL campaign: N episodes of one scenario with the real firmware over a CAN
// bus (in process on the loopback bus, or `arcpilot-fw` as its own process on a
// Unix-socket bus or SocketCAN), with results, logs and plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "arcpilot/sil/dynamics.hpp"
#include "arcpilot/sil/episode.hpp"
#include "arcpilot/sil/summary.hpp"

namespace arcpilot::sil {

// Bad input or a failed run; the message is one line, logs written so far stay.
struct CampaignError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CampaignOptions {
  std::string scenario;  // env1..env8 or a scenario file
  std::filesystem::path blob;
  std::uint32_t episodes = 100;
  std::uint64_t seed = 0;
  DynamicsKind dynamics = DynamicsKind::kKinematic;
  EvalMode mode = EvalMode::kCapture;
  std::string bus = "loopback";      // loopback | unix:PATH | socketcan:IFACE
  bool external_fw = false;          // a firmware is already on the bus
  std::filesystem::path fw_binary;   // arcpilot-fw, for socket buses
  std::optional<std::filesystem::path> out_dir;
  std::uint32_t timeout_ms = 500;    // per tick, for the command
  std::uint32_t startup_timeout_ms = 5000;
  bool realtime = false;
  std::uint32_t trajectory_episodes = 20;  // the first episodes get trajectory rows
  bool plots = true;
};

struct CampaignResult {
  Summary summary;
  std::vector<EpisodeResult> episodes;
  std::uint64_t missed_deadlines = 0;
  std::string bus;
  std::string dynamics;
  nlohmann::json to_json() const;  // eval's keys + missed_deadlines, bus, dynamics
};

// `progress` gets a live line per episode (nullptr: quiet).
CampaignResult run_campaign(const CampaignOptions& opt, std::ostream* progress);

}  // namespace arcpilot::sil
