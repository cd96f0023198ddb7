// The CAN protocol between the SIL (or a real vehicle) and the firmware: the one
// message table. The codec, the bus decoder, the DBC file and docs/PROTOCOL.md all
// follow it. Classic CAN 2.0, 11-bit IDs, DLC 8, little-endian fields.
//
// Each signal is an integer field of 1..4 bytes; physical = raw / den, with den a
// power of ten (1 for plain integers). Valid raw values are [raw_min, raw_max]:
// an encoder clamps to it, a decoder rejects the whole frame outside it.
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace arcpilot::fw::proto {

enum class Node : std::uint8_t { kSil = 0, kFirmware = 1 };

struct SignalDef {
  const char* name;
  std::uint8_t byte;  // first byte; little-endian
  std::uint8_t size;  // bytes, 1..4
  bool is_signed;
  std::uint32_t den;  // raw units per physical unit
  std::int64_t raw_min;
  std::int64_t raw_max;
  const char* unit;
  const char* comment;
};

struct MessageDef {
  const char* name;
  std::uint32_t id;
  std::uint8_t dlc;
  Node sender;
  std::uint8_t first_signal;  // index into kSignals
  std::uint8_t signal_count;
  const char* comment;
};

// IDs: lower wins arbitration. The command closes the loop, so it is highest; the
// sensor frames of a tick outrank its SYNC, so that SYNC stays behind them even on a
// controller that reorders its mailboxes by priority; status traffic comes last.
namespace id {
inline constexpr std::uint32_t kCommand = 0x100;
inline constexpr std::uint32_t kNav = 0x110;
inline constexpr std::uint32_t kTarget = 0x111;
inline constexpr std::uint32_t kRangesA = 0x112;
inline constexpr std::uint32_t kRangesB = 0x113;
inline constexpr std::uint32_t kRangesC = 0x114;
inline constexpr std::uint32_t kSync = 0x11F;
inline constexpr std::uint32_t kStatus = 0x180;
inline constexpr std::uint32_t kHealth = 0x181;
inline constexpr std::uint32_t kDiag = 0x182;
inline constexpr std::uint32_t kShield = 0x183;
inline constexpr std::uint32_t kFlight = 0x184;
}  // namespace id

// Every protocol ID matches (id & kIdMask) == kIdBase: one acceptance filter.
inline constexpr std::uint32_t kIdBase = 0x100;
inline constexpr std::uint32_t kIdMask = 0x700;

inline constexpr std::uint8_t kDlc = 8;
inline constexpr std::size_t kRangesPerFrame = 3;
inline constexpr std::size_t kRangeFrames = 3;  // d1..d9

// SYNC flags.
inline constexpr std::uint8_t kSyncNewEpisode = 1u << 0;  // first tick of an episode: reset history
inline constexpr std::uint8_t kSyncFlagsValid = kSyncNewEpisode;

namespace detail {
inline constexpr std::int64_t kU16 = 0xFFFF;
inline constexpr std::int64_t kU32 = 0xFFFFFFFF;
inline constexpr std::int64_t kAngle = 3141600;  // +-3.1416 rad at 1e-6: float(pi) fits
inline constexpr std::int64_t kRange = 65000;    // 65.000 m at 1 mm; 0xFFFF.. left invalid
}  // namespace detail

// clang-format off
inline constexpr std::array<SignalDef, 45> kSignals{{
  // 0: Command (FW -> SIL)
  {"Tick", 0, 4, false, 1, 0, detail::kU32, "", "SYNC tick this command answers"},
  {"ALat", 4, 3, true, 1000000, -8000000, 8000000, "m/s^2", "lateral acceleration, + turns left"},
  {"Mode", 7, 1, false, 1, 0, 3, "", "firmware state (FwState)"},
  // 3: NavState (SIL -> FW)
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the tick"},
  {"Psi", 2, 3, true, 1000000, -detail::kAngle, detail::kAngle, "rad", "UAV heading, world frame"},
  {"Speed", 5, 3, false, 100000, 0, 10000000, "m/s", "UAV ground speed"},
  // 6: TargetRel (SIL -> FW)
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the tick"},
  {"Chi", 2, 3, true, 1000000, -detail::kAngle, detail::kAngle, "rad", "world-frame bearing UAV to target"},
  {"D0", 5, 3, false, 10000, 0, 16000000, "m", "distance UAV to target"},
  // 9: RangesA (SIL -> FW)
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the tick"},
  {"D1", 2, 2, false, 1000, 0, detail::kRange, "m", "range ray 0 (beta -pi/2)"},
  {"D2", 4, 2, false, 1000, 0, detail::kRange, "m", "range ray 1"},
  {"D3", 6, 2, false, 1000, 0, detail::kRange, "m", "range ray 2"},
  // 13: RangesB
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the tick"},
  {"D4", 2, 2, false, 1000, 0, detail::kRange, "m", "range ray 3"},
  {"D5", 4, 2, false, 1000, 0, detail::kRange, "m", "range ray 4 (straight ahead)"},
  {"D6", 6, 2, false, 1000, 0, detail::kRange, "m", "range ray 5"},
  // 17: RangesC
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the tick"},
  {"D7", 2, 2, false, 1000, 0, detail::kRange, "m", "range ray 6"},
  {"D8", 4, 2, false, 1000, 0, detail::kRange, "m", "range ray 7"},
  {"D9", 6, 2, false, 1000, 0, detail::kRange, "m", "range ray 8 (beta +pi/2)"},
  // 21: Sync (SIL -> FW)
  {"Tick", 0, 4, false, 1, 0, detail::kU32, "", "tick number, increasing for the whole bus session"},
  {"SimTime", 4, 3, false, 1000, 0, 0xFFFFFF, "s", "simulated time since the episode start"},
  {"Flags", 7, 1, false, 1, 0, kSyncFlagsValid, "", "bit 0: first tick of an episode"},
  // 24: Status (FW -> SIL)
  {"Tick", 0, 4, false, 1, 0, detail::kU32, "", "last SYNC tick seen (0 before any)"},
  {"State", 4, 1, false, 1, 0, 3, "", "firmware state (FwState)"},
  {"BlobError", 5, 1, false, 1, 0, 0xFF, "", "weight blob check result, 0 = valid"},
  {"Faults", 6, 2, false, 1, 0, detail::kU16, "", "fault bits (FaultBit)"},
  // 28: Health (FW -> SIL)
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the last SYNC tick"},
  {"InferenceTime", 2, 2, false, 1, 0, detail::kU16, "us", "last control step duration, saturating"},
  {"BlobCrc", 4, 4, false, 1, 0, detail::kU32, "", "CRC32 of the weight blob (0 if none)"},
  // 31: Diag (FW -> SIL)
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the last SYNC tick"},
  {"FramesRejected", 2, 2, false, 1, 0, detail::kU16, "", "frames the decoder rejected, mod 65536"},
  {"SyncsStale", 4, 2, false, 1, 0, detail::kU16, "", "SYNCs without a fresh sensor set, mod 65536"},
  {"BusErrors", 6, 2, false, 1, 0, detail::kU16, "", "bus errors and drops, mod 65536"},
  // 35: Flight (FW -> SIL)
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the last SYNC tick"},
  {"Mode", 2, 1, false, 1, 0, 1, "", "flight mode: 0 APPROACH, 1 TRACK (FlightMode)"},
  {"Pilot", 3, 1, false, 1, 0, 4, "",
   "who flew the step: 0 policy, 1 orbit tracker, 2 its escape rule, 3 rule controller, 4 shield override"},
  {"TrackTicks", 4, 2, false, 1, 0, detail::kU16, "", "steps in TRACK since the episode's arm, mod 65536"},
  {"Escapes", 6, 2, false, 1, 0, detail::kU16, "", "steps the escape rule flew since the arm, mod 65536"},
  // 40: Shield (FW -> SIL)
  {"Tick16", 0, 2, false, 1, 0, detail::kU16, "", "low 16 bits of the last SYNC tick"},
  {"State", 2, 1, false, 1, 0, 2, "",
   "the shield on the step: 0 not judging (off, TRACK, the rule controller flying), 1 pass, 2 override"},
  {"Reason", 3, 1, false, 1, 0, 4, "",
   "why it overrode: 0 none, 1 non-finite command, 2 chord blocked, 3 no escape plan, 4 hold"},
  {"Overrides", 4, 2, false, 1, 0, detail::kU16, "", "steps the shield overrode since the arm, mod 65536"},
  {"Hold", 6, 2, false, 1, 0, 1000, "", "admitted steps the rule controller still flies before handing back"},
}};

// Message index (position in kMessages).
enum class Msg : std::uint8_t {
  kCommand = 0, kNav, kTarget, kRangesA, kRangesB, kRangesC, kSync, kStatus, kHealth, kDiag, kFlight, kShield, kCount
};
inline constexpr std::size_t kMessageCount = static_cast<std::size_t>(Msg::kCount);

inline constexpr std::array<MessageDef, kMessageCount> kMessages{{
  {"Command", id::kCommand, kDlc, Node::kFirmware, 0, 3, "command for the tick of the last SYNC"},
  {"NavState", id::kNav, kDlc, Node::kSil, 3, 3, "UAV navigation state"},
  {"TargetRel", id::kTarget, kDlc, Node::kSil, 6, 3, "target relative to the UAV"},
  {"RangesA", id::kRangesA, kDlc, Node::kSil, 9, 4, "range sensors d1..d3"},
  {"RangesB", id::kRangesB, kDlc, Node::kSil, 13, 4, "range sensors d4..d6"},
  {"RangesC", id::kRangesC, kDlc, Node::kSil, 17, 4, "range sensors d7..d9"},
  {"Sync", id::kSync, kDlc, Node::kSil, 21, 3, "end of a tick's sensor frames: run the control step"},
  {"Status", id::kStatus, kDlc, Node::kFirmware, 24, 4, "firmware state and faults"},
  {"Health", id::kHealth, kDlc, Node::kFirmware, 28, 3, "inference time and blob identity"},
  {"Diag", id::kDiag, kDlc, Node::kFirmware, 31, 4, "bus decoder counters"},
  {"Flight", id::kFlight, kDlc, Node::kFirmware, 35, 5, "flight mode and who flew the step"},
  {"Shield", id::kShield, kDlc, Node::kFirmware, 40, 5, "the shield's verdict on the step (SPEC 7)"},
}};
// clang-format on

inline constexpr const MessageDef& message(Msg m) { return kMessages[static_cast<std::size_t>(m)]; }

inline constexpr std::span<const SignalDef> signals_of(const MessageDef& m) {
  return std::span<const SignalDef>(kSignals).subspan(m.first_signal, m.signal_count);
}

// The table entry for an ID, or nullptr (unknown, extended or remote frame).
inline constexpr const MessageDef* find_message(std::uint32_t can_id) {
  for (const auto& m : kMessages) {
    if (m.id == can_id) return &m;
  }
  return nullptr;
}

namespace detail {
inline constexpr bool power_of_ten(std::uint32_t d) {
  while (d > 1 && d % 10 == 0) d /= 10;
  return d == 1;
}
inline constexpr bool table_consistent() {
  std::size_t next = 0;
  for (std::size_t i = 0; i < kMessages.size(); ++i) {
    const auto& m = kMessages[i];
    if (m.first_signal != next || m.dlc != kDlc || m.id > 0x7FF) return false;
    if ((m.id & kIdMask) != kIdBase) return false;
    for (std::size_t j = 0; j < i; ++j) {
      if (kMessages[j].id == m.id) return false;
    }
    std::uint32_t used = 0;  // byte occupancy: fields must not overlap or overrun
    for (const auto& s : signals_of(m)) {
      if (s.size < 1 || s.size > 4 || s.byte + s.size > m.dlc || !power_of_ten(s.den)) return false;
      if (s.raw_min > s.raw_max) return false;
      const std::int64_t bits = 8 * s.size;
      const std::int64_t lo = s.is_signed ? -(std::int64_t{1} << (bits - 1)) : 0;
      const std::int64_t hi = s.is_signed ? (std::int64_t{1} << (bits - 1)) - 1 : (std::int64_t{1} << bits) - 1;
      if (s.raw_min < lo || s.raw_max > hi) return false;
      const std::uint32_t mask = ((1u << s.size) - 1u) << s.byte;
      if ((used & mask) != 0) return false;
      used |= mask;
    }
    if (used != 0xFFu) return false;  // every byte carries a field
    next += m.signal_count;
  }
  return next == kSignals.size();
}
}  // namespace detail
static_assert(detail::table_consistent(), "protocol table: overlap, gap, range or ID error");

}  // namespace arcpilot::fw::proto
