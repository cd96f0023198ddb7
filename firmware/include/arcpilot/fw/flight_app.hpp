// The firmware's main loop body over the HAL, the same on the host process and
// on the board: poll the bus (bounded wait) -> decoder -> on SYNC one control
// step -> command, status and health frames; status, health and diag also as a
// periodic heartbeat, so a firmware that cannot arm still answers; a watchdog
// turns ACTIVE to FAILSAFE when no SYNC is accepted for a while. No heap.
#pragma once

#include <cstdint>
#include <span>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/bus_decoder.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/hal/hal.hpp"

namespace arcpilot::fw {

struct FlightAppConfig {
  std::uint32_t poll_timeout_us = 10000;                // longest wait for the first frame of one poll()
  std::uint32_t status_period_us = 100000;              // heartbeat period; 0: only in answer to SYNC
  std::uint32_t max_frames_per_poll = 32;               // frames handled by one poll() at most
  std::uint32_t sync_timeout_us = cfg::kSyncTimeoutUs;  // watchdog; 0: off
};

struct FlightAppCounters {
  std::uint32_t syncs = 0;           // SYNCs answered with a command
  std::uint32_t heartbeats = 0;      // periodic status bursts
  std::uint32_t tx_failed = 0;       // frames the bus refused
  std::uint32_t encode_clamped = 0;  // frames with a value clamped or replaced
  std::uint32_t episodes = 0;        // SYNCs flagged as a new episode
  std::uint32_t watchdog_trips = 0;  // silences of sync_timeout_us while ACTIVE
};

class FlightApp {
 public:
  FlightApp(hal::CanBus& bus, const hal::Clock& clock, hal::Log& log, Controller& controller,
            const FlightAppConfig& config = {});

  // Sets the bus's acceptance filter to the protocol's IDs (proto::kIdBase,
  // kIdMask), checks and loads the blob (logging the verdict) and sends a first
  // status. On a blob error the app stays in BOOT but keeps answering on the bus.
  BlobError init(std::span<const std::uint8_t> flash);

  // One loop iteration; bounded by poll_timeout_us plus the work on at most
  // max_frames_per_poll frames. While the watchdog holds FAILSAFE, every
  // heartbeat repeats the loiter command (tick: the latest step's).
  void poll();

  const BusDecoder& decoder() const { return decoder_; }
  const FlightAppCounters& counters() const { return counters_; }
  const Controller& controller() const { return controller_; }

 private:
  void handle(const hal::CanFrame& frame);
  void on_sync(bool fresh);
  void check_watchdog(std::uint64_t now);
  void send_command(const Command& cmd);
  void send_status(bool with_diag);
  void send(const hal::CanFrame& frame, proto::EncodeStatus st);
  void log_state_change(FwState before);

  hal::CanBus& bus_;
  const hal::Clock& clock_;
  hal::Log& log_;
  Controller& controller_;
  FlightAppConfig config_;
  BusDecoder decoder_{};
  FlightAppCounters counters_{};
  std::uint64_t last_heartbeat_us_ = 0;
  std::uint64_t last_sync_us_ = 0;  // clock time of the last accepted SYNC (or of init)
  bool watchdog_tripped_ = false;   // FAILSAFE by the watchdog, until the next SYNC
  Command loiter_{};                // the command the watchdog repeats
  std::uint32_t last_sync_tick_ = 0;
  bool bus_fault_pending_ = false;  // a frame was rejected since the last SYNC
};

}  // namespace arcpilot::fw
