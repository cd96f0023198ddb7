// Values that cross between the bus decoder, the controller and the status
// report. Units are SI; angles in radians.
#pragma once

#include <array>
#include <cstdint>

#include "arcpilot/fw/arch.hpp"

namespace arcpilot::fw {

// One normalised observation (SPEC §2), and the policy's input window h_t of
// kWindow of them: [0] oldest .. [kWindow - 1] newest.
using Observation = std::array<float, arch::kObsDim>;
using ObsWindow = std::array<Observation, arch::kWindow>;

// One complete sensor set for one tick, as assembled from the bus.
struct SensorSet {
  std::uint32_t tick = 0;
  float psi_rad = 0;                          // UAV heading, world frame
  float speed_mps = 0;                        // UAV ground speed
  float chi_rad = 0;                          // world-frame bearing UAV -> target
  float d0_m = 0;                             // distance UAV -> target
  std::array<float, arch::kRays> ranges_m{};  // d1..d9, beta_i = -pi/2 + i*pi/8
};

enum class FwState : std::uint8_t { kBoot = 0, kStandby = 1, kActive = 2, kFailsafe = 3 };

// Fault bits, visible in the status frame. Latched bits clear only at re-arm.
enum FaultBit : std::uint16_t {
  kFaultBlob = 1u << 0,         // blob missing or rejected: never arms
  kFaultNonFinite = 1u << 1,    // policy produced NaN/Inf: command forced to 0
  kFaultStale = 1u << 2,        // no fresh complete sensor set for cfg::kStaleTicks ticks
  kFaultBusDecode = 1u << 3,    // a malformed frame was seen since the last status
  kFaultLimiter = 1u << 4,      // limiter clipped the command this tick
  kFaultSensorRange = 1u << 5,  // a sensor value outside its physical range
  kFaultSyncTimeout = 1u << 6,  // watchdog: no SYNC accepted for cfg::kSyncTimeoutUs
};

// What the firmware commands for a tick.
struct Command {
  std::uint32_t tick = 0;
  float a_lat_mps2 = 0;  // lateral acceleration, + turns left (counter-clockwise)
  FwState mode = FwState::kBoot;
};

}  // namespace arcpilot::fw
