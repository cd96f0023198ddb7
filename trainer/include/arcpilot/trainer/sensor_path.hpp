// The world's measurements as the firmware receives them, and the firmware's
// command as the world applies it. Values pass through the CAN fields' fixed
// point (protocol.hpp), so that training, `eval` and the SIL see the same bits.
#pragma once

#include <cstdint>

#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/fw/types.hpp"
#include "arcpilot/world/sensors.hpp"

namespace arcpilot::trainer {

fw::SensorSet sensor_set_on_bus(const world::Sensors& s, const world::UavState& u, std::uint32_t tick);

// a_lat as the command frame carries it.
float command_on_bus(float a_lat_mps2);

// Heading change the world applies for a commanded a_lat (eq. 18 inverted).
double heading_change_for_command(float a_lat_mps2, const fw::FlightParams& p);

}  // namespace arcpilot::trainer
