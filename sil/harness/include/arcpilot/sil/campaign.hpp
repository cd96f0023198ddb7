// A SIL campaign: N episodes of one scenario with the real firmware over a CAN
// bus (in process on the loopback bus, `arcpilot-fw` as its own process on a
// Unix-socket bus or SocketCAN, or the board image under QEMU over SLCAN), with
// results, logs and plots.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "arcpilot/sil/dynamics.hpp"
#include "arcpilot/sil/episode.hpp"
#include "arcpilot/sil/fault_bus.hpp"
#include "arcpilot/sil/hostile_pilot.hpp"
#include "arcpilot/sil/map_shield.hpp"
#include "arcpilot/sil/summary.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/error.hpp"

namespace arcpilot::sil {

// Bad input or a failed run; the message is one line. Bad input is found before
// any output is created; a run that fails after it started keeps its logs so far
// in out_dir and writes no summary.json (docs/SIL.md, "Outputs and failures").
struct CampaignError : tools::Error {
  using tools::Error::Error;
};
// The run was stopped by a signal (CampaignOptions::stop).
struct CampaignInterrupted : CampaignError {
  CampaignInterrupted(int s, const std::string& what) : CampaignError(what), sig(s) {}
  int sig;
};

struct CampaignOptions {
  std::string scenario;  // env1..env8 or a scenario file
  std::filesystem::path blob;
  std::uint32_t episodes = 100;
  std::uint64_t seed = 0;
  DynamicsKind dynamics = DynamicsKind::kKinematic;
  EvalMode mode = EvalMode::kCapture;
  fw::TrackerKind tracker = fw::TrackerKind::kOrbit;            // who flies TRACK (arcpilot-fw --tracker)
  fw::ControllerKind controller = fw::ControllerKind::kPolicy;  // who flies APPROACH (arcpilot-fw --controller)
  bool fw_shield = false;                                       // the firmware's shield (arcpilot-fw --shield on)
  // The reference monitor between the firmware's command and the airframe, when set
  // (map_shield.hpp; host only: it reads the true map and state).
  std::optional<MapShieldOptions> map_shield;
  // A hostile pilot (hostile_pilot.hpp), when set: in place of the firmware's
  // commands; with fw_shield, in place of the policy's inside the firmware
  // (HostileCandidates), which needs the in-process firmware (bus "loopback").
  std::optional<HostileKind> hostile;
  std::string bus = "loopback";     // loopback | unix:PATH | socketcan:IFACE | slcan:PATH
  bool external_fw = false;         // a firmware is already on the bus
  std::filesystem::path fw_binary;  // arcpilot-fw, for socket buses
  // "": the host firmware; "mps2-an386": the board image under QEMU, on its own
  // SLCAN bus (target_image.hpp); `image` empty: the build's own image.
  std::string target;
  std::filesystem::path image;
  bool icount = false;  // the image under qemu -icount shift=0: its clock counts instructions
  std::optional<std::filesystem::path> out_dir;
  std::uint32_t timeout_ms = 500;  // per tick, for the command
  std::uint32_t startup_timeout_ms = 5000;
  bool realtime = false;
  std::uint32_t trajectory_episodes = 20;  // the first episodes get trajectory rows
  bool plots = true;
  // Bus faults between the SIL and the firmware (none: the bus as it is),
  // seeded from `seed`; counted in the summary, logged to faults.log.
  FaultSpec faults;
  // A signal number set from a signal handler (0: run on); checked every tick.
  const std::atomic<int>* stop = nullptr;
};

struct CampaignResult {
  Summary summary;
  std::vector<EpisodeResult> episodes;
  std::uint64_t missed_deadlines = 0;
  // The slowest control step the firmware reported. Under --icount (the board
  // image, 1 ns of virtual time per instruction) x1000 = instructions per step.
  std::uint32_t max_inference_us = 0;
  // TRACK steps and escape-rule steps as the firmware's Flight frames reported them.
  std::uint64_t fw_track_ticks = 0;
  std::uint64_t fw_escapes = 0;
  std::string bus;
  std::string dynamics;
  std::uint64_t late_commands = 0;
  nlohmann::json faults;           // FaultBus::to_json, null without faults
  nlohmann::json to_json() const;  // eval's keys + missed_deadlines, bus, dynamics (+ faults, late_commands)
};

// `progress` gets a live line per episode (nullptr: quiet).
CampaignResult run_campaign(const CampaignOptions& opt, std::ostream* progress);

// A campaign cell's episode with bus faults: a fresh firmware (FlightApp in
// process, loopback bus) for this episode alone and the fault stream
// fault_seed(seed, episode), so the result is a function of (seed, cell,
// episode) only. `counts` (optional) gets the episode's faults added.
EpisodeResult run_faulty_episode(const world::Layout& layout, Dynamics& dyn, const tools::AlignedBlob& flash,
                                 fw::TrackerKind tracker, bool shield, const FaultSpec& faults, std::uint64_t episode,
                                 const EpisodeOptions& eo, std::array<FaultCounters, 2>* counts = nullptr);

}  // namespace arcpilot::sil
