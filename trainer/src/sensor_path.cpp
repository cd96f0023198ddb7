#include "arcpilot/trainer/sensor_path.hpp"

#include "arcpilot/fw/can_codec.hpp"
#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/fw/protocol.hpp"

namespace arcpilot::trainer {

namespace proto = fw::proto;

namespace {

float on_bus(const proto::SignalDef& sig, double v) {
  std::int64_t raw = 0;
  (void)proto::to_raw(sig, v, raw);  // clamped as on the bus: that is what is modelled
  return proto::to_physical(sig, raw);
}

const proto::SignalDef& signal(proto::Msg m, std::size_t i) { return proto::signals_of(proto::message(m))[i]; }

}  // namespace

fw::SensorSet sensor_set_on_bus(const world::Sensors& s, const world::UavState& u, std::uint32_t tick) {
  fw::SensorSet out;
  out.tick = tick;
  out.psi_rad = on_bus(signal(proto::Msg::kNav, 1), u.psi);
  out.speed_mps = on_bus(signal(proto::Msg::kNav, 2), cfg::kSpeed);
  out.chi_rad = on_bus(signal(proto::Msg::kTarget, 1), s.chi);
  out.d0_m = on_bus(signal(proto::Msg::kTarget, 2), s.d0);
  constexpr proto::Msg kRangeMsgs[] = {proto::Msg::kRangesA, proto::Msg::kRangesB, proto::Msg::kRangesC};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    out.ranges_m[i] =
        on_bus(signal(kRangeMsgs[i / proto::kRangesPerFrame], 1 + i % proto::kRangesPerFrame), s.ranges[i]);
  }
  return out;
}

float command_on_bus(float a_lat_mps2) { return on_bus(signal(proto::Msg::kCommand, 1), a_lat_mps2); }

double heading_change_for_command(float a_lat_mps2, const fw::FlightParams& p) {
  return static_cast<double>(fw::heading_change_from_lat_acc(a_lat_mps2, p));
}

}  // namespace arcpilot::trainer
