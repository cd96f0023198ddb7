// Encode and decode the protocol's messages (protocol.hpp) to and from CAN frames.
// Encoding clamps what does not fit and says so; decoding rejects whole frames.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "arcpilot/fw/protocol.hpp"
#include "arcpilot/fw/types.hpp"
#include "arcpilot/hal/can.hpp"

namespace arcpilot::fw::proto {

enum class [[nodiscard]] EncodeStatus : std::uint8_t{
    kOk = 0,
    kClamped = 1,    // a value outside its field's range was clamped to the range
    kNotFinite = 2,  // NaN (sent as 0, or the nearest valid value) or infinity (clamped)
};

enum class [[nodiscard]] DecodeStatus : std::uint8_t{
    kOk = 0,
    kUnknownId = 1,   // not in the table (or extended/remote), or not the expected message
    kWrongDlc = 2,    // DLC is not the message's DLC
    kOutOfRange = 3,  // a field's raw value lies outside its valid range
};

const char* to_string(EncodeStatus s);
const char* to_string(DecodeStatus s);

// SIL -> firmware. Data frames carry the low 16 bits of their tick.
struct NavMsg {
  std::uint16_t tick16 = 0;
  float psi_rad = 0;
  float speed_mps = 0;
};
struct TargetMsg {
  std::uint16_t tick16 = 0;
  float chi_rad = 0;
  float d0_m = 0;
};
struct RangesMsg {
  std::uint8_t group = 0;  // 0: d1..d3, 1: d4..d6, 2: d7..d9
  std::uint16_t tick16 = 0;
  std::array<float, kRangesPerFrame> d_m{};
};
struct SyncMsg {
  std::uint32_t tick = 0;
  std::uint32_t sim_time_ms = 0;  // since the episode start, 24 bits
  std::uint8_t flags = 0;         // kSyncNewEpisode
};

// Firmware -> SIL.
struct CommandMsg {
  std::uint32_t tick = 0;
  float a_lat_mps2 = 0;
  FwState mode = FwState::kBoot;
};
struct StatusMsg {
  std::uint32_t tick = 0;
  FwState state = FwState::kBoot;
  std::uint8_t blob_error = 0;
  std::uint16_t faults = 0;
};
struct HealthMsg {
  std::uint16_t tick16 = 0;
  std::uint16_t inference_us = 0;
  std::uint32_t blob_crc = 0;
};
struct DiagMsg {
  std::uint16_t tick16 = 0;
  std::uint16_t frames_rejected = 0;
  std::uint16_t syncs_stale = 0;
  std::uint16_t bus_errors = 0;
};
// Pilot: who flew the step.
inline constexpr std::uint8_t kPilotPolicy = 0;
inline constexpr std::uint8_t kPilotOrbit = 1;
inline constexpr std::uint8_t kPilotEscape = 2;
inline constexpr std::uint8_t kPilotRule = 3;      // the rule controller's APPROACH (--controller rule)
inline constexpr std::uint8_t kPilotOverride = 4;  // the same, because the shield refused the policy's command
struct FlightMsg {
  std::uint16_t tick16 = 0;
  std::uint8_t mode = 0;  // FlightMode
  std::uint8_t pilot = kPilotPolicy;
  std::uint16_t track_ticks = 0;
  std::uint16_t escapes = 0;
};

// State: the shield on the step. Reason: fw::ShieldReason's values.
inline constexpr std::uint8_t kShieldIdle = 0;  // not judging: off, TRACK, or the rule controller flying
inline constexpr std::uint8_t kShieldPass = 1;
inline constexpr std::uint8_t kShieldOverride = 2;
struct ShieldMsg {
  std::uint16_t tick16 = 0;
  std::uint8_t state = kShieldIdle;
  std::uint8_t reason = 0;
  std::uint16_t overrides = 0;
  std::uint16_t hold = 0;
};

inline constexpr std::uint16_t tick16(std::uint32_t tick) { return static_cast<std::uint16_t>(tick & 0xFFFFu); }

// Field level: raw little-endian integers, and physical <-> raw with clamping.
std::int64_t read_raw(const hal::CanFrame& f, const SignalDef& s);
void write_raw(hal::CanFrame& f, const SignalDef& s, std::int64_t raw);
EncodeStatus to_raw(const SignalDef& s, double physical, std::int64_t& raw);
float to_physical(const SignalDef& s, std::int64_t raw);

// Checks ID, DLC and every field's range against the table.
DecodeStatus validate(const hal::CanFrame& f, const MessageDef*& def);

// Encoders fill the whole frame (ID, DLC 8, all bytes).
EncodeStatus encode(const NavMsg& m, hal::CanFrame& f);
EncodeStatus encode(const TargetMsg& m, hal::CanFrame& f);
EncodeStatus encode(const RangesMsg& m, hal::CanFrame& f);  // group > 2 clamps to 2
EncodeStatus encode(const SyncMsg& m, hal::CanFrame& f);
EncodeStatus encode(const CommandMsg& m, hal::CanFrame& f);
EncodeStatus encode(const StatusMsg& m, hal::CanFrame& f);
EncodeStatus encode(const HealthMsg& m, hal::CanFrame& f);
EncodeStatus encode(const DiagMsg& m, hal::CanFrame& f);
EncodeStatus encode(const FlightMsg& m, hal::CanFrame& f);
EncodeStatus encode(const ShieldMsg& m, hal::CanFrame& f);

// A tick's sensor frames as a SIL sends them: NavState, TargetRel, RangesA/B/C,
// each stamped with the low 16 bits of `tick` (the set's own tick is ignored).
// Returns the worst status of the five.
inline constexpr std::size_t kSensorFrames = 2 + kRangeFrames;
EncodeStatus encode_sensor_frames(const SensorSet& s, std::uint32_t tick, std::span<hal::CanFrame, kSensorFrames> out);

// Decoders accept only their own message; the output is untouched unless kOk.
DecodeStatus decode(const hal::CanFrame& f, NavMsg& m);
DecodeStatus decode(const hal::CanFrame& f, TargetMsg& m);
DecodeStatus decode(const hal::CanFrame& f, RangesMsg& m);  // any of the three range frames
DecodeStatus decode(const hal::CanFrame& f, SyncMsg& m);
DecodeStatus decode(const hal::CanFrame& f, CommandMsg& m);
DecodeStatus decode(const hal::CanFrame& f, StatusMsg& m);
DecodeStatus decode(const hal::CanFrame& f, HealthMsg& m);
DecodeStatus decode(const hal::CanFrame& f, DiagMsg& m);
DecodeStatus decode(const hal::CanFrame& f, FlightMsg& m);
DecodeStatus decode(const hal::CanFrame& f, ShieldMsg& m);

}  // namespace arcpilot::fw::proto
