#include "arcpilot/sil/lockstep.hpp"

#include <cmath>
#include <thread>

#include "arcpilot/fw/orbit_tracker.hpp"

namespace arcpilot::sil {

namespace proto = fw::proto;
using Clock = std::chrono::steady_clock;

Lockstep::Lockstep(hal::CanBus& bus, LockstepOptions opt, std::function<void()> pump, CandumpLog* log)
    : bus_(bus), opt_(opt), pump_(std::move(pump)), log_(log) {}

std::uint64_t Lockstep::log_time_us() const { return sim_us_ + frame_in_tick_; }

void Lockstep::send(const hal::CanFrame& f) {
  if (bus_.send(f)) {
    ++counters_.frames_sent;
  } else {
    ++counters_.send_failures;
  }
  if (log_ && opt_.log_sends) log_->write(f, log_time_us());
  if (opt_.log_sends) ++frame_in_tick_;
}

void Lockstep::log_wire(const hal::CanFrame& f) {
  if (log_) log_->write(f, log_time_us());
  ++frame_in_tick_;
}

void Lockstep::note_received(const hal::CanFrame& f) {
  ++counters_.frames_received;
  if (log_) log_->write(f, log_time_us());
  ++frame_in_tick_;
  proto::StatusMsg st;
  proto::HealthMsg he;
  proto::FlightMsg fl;
  proto::ShieldMsg sh;
  if (proto::decode(f, st) == proto::DecodeStatus::kOk) {
    status_ = st;
  } else if (proto::decode(f, he) == proto::DecodeStatus::kOk) {
    health_ = he;
    if (he.inference_us > counters_.max_inference_us) counters_.max_inference_us = he.inference_us;
  } else if (proto::decode(f, fl) == proto::DecodeStatus::kOk) {
    if (!(have_flight_ && fl.tick16 == flight_tick16_)) {
      counters_.track_reported += fl.mode == static_cast<std::uint8_t>(fw::FlightMode::kTrack) ? 1u : 0u;
      counters_.escapes_reported += fl.pilot == proto::kPilotEscape ? 1u : 0u;
      have_flight_ = true;
      flight_tick16_ = fl.tick16;
    }
  } else if (proto::decode(f, sh) == proto::DecodeStatus::kOk) {
    if (sh.state == proto::kShieldOverride && !(have_override_ && sh.tick16 == override_tick16_)) {
      ++counters_.overrides_reported;
      ++counters_.override_reasons_reported[sh.reason];  // the decoder checked it against the table (0..4)
      have_override_ = true;
      override_tick16_ = sh.tick16;
    }
  }
}

bool Lockstep::wait_for_status(std::uint32_t timeout_us) {
  const auto deadline = Clock::now() + std::chrono::microseconds(timeout_us);
  while (Clock::now() < deadline) {
    if (pump_) pump_();
    hal::CanFrame f;
    if (bus_.receive(f, 10'000) != hal::RxStatus::kFrame) continue;
    proto::StatusMsg st;
    if (proto::decode(f, st) == proto::DecodeStatus::kOk) {
      status_ = st;
      // Go on one past the last tick the firmware saw (modulo 2^32, as the
      // firmware compares): a running firmware (--external-fw) then takes
      // the first tick's frames as fresh, not as late copies of an old tick.
      bus_tick_ = st.tick + 1;
      return true;
    }
  }
  return false;
}

fw::Command Lockstep::exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) {
  if (opt_.realtime) {
    const auto now = Clock::now();
    if (new_episode || next_tick_ == Clock::time_point{}) next_tick_ = now;
    std::this_thread::sleep_until(next_tick_);
    next_tick_ += std::chrono::microseconds(static_cast<std::int64_t>(std::llround(opt_.dt_s * 1e6)));
  }
  // The log's clock runs on across episodes (SYNC's sim time restarts with each).
  sim_us_ = counters_.ticks * static_cast<std::uint64_t>(std::llround(opt_.dt_s * 1e6));
  frame_in_tick_ = 0;
  ++counters_.ticks;

  // The bus tick runs on across episodes: a tick that went backwards would be
  // stale data to the firmware's decoder. The episode's own tick stays in `s`.
  const std::uint32_t bus_tick = bus_tick_++;
  std::array<hal::CanFrame, proto::kSensorFrames> frames;
  (void)proto::encode_sensor_frames(s, bus_tick, frames);
  for (const hal::CanFrame& f : frames) send(f);
  hal::CanFrame f;
  (void)proto::encode(proto::SyncMsg{bus_tick, sim_time_ms, new_episode ? proto::kSyncNewEpisode : std::uint8_t{0}}, f);
  send(f);

  if (pump_) pump_();
  const auto deadline = Clock::now() + std::chrono::microseconds(opt_.timeout_us);
  missed_ = true;
  bool late = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count();
    if (left <= 0) break;
    hal::CanFrame in;
    const hal::RxStatus rx = bus_.receive(in, static_cast<std::uint32_t>(left));
    if (rx == hal::RxStatus::kTimeout) break;
    if (rx != hal::RxStatus::kFrame) continue;
    proto::CommandMsg cmd;
    if (proto::decode(in, cmd) == proto::DecodeStatus::kOk) {
      ++counters_.frames_received;
      if (log_) log_->write(in, log_time_us());
      ++frame_in_tick_;
      if (cmd.tick == bus_tick) {
        held_ = fw::Command{s.tick, cmd.a_lat_mps2, cmd.mode};
        held_tick_ = bus_tick;
        have_held_ = true;
        missed_ = false;
        break;
      }
      // Older than this tick and newer than the one held (mod 2^32).
      const auto age = static_cast<std::int32_t>(bus_tick - cmd.tick);
      if (opt_.hold_late_commands && age > 0 && (!have_held_ || static_cast<std::int32_t>(cmd.tick - held_tick_) > 0)) {
        held_ = fw::Command{s.tick, cmd.a_lat_mps2, cmd.mode};
        held_tick_ = cmd.tick;
        have_held_ = true;
        ++counters_.late_commands;
        late = true;
        continue;
      }
      ++counters_.foreign_frames;  // an answer to an older tick
      continue;
    }
    note_received(in);
  }
  if (missed_) {
    ++counters_.missed_deadlines;
    // A late command held still shows a live firmware (hold_late_commands only).
    consecutive_misses_ = late ? 0 : consecutive_misses_ + 1;
  } else {
    consecutive_misses_ = 0;
  }
  return held_;
}

}  // namespace arcpilot::sil
