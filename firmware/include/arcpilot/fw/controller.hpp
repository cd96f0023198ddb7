// One control step: observation -> history -> inference -> limiter, under the
// state machine. The bus codec around it (protocol.hpp) calls step() when a
// SYNC closes a fresh complete sensor set and step_stale() when a SYNC comes
// without one. No heap: a Controller is a plain object, usually a static.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/fw/history.hpp"
#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/fw/named.hpp"
#include "arcpilot/fw/orbit_tracker.hpp"
#include "arcpilot/fw/policy.hpp"
#include "arcpilot/fw/state_machine.hpp"
#include "arcpilot/fw/types.hpp"
#include "arcpilot/hal/clock.hpp"

namespace arcpilot::fw {

// Who flies APPROACH: the policy, or the rule controller (OrbitTracker::approach;
// SPEC §7's rule-based pilot flying alone). TRACK is the tracker's (set_tracker).
enum class ControllerKind : std::uint8_t { kPolicy = 0, kRule = 1 };
inline constexpr Named<ControllerKind> kControllerNames[] = {{ControllerKind::kPolicy, "policy"},
                                                             {ControllerKind::kRule, "rule"}};
constexpr const char* controller_name(ControllerKind k) { return name_of(kControllerNames, k); }
// False (and `out` untouched) for anything but "policy" or "rule".
constexpr bool parse_controller(std::string_view name, ControllerKind& out) {
  return parse_named(kControllerNames, name, out);
}

// A stand-in for the policy's APPROACH output, so that the shield can be tested
// without the policy (SPEC §7's hostile pilots, sil/hostile_pilot.hpp). Called
// each APPROACH step the policy flies, after the network, with its a_n; what it
// returns is the command the shield then judges.
class CandidateSource {
 public:
  virtual float candidate(const SensorSet& s, float policy_a_n) = 0;

 protected:
  ~CandidateSource() = default;
};

// Why the shield overrode the policy's command (kNone: it did not): the guard's
// Refusal, or kHold: admitted, but the hold after an override runs on.
enum class ShieldReason : std::uint8_t { kNone = 0, kNonFinite = 1, kChord = 2, kNoEscape = 3, kHold = 4 };
inline constexpr std::size_t kShieldReasonCount = 5;
inline constexpr Named<ShieldReason> kShieldReasonNames[] = {{ShieldReason::kNone, "none"},
                                                             {ShieldReason::kNonFinite, "non_finite"},
                                                             {ShieldReason::kChord, "chord"},
                                                             {ShieldReason::kNoEscape, "no_escape"},
                                                             {ShieldReason::kHold, "hold"}};
constexpr const char* shield_reason_name(ShieldReason r) { return name_of(kShieldReasonNames, r); }
static_assert(static_cast<int>(Refusal::kNoEscape) == static_cast<int>(ShieldReason::kNoEscape));

// Everything the status, health, flight and shield frames report.
struct Status {
  FwState state = FwState::kBoot;
  std::uint16_t faults = 0;               // FaultBit raised by the latest step (or kFaultBlob)
  std::uint16_t faults_latched = 0;       // OR of all since the last arm (init / reset_episode)
  BlobError blob_error = BlobError::kOk;  // result of the last init()
  std::uint32_t blob_crc = 0;             // CRC32 of the loaded blob, 0 when none
  std::uint32_t tick = 0;                 // tick of the latest step / step_stale
  std::uint32_t steps = 0;                // step(), step_stale(), sync_timeout() calls since init, saturating
  std::uint32_t stale_ticks = 0;          // consecutive ticks without a fresh set
  std::uint32_t inference_us = 0;         // duration of the latest step()'s compute path
  float last_action = 0;                  // a_n of the latest inference (NaN if it was NaN)
  FlightMode flight_mode = FlightMode::kApproach;
  bool tracker_flew = false;     // the orbit tracker, not the policy, flew the latest step
  bool track_escaped = false;    // ... with its escape rule: no orbit was clear
  bool rule_flew = false;        // the rule controller flew the latest step's APPROACH
  bool shield_override = false;  // ... because the shield overrode the policy's command
  bool shield_judged = false;    // the shield judged the latest step's command (on, APPROACH, the policy flying)
  ShieldReason shield_reason = ShieldReason::kNone;  // ... and why it overrode it
  std::uint16_t shield_hold = 0;  // admitted steps the rule controller still flies before handing back
  std::uint32_t overrides = 0;    // steps the shield overrode since the arm, saturating
  std::array<std::uint32_t, kShieldReasonCount> overrides_by_reason{};  // ... by ShieldReason ([0] stays 0)
  std::uint32_t track_ticks = 0;  // steps in TRACK since the arm (reset_episode / init), saturating
  std::uint32_t escapes = 0;      // steps the escape rule flew since the arm (TRACK or the rule's APPROACH), saturating
};

class Controller {
 public:
  // `clock` times each step for Status::inference_us; nullptr reports 0.
  explicit Controller(const hal::Clock* clock = nullptr) : clock_(clock) {}

