// Raw sensor values -> the network's normalised observation (SPEC §2). This is
// the one copy: the firmware, the trainer and the SIL all call it.
#pragma once

#include <array>
#include <cstdint>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/fw/types.hpp"

namespace arcpilot::fw {

// Index of each field in an Observation (types.hpp):
// o = [(psi+pi)/2pi, (chi+pi)/2pi, min(d0,D0)/D0, d1/d_max .. d9/d_max], each in [0, 1].
inline constexpr std::size_t kObsPsi = 0;
inline constexpr std::size_t kObsChi = 1;
inline constexpr std::size_t kObsD0 = 2;
inline constexpr std::size_t kObsRay0 = 3;  // d1 is at kObsRay0, d9 at kObsRay0 + 8

enum class [[nodiscard]] ObsStatus : std::uint8_t{
    kOk = 0,
    kNonFinite = 1,   // a NaN or infinite input; its slot is written as 0
    kOutOfRange = 2,  // a negative distance or speed; clamped to 0
};
const char* obs_status_message(ObsStatus s);

// Maps an angle to (-pi, pi]. Finite input only (NaN stays NaN).
float wrap_angle(float rad);

// Normalises one sensor set into `out` (always finite and in [0, 1]). Angles are
// wrapped first; d0 and ranges are clamped to their normalisation range. A
// non-finite input beats an out-of-range one in the returned status.
ObsStatus build_observation(const SensorSet& s, const FlightParams& p, Observation& out);

// The reverse conversions, for logs and recorded windows: what physical value
// an observation slot stands for (after the clamp, so not always the raw input).
struct ObservedValues {
  float psi_rad;
  float chi_rad;
  float d0_m;
  std::array<float, arch::kRays> ranges_m;
};
ObservedValues observed_values(const Observation& o, const FlightParams& p);

}  // namespace arcpilot::fw
