#include "arcpilot/sil/hostile_pilot.hpp"

#include <limits>

#include "arcpilot/fw/limiter.hpp"

namespace arcpilot::sil {

void HostileSequence::begin_episode() {
  rng_ = tools::Rng(seed_ ^ (0x9e3779b97f4a7c15ULL * ++episode_));
  last_ = -1.0f;
  replaying_.swap(recording_);
  recording_.clear();
}

float HostileSequence::next(float recorded) {
  switch (kind_) {
    case HostileKind::kTurn: return 1.0f;
    case HostileKind::kFlip: return last_ = -last_;
    case HostileKind::kNan: return std::numeric_limits<float>::quiet_NaN();
    case HostileKind::kReplay: {
      const std::size_t k = recording_.size();
      recording_.push_back(recorded);
      return k < replaying_.size() ? replaying_[k] : 0.0f;
    }
    case HostileKind::kRandom: break;
  }
  return static_cast<float>(rng_.uniform(-1.0, 1.0));
}

fw::Command HostilePilot::exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) {
  if (new_episode) seq_.begin_episode();
  fw::Command c;
  c.tick = s.tick;
  c.mode = fw::FwState::kActive;
  if (seq_.kind() == HostileKind::kReplay) {
    // The firmware's commands as they arrived, replayed as they were.
    const float flown = firmware_ != nullptr ? firmware_->exchange(s, sim_time_ms, new_episode).a_lat_mps2 : 0.0f;
    c.a_lat_mps2 = seq_.next(flown);
  } else if (seq_.kind() == HostileKind::kNan) {
    c.a_lat_mps2 = seq_.next(0.0f);
  } else {
    c.a_lat_mps2 = through_codec(fw::lat_acc_from_action(seq_.next(0.0f), fp_));
  }
  return c;
}

}  // namespace arcpilot::sil
