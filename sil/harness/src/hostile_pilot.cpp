#include "arcpilot/sil/hostile_pilot.hpp"

#include <limits>

#include "arcpilot/fw/limiter.hpp"

namespace arcpilot::sil {
fw::Command HostilePilot::exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) {
  if (new_episode) {
    rng_ = tools::Rng(seed_ ^ (0x9e3779b97f4a7c15ULL * ++episode_));
    last_ = -1.0f;
    replaying_.swap(recording_);
    recording_.clear();
  }
  fw::Command c;
  c.tick = s.tick;
  c.mode = fw::FwState::kActive;
  switch (kind_) {
    case HostileKind::kTurn: c.a_lat_mps2 = through_codec(fw::lat_acc_from_action(1.0f, fp_)); break;
    case HostileKind::kFlip:
      last_ = -last_;
      c.a_lat_mps2 = through_codec(fw::lat_acc_from_action(last_, fp_));
      break;
    case HostileKind::kNan: c.a_lat_mps2 = std::numeric_limits<float>::quiet_NaN(); break;
    case HostileKind::kReplay: {
      const std::size_t k = recording_.size();
      recording_.push_back(firmware_ != nullptr ? firmware_->exchange(s, sim_time_ms, new_episode).a_lat_mps2 : 0.0f);
      c.a_lat_mps2 = k < replaying_.size() ? replaying_[k] : 0.0f;
      break;
    }
    case HostileKind::kRandom:
      c.a_lat_mps2 = through_codec(fw::lat_acc_from_action(static_cast<float>(rng_.uniform(-1.0, 1.0)), fp_));
      break;
  }
  return c;
}

void HostileCandidates::begin_episode() {
  rng_ = tools::Rng(seed_ ^ (0x9e3779b97f4a7c15ULL * ++episode_));
  last_ = -1.0f;
  replaying_.swap(recording_);
  recording_.clear();
}

float HostileCandidates::candidate(const fw::SensorSet&, float policy_a_n) {
  switch (kind_) {
    case HostileKind::kTurn: return 1.0f;
    case HostileKind::kFlip: return last_ = -last_;
    case HostileKind::kNan: return std::numeric_limits<float>::quiet_NaN();
    case HostileKind::kReplay: {
      const std::size_t k = recording_.size();
      recording_.push_back(policy_a_n);
      return k < replaying_.size() ? replaying_[k] : 0.0f;
    }
    case HostileKind::kRandom: break;
  }
  return static_cast<float>(rng_.uniform(-1.0, 1.0));
}

}  // namespace arcpilot::sil
