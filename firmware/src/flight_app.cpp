#include "arcpilot/fw/flight_app.hpp"

#include "arcpilot/fw/state_machine.hpp"
#include "arcpilot/fw/text_line.hpp"

namespace arcpilot::fw {
namespace {

std::uint16_t low16(std::uint32_t v) { return static_cast<std::uint16_t>(v & 0xFFFFu); }
std::uint16_t sat16(std::uint32_t v) { return v > 0xFFFFu ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(v); }

// Rejections that mean a malformed or inconsistent bus, not just another node's traffic.
std::uint32_t suspicious(const DecoderCounters& c) { return c.rejected() - c.foreign; }

}  // namespace

FlightApp::FlightApp(hal::CanBus& bus, const hal::Clock& clock, hal::Log& log, Controller& controller,
                     const FlightAppConfig& config)
    : bus_(bus), clock_(clock), log_(log), controller_(controller), config_(config) {}

BlobError FlightApp::init(std::span<const std::uint8_t> flash) {
  // The decoder still rejects whatever passes: the filter only spares it other traffic.
  if (!bus_.set_filter(proto::kIdBase, proto::kIdMask)) {
    log_.write(hal::LogLevel::kWarn, "CAN acceptance filter not applied: every frame reaches the decoder");
  }
  const BlobError e = controller_.init(flash);
  const Status& st = controller_.status();
  if (e == BlobError::kOk) {
    TextLine ok;
    ok.str("weight blob valid, crc32 0x").hex(st.blob_crc).str("; state ").str(state_name(st.state));
    log_.write(hal::LogLevel::kInfo, ok.c_str());
  } else {
    TextLine l;
    l.str("refusing to arm: weight blob rejected (").str(blob_error_name(e)).str("): ").str(blob_error_message(e));
    log_.write(hal::LogLevel::kError, l.c_str());
  }
  last_heartbeat_us_ = clock_.now_us();
  last_sync_us_ = last_heartbeat_us_;
  watchdog_tripped_ = false;
  send_status(true);
  return e;
}

void FlightApp::poll() {
  hal::CanFrame frame;
  std::uint32_t timeout = config_.poll_timeout_us;
  for (std::uint32_t i = 0; i < config_.max_frames_per_poll; ++i) {
    if (bus_.receive(frame, timeout) != hal::RxStatus::kFrame) break;
    handle(frame);
    timeout = 0;  // drain what is already there, without waiting again
  }
  const std::uint64_t now = clock_.now_us();
  check_watchdog(now);
  if (config_.status_period_us != 0 && now - last_heartbeat_us_ >= config_.status_period_us) {
    last_heartbeat_us_ = now;
    ++counters_.heartbeats;
    if (watchdog_tripped_) send_command(loiter_);
    send_status(true);
  }
}

void FlightApp::check_watchdog(std::uint64_t now) {
  if (config_.sync_timeout_us == 0 || watchdog_tripped_) return;
  if (controller_.status().state != FwState::kActive || now - last_sync_us_ < config_.sync_timeout_us) return;
  watchdog_tripped_ = true;
  ++counters_.watchdog_trips;
  loiter_ = controller_.sync_timeout();
  send_command(loiter_);
  send_status(false);
  log_state_change(FwState::kActive);
}

void FlightApp::handle(const hal::CanFrame& frame) {
  const std::uint32_t before = suspicious(decoder_.counters());
  const FeedResult r = decoder_.feed(frame);
  if (suspicious(decoder_.counters()) != before) {
    bus_fault_pending_ = true;
    log_.write(hal::LogLevel::kDebug, "bus frame rejected");
  }
  if (r == FeedResult::kFresh || r == FeedResult::kStale) on_sync(r == FeedResult::kFresh);
}

void FlightApp::on_sync(bool fresh) {
  const FwState before = controller_.status().state;
  const proto::SyncMsg& sync = decoder_.sync();
  if ((sync.flags & proto::kSyncNewEpisode) != 0) {
    controller_.reset_episode();
    ++counters_.episodes;
  }
  // After the re-arm, which clears pending faults: the report belongs to this tick.
  if (bus_fault_pending_) controller_.note_faults(kFaultBusDecode);
  bus_fault_pending_ = false;
  const Command cmd = fresh ? controller_.step(decoder_.sensor_set()) : controller_.step_stale(sync.tick);
  last_sync_tick_ = sync.tick;
  last_sync_us_ = clock_.now_us();
  watchdog_tripped_ = false;
  ++counters_.syncs;
  send_command(cmd);
  send_status(false);
  log_state_change(before);
}

void FlightApp::send_command(const Command& cmd) {
  hal::CanFrame f;
  send(f, proto::encode(proto::CommandMsg{cmd.tick, cmd.a_lat_mps2, cmd.mode}, f));
}

void FlightApp::send_status(bool with_diag) {
  const Status& st = controller_.status();
  hal::CanFrame f;
  send(f, proto::encode(
              proto::StatusMsg{last_sync_tick_, st.state, static_cast<std::uint8_t>(st.blob_error), st.faults}, f));
  send(f, proto::encode(proto::HealthMsg{low16(last_sync_tick_), sat16(st.inference_us), st.blob_crc}, f));
  std::uint8_t pilot = proto::kPilotPolicy;
  if (st.tracker_flew) {
    pilot = st.track_escaped ? proto::kPilotEscape : proto::kPilotOrbit;
  } else if (st.rule_flew) {
    pilot = st.shield_override ? proto::kPilotOverride : proto::kPilotRule;
  }
  send(f, proto::encode(proto::FlightMsg{low16(last_sync_tick_), static_cast<std::uint8_t>(st.flight_mode), pilot,
                                         low16(st.track_ticks), low16(st.escapes)},
                        f));
  if (controller_.shield()) {  // off, it has nothing to say: an unshielded bus keeps its traffic
    std::uint8_t state = proto::kShieldIdle;
    if (st.shield_judged) state = st.shield_override ? proto::kShieldOverride : proto::kShieldPass;
    send(f, proto::encode(proto::ShieldMsg{low16(last_sync_tick_), state, static_cast<std::uint8_t>(st.shield_reason),
                                           low16(st.overrides), st.shield_hold},
                          f));
  }
  if (!with_diag) return;
  const DecoderCounters& dc = decoder_.counters();
  const hal::CanCounters bc = bus_.counters();
  send(f, proto::encode(proto::DiagMsg{low16(last_sync_tick_), low16(dc.rejected()), low16(dc.syncs_stale),
                                       low16(bc.errors + bc.dropped)},
                        f));
}

void FlightApp::send(const hal::CanFrame& frame, proto::EncodeStatus st) {
  if (st != proto::EncodeStatus::kOk) ++counters_.encode_clamped;
  if (!bus_.send(frame)) ++counters_.tx_failed;
}

void FlightApp::log_state_change(FwState before) {
  const FwState now = controller_.status().state;
  if (now == before) return;
  TextLine l;
  l.str("state ").str(state_name(before)).str(" -> ").str(state_name(now)).str(" at tick ").dec(last_sync_tick_);
  l.str(", faults 0x").hex(controller_.status().faults);
  log_.write(now == FwState::kFailsafe ? hal::LogLevel::kWarn : hal::LogLevel::kInfo, l.c_str());
}

}  // namespace arcpilot::fw
