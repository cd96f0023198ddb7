// Lockstep over CAN (SPEC §5): the SIL owns time. Each tick it sends the sensor
// frames and SYNC, waits for the command carrying the same tick, and only then
// lets the world advance. A missed deadline is counted and the last command held.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>

#include "arcpilot/fw/can_codec.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/types.hpp"
#include "arcpilot/hal/can.hpp"
#include "arcpilot/sil/candump_log.hpp"

namespace arcpilot::sil {

struct LockstepOptions {
  std::uint32_t timeout_us = 500'000;  // per tick, for the command
  bool realtime = false;               // pace ticks by the wall clock (a real board)
  double dt_s = 1.0;
  // Bus faults (fault_bus.hpp): a command that comes after its tick's deadline
  // is still the newest the SIL has, so it is held from then on (the tick is
  // still a miss). Off: only the tick's own command counts (no late answers
  // can exist without faults on the loopback bus).
  bool hold_late_commands = false;
  // False: the bus below logs what it put on the wire itself (log_wire).
  bool log_sends = true;
};

struct LockstepCounters {
  std::uint64_t ticks = 0;
  std::uint64_t missed_deadlines = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t foreign_frames = 0;  // frames that were not for us (other IDs, old ticks)
  std::uint64_t send_failures = 0;
  std::uint64_t late_commands = 0;     // held after their deadline (hold_late_commands)
  std::uint32_t max_inference_us = 0;  // the slowest control step the firmware reported (Health)
  // Flight frames read that report TRACK, and the escape rule flying, one per
  // tick. A tick's frame is read during the next tick, so the run's last one is
  // not counted.
  std::uint64_t track_reported = 0;
  std::uint64_t escapes_reported = 0;
  // ... and the shield's overrides from its Shield frames, one per tick (a
  // heartbeat repeating a tick's frame is not counted again), also by reason.
  std::uint64_t overrides_reported = 0;
  std::array<std::uint64_t, fw::kShieldReasonCount> override_reasons_reported{};
};

class Lockstep {
 public:
  // `pump` runs an in-process firmware until it has answered (loopback bus);
  // empty for a firmware in another process or on a real board.
  Lockstep(hal::CanBus& bus, LockstepOptions opt, std::function<void()> pump = {}, CandumpLog* log = nullptr);

  // One tick. `new_episode` resets the firmware's history (SYNC flag). On the
  // bus the tick counts on across episodes; the command returned carries s.tick.
  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode);

  // Waits up to timeout_us for any status frame (the firmware is up).
  bool wait_for_status(std::uint32_t timeout_us);

  const LockstepCounters& counters() const { return counters_; }
  const fw::proto::StatusMsg& last_status() const { return status_; }
  const fw::proto::HealthMsg& last_health() const { return health_; }
  bool command_missed() const { return missed_; }
  // Ticks in a row without a command (with hold_late_commands a late one counts).
  std::uint32_t consecutive_misses() const { return consecutive_misses_; }
  // A frame on the wire, at the log's clock (for a bus that changes frames).
  void log_wire(const hal::CanFrame& f);

 private:
  void send(const hal::CanFrame& f);
  void note_received(const hal::CanFrame& f);
  std::uint64_t log_time_us() const;

  hal::CanBus& bus_;
  LockstepOptions opt_;
  std::function<void()> pump_;
  CandumpLog* log_;
  LockstepCounters counters_;
  fw::Command held_{};
  std::uint32_t held_tick_ = 0;  // bus tick of held_
  bool have_held_ = false;
  fw::proto::StatusMsg status_{};
  fw::proto::HealthMsg health_{};
  // The last tick counted from a Flight and from a Shield frame: a heartbeat
  // repeating a tick's frames adds nothing.
  bool have_flight_ = false;
  std::uint16_t flight_tick16_ = 0;
  bool have_override_ = false;
  std::uint16_t override_tick16_ = 0;
  bool missed_ = false;
  std::uint32_t consecutive_misses_ = 0;
  std::uint32_t bus_tick_ = 0;  // SYNC tick: one past the firmware's at start, +1 per tick (mod 2^32)
  std::uint64_t sim_us_ = 0;    // log timestamps: ticks so far * dt, plus 1 us per frame
  std::uint32_t frame_in_tick_ = 0;
  std::chrono::steady_clock::time_point next_tick_{};
};

}  // namespace arcpilot::sil
