#include "arcpilot/fw/controller.hpp"

#include <cstdint>

#include "arcpilot/fw/observation.hpp"

namespace arcpilot::fw {
namespace {

std::uint16_t bits_or(std::uint16_t a, std::uint16_t b) { return static_cast<std::uint16_t>(a | b); }

std::uint32_t saturating_us(std::uint64_t us) { return us > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(us); }

void count(std::uint32_t& n, bool yes) {
  if (yes && n != UINT32_MAX) ++n;
}

}  // namespace

BlobError Controller::init(std::span<const std::uint8_t> flash) {
  const BlobError e = policy_.load(flash);
  const bool ok = e == BlobError::kOk;
  status_ = Status{};
  status_.blob_error = e;
  if (ok) {
    status_.blob_crc = policy_.info().crc32;
    limiter_.set_params(policy_.info().params);
    orbit_.configure(policy_.info().params);
  }
  mode_.reset();
  sm_.on_blob(ok);
  history_.reset();
  limiter_.reset();
  pending_faults_ = 0;
  status_.state = sm_.state();
  status_.faults = ok ? std::uint16_t{0} : std::uint16_t{kFaultBlob};
  status_.faults_latched = status_.faults;
  return e;
}

void Controller::reset_episode() {
  sm_.rearm();
  history_.reset();
  limiter_.reset();
  mode_.reset();
  orbit_.reset();
  pending_faults_ = 0;
  status_.state = sm_.state();
  status_.stale_ticks = 0;
  status_.flight_mode = FlightMode::kApproach;
  status_.tracker_flew = false;
  status_.track_escaped = false;
  status_.rule_flew = false;
  status_.shield_override = false;
  status_.shield_judged = false;
  status_.shield_reason = ShieldReason::kNone;
  status_.shield_hold = 0;
  status_.overrides = 0;
  status_.overrides_by_reason.fill(0);
  hold_ = 0;
  status_.track_ticks = 0;
  status_.escapes = 0;
  status_.faults = sm_.state() == FwState::kBoot ? std::uint16_t{kFaultBlob} : std::uint16_t{0};
  status_.faults_latched = status_.faults;
}

float Controller::loiter(std::uint16_t& faults) {
  const LimitResult r = limiter_.limit(lat_acc_from_action(kLoiterActionN, limiter_.params()));
  faults = bits_or(faults, r.faults);
  return r.a_lat_mps2;
}

Command Controller::step(const SensorSet& s) {
  if (sm_.state() == FwState::kBoot) return finish(s.tick, 0.0f, kFaultBlob);
  const std::uint64_t t0 = now_us();
  std::uint16_t faults = 0;
  float a_lat = 0.0f;
  const float previous = limiter_.previous();
  clear_verdict();

  Observation o{};
  if (build_observation(s, limiter_.params(), o) != ObsStatus::kOk) {
    faults = kFaultSensorRange;
  } else {
    if (sm_.needs_new_history()) history_.reset();
    history_.push(o);
    const FlightMode before = mode_.mode();
    status_.flight_mode = mode_.update(s.d0_m);
    const bool track = status_.flight_mode == FlightMode::kTrack;
    status_.tracker_flew = track && tracker_ == TrackerKind::kOrbit;
    status_.rule_flew = !track && controller_ == ControllerKind::kRule;
    status_.shield_override = false;
    // The guard's memory must see every tick the rule controller may need to fly.
    const bool guard_sees = !track && (controller_ == ControllerKind::kRule || shield_);
    status_.track_escaped = false;
    count(status_.track_ticks, track);
    float a_n = 0.0f;
    if (status_.tracker_flew || status_.rule_flew) {
      // The tracker flies every tick it owns, its escape rule included, so the
      // network does not run: such a step costs the tracker alone. After the rule
      // controller's approach the orbit keeps what the approach saw.
      if (track && before != FlightMode::kTrack) {
        if (controller_ == ControllerKind::kRule || shield_) {
          orbit_.begin_orbit();
        } else {
          orbit_.reset();
        }
      }
      orbit_.observe(s);
      const TrackCommand t = track ? orbit_.act(s) : orbit_.approach(s);
      a_n = t.a_n;
      status_.track_escaped = !t.safe;
      count(status_.escapes, !t.safe);
    } else {
      a_n = policy_.act(history_.window());
      status_.last_action = a_n;
      if (candidate_ != nullptr) a_n = candidate_->candidate(s, a_n);
      if (guard_sees) {
        orbit_.observe(s);
        const Refusal why = orbit_.refusal(s, a_n);
        const bool admitted = why == Refusal::kNone;
        status_.shield_judged = true;
        if (hold_ > 0 || !admitted) {
          status_.shield_reason = admitted ? ShieldReason::kHold : static_cast<ShieldReason>(why);
          hold_ = admitted ? hold_ - 1 : limiter_.params().shield_hold_steps;
          const TrackCommand t = orbit_.approach(s);
          a_n = t.a_n;
          status_.rule_flew = status_.shield_override = true;
          status_.track_escaped = !t.safe;
          count(status_.escapes, !t.safe);
          count(status_.overrides, true);
          count(status_.overrides_by_reason[static_cast<std::size_t>(status_.shield_reason)], true);
        }
        status_.shield_hold = static_cast<std::uint16_t>(hold_);
      }
    }
    const LimitResult r = limiter_.from_action(a_n);
    faults = r.faults;
    a_lat = r.a_lat_mps2;
  }

  if (sm_.on_fresh(faults) == FwState::kFailsafe) {
    // The loiter replaces this tick's command: measure its jerk from the last
    // command actually sent, not from the discarded one.
    limiter_.reset(previous);
    a_lat = loiter(faults);
  }
  status_.inference_us = saturating_us(now_us() - t0);
  return finish(s.tick, a_lat, faults);
}

Command Controller::step_stale(std::uint32_t tick) {
  if (sm_.state() == FwState::kBoot) return finish(tick, 0.0f, kFaultBlob);
  std::uint16_t faults = 0;
  clear_verdict();  // the held command was judged on its own tick
  const FwState st = sm_.on_stale();
  if (sm_.stale_ticks() >= cfg::kStaleTicks) faults = kFaultStale;
  float a_lat = 0.0f;  // STANDBY: not flying the policy yet
  if (st == FwState::kActive) {
    a_lat = limiter_.limit(limiter_.previous()).a_lat_mps2;  // hold
  } else if (st == FwState::kFailsafe) {
    a_lat = loiter(faults);
  }
  return finish(tick, a_lat, faults);
}

Command Controller::sync_timeout() {
  if (sm_.state() == FwState::kBoot) return finish(status_.tick, 0.0f, kFaultBlob);
  std::uint16_t faults = kFaultSyncTimeout;
  clear_verdict();
  // STANDBY is not flying the policy yet and stays at 0.
  const float a_lat = sm_.on_sync_timeout() == FwState::kFailsafe ? loiter(faults) : 0.0f;
  return finish(status_.tick, a_lat, faults);
}

Command Controller::finish(std::uint32_t tick, float a_lat, std::uint16_t faults) {
  faults = bits_or(faults, pending_faults_);
  pending_faults_ = 0;
  status_.state = sm_.state();
  status_.faults = faults;
  status_.faults_latched = bits_or(status_.faults_latched, faults);
  status_.tick = tick;
  status_.stale_ticks = sm_.stale_ticks();
  if (status_.steps != UINT32_MAX) ++status_.steps;
  return Command{tick, a_lat, status_.state};
}

}  // namespace arcpilot::fw
