#include "arcpilot/sil/flight_computer.hpp"

#include <cstring>

#include "arcpilot/fw/can_codec.hpp"

namespace arcpilot::sil {

namespace proto = fw::proto;

fw::SensorSet through_codec(const fw::SensorSet& s) {
  const std::uint16_t t16 = proto::tick16(s.tick);
  hal::CanFrame f;
  fw::SensorSet out = s;
  proto::NavMsg nav;
  proto::encode(proto::NavMsg{t16, s.psi_rad, s.speed_mps}, f);
  if (proto::decode(f, nav) == proto::DecodeStatus::kOk) {
    out.psi_rad = nav.psi_rad;
    out.speed_mps = nav.speed_mps;
  }
  proto::TargetMsg tgt;
  proto::encode(proto::TargetMsg{t16, s.chi_rad, s.d0_m}, f);
  if (proto::decode(f, tgt) == proto::DecodeStatus::kOk) {
    out.chi_rad = tgt.chi_rad;
    out.d0_m = tgt.d0_m;
  }
  for (std::uint8_t g = 0; g < proto::kRangeFrames; ++g) {
    proto::RangesMsg r;
    r.group = g;
    r.tick16 = t16;
    for (std::size_t i = 0; i < proto::kRangesPerFrame; ++i) r.d_m[i] = s.ranges_m[g * proto::kRangesPerFrame + i];
    proto::encode(r, f);
    proto::RangesMsg back;
    if (proto::decode(f, back) == proto::DecodeStatus::kOk) {
      for (std::size_t i = 0; i < proto::kRangesPerFrame; ++i) {
        out.ranges_m[g * proto::kRangesPerFrame + i] = back.d_m[i];
      }
    }
  }
  return out;
}

float through_codec(float a_lat_mps2) {
  hal::CanFrame f;
  proto::encode(proto::CommandMsg{0, a_lat_mps2, fw::FwState::kActive}, f);
  proto::CommandMsg back;
  return proto::decode(f, back) == proto::DecodeStatus::kOk ? back.a_lat_mps2 : 0.0f;
}

InProcessFirmware::InProcessFirmware(std::span<const std::uint8_t> blob)
    : flash_((blob.size() + 15) / 16), ctrl_(std::make_unique<fw::Controller>()) {
  if (!blob.empty()) std::memcpy(flash_.data(), blob.data(), blob.size());
  error_ = ctrl_->init({reinterpret_cast<const std::uint8_t*>(flash_.data()), blob.size()});
}

fw::Command InProcessFirmware::exchange(const fw::SensorSet& s, std::uint32_t, bool new_episode) {
  if (new_episode) ctrl_->reset_episode();
  fw::Command c = ctrl_->step(through_codec(s));
  c.a_lat_mps2 = through_codec(c.a_lat_mps2);
  return c;
}

}  // namespace arcpilot::sil