  // Checks and loads the blob. kOk: STANDBY, the blob's FlightParams in force.
  // Anything else: BOOT with kFaultBlob, and the error kept in the status.
  // The policy reads weights in place: `flash` must outlive the Controller.
  BlobError init(std::span<const std::uint8_t> flash);

  // A fresh complete sensor set for tick s.tick: the whole control step.
  // STANDBY/FAILSAFE -> ACTIVE with a new history, unless the set or the
  // policy output raises a fault (-> FAILSAFE, loiter command).
  Command step(const SensorSet& s);

  // A SYNC for `tick` came without a fresh complete set. ACTIVE holds its
  // last command, and turns FAILSAFE (loiter) on the cfg::kStaleTicks-th in a row.
  Command step_stale(std::uint32_t tick);

  // The watchdog: no SYNC accepted for cfg::kSyncTimeoutUs. ACTIVE turns
  // FAILSAFE (loiter, kFaultSyncTimeout); other states keep their command.
  // The command carries the tick of the latest step.
  Command sync_timeout();

  // Re-arm for a new episode: STANDBY, history and latched faults cleared,
  // command reference back to 0. The blob stays loaded.
  void reset_episode();

  // Who flies TRACK (docs/CONTROL.md, "Tracking"). Takes effect at the next step.
  void set_tracker(TrackerKind k) { tracker_ = k; }
  TrackerKind tracker() const { return tracker_; }
  // The shield (SPEC §7): in APPROACH the policy's command flies only when the
  // rule controller's guard admits it, else the rule controller's flies. Takes
  // effect at the next step.
  void set_shield(bool on) { shield_ = on; }
  bool shield() const { return shield_; }
  // Testing only: the policy's commands replaced (nullptr: the policy's own).
  void set_candidate_source(CandidateSource* src) { candidate_ = src; }
  // Who flies APPROACH. Takes effect at the next step.
  void set_controller(ControllerKind k) { controller_ = k; }
  ControllerKind controller() const { return controller_; }

  // Report-only faults seen outside the controller (kFaultBusDecode): shown by
  // the next step's status, no state change.
  void note_faults(std::uint16_t bits) { pending_faults_ = static_cast<std::uint16_t>(pending_faults_ | bits); }

  const Status& status() const { return status_; }
  const FlightParams& params() const { return limiter_.params(); }
  const Policy& policy() const { return policy_; }
  const History& history() const { return history_; }
  const OrbitTracker& orbit() const { return orbit_; }

 private:
  Command finish(std::uint32_t tick, float a_lat, std::uint16_t faults);
  float loiter(std::uint16_t& faults);
  // A step the shield does not judge (stale, timed out, bad sensors) reports no verdict.
  void clear_verdict() {
    status_.shield_judged = false;
    status_.shield_reason = ShieldReason::kNone;
  }
  std::uint64_t now_us() const { return clock_ != nullptr ? clock_->now_us() : 0; }

  const hal::Clock* clock_;
  Policy policy_{};
  History history_{};
  Limiter limiter_{};
  StateMachine sm_{};
  FlightModeSwitch mode_{};
  OrbitTracker orbit_{};
  TrackerKind tracker_ = TrackerKind::kOrbit;
  ControllerKind controller_ = ControllerKind::kPolicy;
  bool shield_ = false;
  CandidateSource* candidate_ = nullptr;
  std::uint32_t hold_ = 0;  // steps the rule controller keeps flying after an override
  Status status_{};
  std::uint16_t pending_faults_ = 0;
};

}  // namespace arcpilot::fw
