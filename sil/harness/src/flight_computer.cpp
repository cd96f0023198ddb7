#include "arcpilot/sil/flight_computer.hpp"

#include <array>

#include "arcpilot/fw/can_codec.hpp"

namespace arcpilot::sil {

namespace proto = fw::proto;

fw::SensorSet through_codec(const fw::SensorSet& s) {
  fw::SensorSet out = s;
  std::array<hal::CanFrame, proto::kSensorFrames> frames;
  (void)proto::encode_sensor_frames(s, s.tick, frames);
  for (const hal::CanFrame& f : frames) {
    proto::NavMsg nav;
    proto::TargetMsg tgt;
    proto::RangesMsg r;
    if (proto::decode(f, nav) == proto::DecodeStatus::kOk) {
      out.psi_rad = nav.psi_rad;
      out.speed_mps = nav.speed_mps;
    } else if (proto::decode(f, tgt) == proto::DecodeStatus::kOk) {
      out.chi_rad = tgt.chi_rad;
      out.d0_m = tgt.d0_m;
    } else if (proto::decode(f, r) == proto::DecodeStatus::kOk) {
      for (std::size_t i = 0; i < proto::kRangesPerFrame; ++i)
        out.ranges_m[r.group * proto::kRangesPerFrame + i] = r.d_m[i];
    }
  }
  return out;
}

float through_codec(float a_lat_mps2) {
  hal::CanFrame f;
  (void)proto::encode(proto::CommandMsg{0, a_lat_mps2, fw::FwState::kActive}, f);  // clamping is the bus's, modelled
  proto::CommandMsg back;
  return proto::decode(f, back) == proto::DecodeStatus::kOk ? back.a_lat_mps2 : 0.0f;
}

const char* shield_state_name(ShieldState s) {
  switch (s) {
    case ShieldState::kPass: return "pass";
    case ShieldState::kOverride: return "override";
    case ShieldState::kNone: break;
  }
  return "";
}

ShieldState InProcessFirmware::shield_state() const {
  if (!ctrl_->shield()) return ShieldState::kNone;
  return ctrl_->status().shield_override ? ShieldState::kOverride : ShieldState::kPass;
}

InProcessFirmware::InProcessFirmware(std::span<const std::uint8_t> blob)
    : flash_(blob), ctrl_(std::make_unique<fw::Controller>()), error_(ctrl_->init(flash_.bytes())) {}

fw::Command InProcessFirmware::exchange(const fw::SensorSet& s, std::uint32_t, bool new_episode) {
  if (new_episode) ctrl_->reset_episode();
  fw::Command c = ctrl_->step(through_codec(s));
  c.a_lat_mps2 = through_codec(c.a_lat_mps2);
  return c;
}

}  // namespace arcpilot::sil

namespace arcpilot::sil {

fw::Command BusFirmware::exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) {
  const fw::Command c = lockstep_.exchange(s, sim_time_ms, new_episode);
  if (lockstep_.consecutive_misses() >= max_misses_) {
    throw FirmwareUnresponsive("the firmware missed " + std::to_string(lockstep_.consecutive_misses()) +
                               " deadlines in a row (hung, or gone from the bus)");
  }
  return c;
}

}  // namespace arcpilot::sil
