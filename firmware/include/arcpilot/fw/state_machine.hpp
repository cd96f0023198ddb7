// The control state machine (SPEC §4):
//   BOOT    --blob valid-->                 STANDBY
//   STANDBY --fresh set, no fault-->        ACTIVE
//   ACTIVE  --cfg::kStaleTicks stale ticks in a row, a fault, or the SYNC watchdog-->  FAILSAFE
//   FAILSAFE --fresh set, no fault-->       ACTIVE (the history restarts)
// A fault on a fresh set sends STANDBY and ACTIVE to FAILSAFE too. A bad blob
// keeps BOOT forever. Pure logic: the Controller feeds it one event per tick.
#pragma once

#include <cstdint>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/types.hpp"

namespace arcpilot::fw {

// Faults that take the controller to FAILSAFE. kFaultLimiter (a clipped command)
// and kFaultBusDecode (a frame the decoder ignored) are reported, not acted on.
inline constexpr std::uint16_t kFailsafeFaults = kFaultNonFinite | kFaultStale | kFaultSensorRange | kFaultSyncTimeout;

// The FAILSAFE loiter: a constant left turn at the policy's full action
// (a_n = +1, turn radius 0.5 V dt cot(a_max / 2) = 19.1 m at the defaults, the
// circle SPEC's start rule keeps clear), bounded by the airframe and jerk limits.
inline constexpr float kLoiterActionN = 1.0f;

const char* state_name(FwState s);

class StateMachine {
 public:
  // Result of init: BOOT -> STANDBY on a valid blob; a bad one leaves BOOT.
  void on_blob(bool valid);

  // A fresh complete sensor set was processed; `faults` are the bits it raised.
  // Returns the new state. Resets the stale count.
  FwState on_fresh(std::uint16_t faults);

  // A tick passed without a fresh complete set. ACTIVE goes to FAILSAFE on the
  // cfg::kStaleTicks-th consecutive one. Returns the new state.
  FwState on_stale();

  // No SYNC was accepted for cfg::kSyncTimeoutUs: ACTIVE goes to FAILSAFE.
  // Returns the new state.
  FwState on_sync_timeout();

  // Re-arm for a new episode: STANDBY when a blob is loaded, else BOOT.
  void rearm();

  FwState state() const { return state_; }
  std::uint32_t stale_ticks() const { return stale_ticks_; }
  // Whether a fresh set processed now starts a new history (first set after
  // STANDBY or FAILSAFE).
  bool needs_new_history() const { return state_ != FwState::kActive; }

 private:
  FwState state_ = FwState::kBoot;
  bool blob_ok_ = false;
  std::uint32_t stale_ticks_ = 0;
};

}  // namespace arcpilot::fw
