#include "arcpilot/fw/state_machine.hpp"

#include <cstdint>

namespace arcpilot::fw {

const char* state_name(FwState s) {
  switch (s) {
    case FwState::kBoot: return "BOOT";
    case FwState::kStandby: return "STANDBY";
    case FwState::kActive: return "ACTIVE";
    case FwState::kFailsafe: return "FAILSAFE";
  }
  return "UNKNOWN";
}

void StateMachine::on_blob(bool valid) {
  blob_ok_ = valid;
  stale_ticks_ = 0;
  state_ = valid ? FwState::kStandby : FwState::kBoot;
}

FwState StateMachine::on_fresh(std::uint16_t faults) {
  if (state_ == FwState::kBoot) return state_;
  stale_ticks_ = 0;
  state_ = (faults & kFailsafeFaults) != 0 ? FwState::kFailsafe : FwState::kActive;
  return state_;
}

FwState StateMachine::on_stale() {
  if (state_ == FwState::kBoot) return state_;
  if (stale_ticks_ != UINT32_MAX) ++stale_ticks_;  // saturate, never wrap back to fresh
  if (state_ == FwState::kActive && stale_ticks_ >= cfg::kStaleTicks) state_ = FwState::kFailsafe;
  return state_;
}

FwState StateMachine::on_sync_timeout() {
  if (state_ == FwState::kActive) state_ = FwState::kFailsafe;
  return state_;
}

void StateMachine::rearm() {
  stale_ticks_ = 0;
  state_ = blob_ok_ ? FwState::kStandby : FwState::kBoot;
}

}  // namespace arcpilot::fw
