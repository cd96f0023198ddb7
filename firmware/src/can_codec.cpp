#include "arcpilot/fw/can_codec.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace arcpilot::fw::proto {
namespace {

EncodeStatus worst(EncodeStatus a, EncodeStatus b) { return a > b ? a : b; }

const SignalDef& sig(Msg m, std::size_t k) { return kSignals[message(m).first_signal + k]; }

void begin(hal::CanFrame& f, Msg m) {
  f = hal::CanFrame{};
  f.id = message(m).id;
  f.dlc = message(m).dlc;
}

// Integer fields: clamp to the valid range.
EncodeStatus put_int(hal::CanFrame& f, const SignalDef& s, std::int64_t v) {
  EncodeStatus st = EncodeStatus::kOk;
  if (v < s.raw_min) {
    v = s.raw_min;
    st = EncodeStatus::kClamped;
  } else if (v > s.raw_max) {
    v = s.raw_max;
    st = EncodeStatus::kClamped;
  }
  write_raw(f, s, v);
  return st;
}

EncodeStatus put_phys(hal::CanFrame& f, const SignalDef& s, float v) {
  std::int64_t raw = 0;
  const EncodeStatus st = to_raw(s, static_cast<double>(v), raw);
  write_raw(f, s, raw);
  return st;
}

DecodeStatus expect(const hal::CanFrame& f, Msg m) {
  const MessageDef* def = nullptr;
  const DecodeStatus st = validate(f, def);
  if (st != DecodeStatus::kOk) return st;
  return def == &message(m) ? DecodeStatus::kOk : DecodeStatus::kUnknownId;
}

std::uint32_t get_u32(const hal::CanFrame& f, Msg m, std::size_t k) {
  return static_cast<std::uint32_t>(read_raw(f, sig(m, k)));
}
std::uint16_t get_u16(const hal::CanFrame& f, Msg m, std::size_t k) {
  return static_cast<std::uint16_t>(read_raw(f, sig(m, k)));
}
std::uint8_t get_u8(const hal::CanFrame& f, Msg m, std::size_t k) {
  return static_cast<std::uint8_t>(read_raw(f, sig(m, k)));
}
float get_phys(const hal::CanFrame& f, Msg m, std::size_t k) { return to_physical(sig(m, k), read_raw(f, sig(m, k))); }

}  // namespace

const char* to_string(EncodeStatus s) {
  switch (s) {
    case EncodeStatus::kOk: return "ok";
    case EncodeStatus::kClamped: return "value clamped to its field range";
    case EncodeStatus::kNotFinite: return "non-finite value replaced";
  }
  return "?";
}

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kUnknownId: return "unknown or unexpected CAN ID";
    case DecodeStatus::kWrongDlc: return "wrong DLC";
    case DecodeStatus::kOutOfRange: return "field out of range";
  }
  return "?";
}

std::int64_t read_raw(const hal::CanFrame& f, const SignalDef& s) {
  // The payload as one little-endian word, then the field by shift and mask:
  // the decoder reads every field of six frames per tick. The table check
  // (protocol.hpp) keeps 1 <= size <= 4 and byte + size <= 8; any other field
  // reads the bytes it has, as zero past the payload.
  static_assert(sizeof f.data == sizeof(std::uint64_t));
  std::uint64_t payload;
  std::memcpy(&payload, f.data, sizeof payload);
  if constexpr (std::endian::native == std::endian::big) payload = __builtin_bswap64(payload);
  const std::uint64_t field = s.byte < hal::kCanMaxDlc ? payload >> (8 * s.byte) : 0;
  const unsigned bytes = s.size < 4 ? s.size : 4u;
  const std::uint32_t mask = bytes == 0 ? 0 : 0xFFFFFFFFu >> (32 - 8 * bytes);
  const auto u = static_cast<std::uint32_t>(field) & mask;
  if (s.is_signed && s.size > 0 && s.size < 4) {
    const std::uint32_t sign = 1u << (8 * s.size - 1);
    return static_cast<std::int64_t>(u ^ sign) - static_cast<std::int64_t>(sign);
  }
  if (s.is_signed) return static_cast<std::int64_t>(static_cast<std::int32_t>(u));
  return static_cast<std::int64_t>(u);
}

void write_raw(hal::CanFrame& f, const SignalDef& s, std::int64_t raw) {
  const auto u = static_cast<std::uint64_t>(raw);
  for (std::size_t i = 0; i < s.size && s.byte + i < hal::kCanMaxDlc; ++i) {
    f.data[s.byte + i] = static_cast<std::uint8_t>((u >> (8 * i)) & 0xFFu);
  }
}

EncodeStatus to_raw(const SignalDef& s, double physical, std::int64_t& raw) {
  if (physical != physical) {  // NaN: 0 if valid, else the range end nearest to 0
    raw = s.raw_min > 0 ? s.raw_min : (s.raw_max < 0 ? s.raw_max : 0);
    return EncodeStatus::kNotFinite;
  }
  const double x = physical * static_cast<double>(s.den);
  const auto lo = static_cast<double>(s.raw_min);
  const auto hi = static_cast<double>(s.raw_max);
  const bool infinite =
      physical == std::numeric_limits<double>::infinity() || physical == -std::numeric_limits<double>::infinity();
  if (x < lo - 0.5) {
    raw = s.raw_min;
    return infinite ? EncodeStatus::kNotFinite : EncodeStatus::kClamped;
  }
  if (x > hi + 0.5) {
    raw = s.raw_max;
    return infinite ? EncodeStatus::kNotFinite : EncodeStatus::kClamped;
  }
  // Round half away from zero; within half an LSB of the range counts as in range.
  std::int64_t r = std::llround(x);
  if (r < s.raw_min) r = s.raw_min;
  if (r > s.raw_max) r = s.raw_max;
  raw = r;
  return EncodeStatus::kOk;
}

float to_physical(const SignalDef& s, std::int64_t raw) {
  // Every scaled field has at most 24 significant bits: exact in float, and one
  // correctly rounded division gives the float nearest to raw / den.
  return static_cast<float>(raw) / static_cast<float>(s.den);
}

DecodeStatus validate(const hal::CanFrame& f, const MessageDef*& def) {
  def = find_message(f.id);
  if (def == nullptr) return DecodeStatus::kUnknownId;
  if (f.dlc != def->dlc) return DecodeStatus::kWrongDlc;
  for (const auto& s : signals_of(*def)) {
    const std::int64_t raw = read_raw(f, s);
    if (raw < s.raw_min || raw > s.raw_max) return DecodeStatus::kOutOfRange;
  }
  return DecodeStatus::kOk;
}

EncodeStatus encode(const NavMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kNav);
  EncodeStatus st = put_int(f, sig(Msg::kNav, 0), m.tick16);
  st = worst(st, put_phys(f, sig(Msg::kNav, 1), m.psi_rad));
  return worst(st, put_phys(f, sig(Msg::kNav, 2), m.speed_mps));
}

EncodeStatus encode(const TargetMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kTarget);
  EncodeStatus st = put_int(f, sig(Msg::kTarget, 0), m.tick16);
  st = worst(st, put_phys(f, sig(Msg::kTarget, 1), m.chi_rad));
  return worst(st, put_phys(f, sig(Msg::kTarget, 2), m.d0_m));
}

EncodeStatus encode(const RangesMsg& m, hal::CanFrame& f) {
  EncodeStatus st = EncodeStatus::kOk;
  std::size_t group = m.group;
  if (group >= kRangeFrames) {
    group = kRangeFrames - 1;
    st = EncodeStatus::kClamped;
  }
  const auto msg = static_cast<Msg>(static_cast<std::size_t>(Msg::kRangesA) + group);
  begin(f, msg);
  st = worst(st, put_int(f, sig(msg, 0), m.tick16));
  for (std::size_t i = 0; i < kRangesPerFrame; ++i) st = worst(st, put_phys(f, sig(msg, 1 + i), m.d_m[i]));
  return st;
}

EncodeStatus encode(const SyncMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kSync);
  EncodeStatus st = put_int(f, sig(Msg::kSync, 0), m.tick);
  st = worst(st, put_int(f, sig(Msg::kSync, 1), m.sim_time_ms));
  return worst(st, put_int(f, sig(Msg::kSync, 2), m.flags & 0xFF));
}

EncodeStatus encode(const CommandMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kCommand);
  EncodeStatus st = put_int(f, sig(Msg::kCommand, 0), m.tick);
  st = worst(st, put_phys(f, sig(Msg::kCommand, 1), m.a_lat_mps2));
  return worst(st, put_int(f, sig(Msg::kCommand, 2), static_cast<std::uint8_t>(m.mode)));
}

EncodeStatus encode(const StatusMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kStatus);
  EncodeStatus st = put_int(f, sig(Msg::kStatus, 0), m.tick);
  st = worst(st, put_int(f, sig(Msg::kStatus, 1), static_cast<std::uint8_t>(m.state)));
  st = worst(st, put_int(f, sig(Msg::kStatus, 2), m.blob_error));
  return worst(st, put_int(f, sig(Msg::kStatus, 3), m.faults));
}

EncodeStatus encode(const HealthMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kHealth);
  EncodeStatus st = put_int(f, sig(Msg::kHealth, 0), m.tick16);
  st = worst(st, put_int(f, sig(Msg::kHealth, 1), m.inference_us));
  return worst(st, put_int(f, sig(Msg::kHealth, 2), m.blob_crc));
}

EncodeStatus encode(const DiagMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kDiag);
  EncodeStatus st = put_int(f, sig(Msg::kDiag, 0), m.tick16);
  st = worst(st, put_int(f, sig(Msg::kDiag, 1), m.frames_rejected));
  st = worst(st, put_int(f, sig(Msg::kDiag, 2), m.syncs_stale));
  return worst(st, put_int(f, sig(Msg::kDiag, 3), m.bus_errors));
}

EncodeStatus encode(const FlightMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kFlight);
  EncodeStatus st = put_int(f, sig(Msg::kFlight, 0), m.tick16);
  st = worst(st, put_int(f, sig(Msg::kFlight, 1), m.mode));
  st = worst(st, put_int(f, sig(Msg::kFlight, 2), m.pilot));
  st = worst(st, put_int(f, sig(Msg::kFlight, 3), m.track_ticks));
  return worst(st, put_int(f, sig(Msg::kFlight, 4), m.escapes));
}

EncodeStatus encode(const ShieldMsg& m, hal::CanFrame& f) {
  begin(f, Msg::kShield);
  EncodeStatus st = put_int(f, sig(Msg::kShield, 0), m.tick16);
  st = worst(st, put_int(f, sig(Msg::kShield, 1), m.state));
  st = worst(st, put_int(f, sig(Msg::kShield, 2), m.reason));
  st = worst(st, put_int(f, sig(Msg::kShield, 3), m.overrides));
  return worst(st, put_int(f, sig(Msg::kShield, 4), m.hold));
}

DecodeStatus decode(const hal::CanFrame& f, NavMsg& m) {
  const DecodeStatus st = expect(f, Msg::kNav);
  if (st != DecodeStatus::kOk) return st;
  m.tick16 = get_u16(f, Msg::kNav, 0);
  m.psi_rad = get_phys(f, Msg::kNav, 1);
  m.speed_mps = get_phys(f, Msg::kNav, 2);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, TargetMsg& m) {
  const DecodeStatus st = expect(f, Msg::kTarget);
  if (st != DecodeStatus::kOk) return st;
  m.tick16 = get_u16(f, Msg::kTarget, 0);
  m.chi_rad = get_phys(f, Msg::kTarget, 1);
  m.d0_m = get_phys(f, Msg::kTarget, 2);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, RangesMsg& m) {
  const MessageDef* def = nullptr;
  const DecodeStatus st = validate(f, def);
  if (st != DecodeStatus::kOk) return st;
  const auto index = static_cast<std::size_t>(def - kMessages.data());
  const auto first = static_cast<std::size_t>(Msg::kRangesA);
  if (index < first || index >= first + kRangeFrames) return DecodeStatus::kUnknownId;
  const auto msg = static_cast<Msg>(index);
  m.group = static_cast<std::uint8_t>(index - first);
  m.tick16 = get_u16(f, msg, 0);
  for (std::size_t i = 0; i < kRangesPerFrame; ++i) m.d_m[i] = get_phys(f, msg, 1 + i);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, SyncMsg& m) {
  const DecodeStatus st = expect(f, Msg::kSync);
  if (st != DecodeStatus::kOk) return st;
  m.tick = get_u32(f, Msg::kSync, 0);
  m.sim_time_ms = get_u32(f, Msg::kSync, 1);
  m.flags = get_u8(f, Msg::kSync, 2);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, CommandMsg& m) {
  const DecodeStatus st = expect(f, Msg::kCommand);
  if (st != DecodeStatus::kOk) return st;
  m.tick = get_u32(f, Msg::kCommand, 0);
  m.a_lat_mps2 = get_phys(f, Msg::kCommand, 1);
  m.mode = static_cast<FwState>(get_u8(f, Msg::kCommand, 2));
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, StatusMsg& m) {
  const DecodeStatus st = expect(f, Msg::kStatus);
  if (st != DecodeStatus::kOk) return st;
  m.tick = get_u32(f, Msg::kStatus, 0);
  m.state = static_cast<FwState>(get_u8(f, Msg::kStatus, 1));
  m.blob_error = get_u8(f, Msg::kStatus, 2);
  m.faults = get_u16(f, Msg::kStatus, 3);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, HealthMsg& m) {
  const DecodeStatus st = expect(f, Msg::kHealth);
  if (st != DecodeStatus::kOk) return st;
  m.tick16 = get_u16(f, Msg::kHealth, 0);
  m.inference_us = get_u16(f, Msg::kHealth, 1);
  m.blob_crc = get_u32(f, Msg::kHealth, 2);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, DiagMsg& m) {
  const DecodeStatus st = expect(f, Msg::kDiag);
  if (st != DecodeStatus::kOk) return st;
  m.tick16 = get_u16(f, Msg::kDiag, 0);
  m.frames_rejected = get_u16(f, Msg::kDiag, 1);
  m.syncs_stale = get_u16(f, Msg::kDiag, 2);
  m.bus_errors = get_u16(f, Msg::kDiag, 3);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, FlightMsg& m) {
  const DecodeStatus st = expect(f, Msg::kFlight);
  if (st != DecodeStatus::kOk) return st;
  m.tick16 = get_u16(f, Msg::kFlight, 0);
  m.mode = get_u8(f, Msg::kFlight, 1);
  m.pilot = get_u8(f, Msg::kFlight, 2);
  m.track_ticks = get_u16(f, Msg::kFlight, 3);
  m.escapes = get_u16(f, Msg::kFlight, 4);
  return st;
}

DecodeStatus decode(const hal::CanFrame& f, ShieldMsg& m) {
  const DecodeStatus st = expect(f, Msg::kShield);
  if (st != DecodeStatus::kOk) return st;
  m.tick16 = get_u16(f, Msg::kShield, 0);
  m.state = get_u8(f, Msg::kShield, 1);
  m.reason = get_u8(f, Msg::kShield, 2);
  m.overrides = get_u16(f, Msg::kShield, 3);
  m.hold = get_u16(f, Msg::kShield, 4);
  return st;
}

EncodeStatus encode_sensor_frames(const SensorSet& s, std::uint32_t tick, std::span<hal::CanFrame, kSensorFrames> out) {
  const std::uint16_t t16 = tick16(tick);
  EncodeStatus worst = encode(NavMsg{t16, s.psi_rad, s.speed_mps}, out[0]);
  const auto keep = [&worst](EncodeStatus e) { worst = e > worst ? e : worst; };
  keep(encode(TargetMsg{t16, s.chi_rad, s.d0_m}, out[1]));
  for (std::uint8_t g = 0; g < kRangeFrames; ++g) {
    RangesMsg r;
    r.group = g;
    r.tick16 = t16;
    for (std::size_t i = 0; i < kRangesPerFrame; ++i) r.d_m[i] = s.ranges_m[g * kRangesPerFrame + i];
    keep(encode(r, out[2 + g]));
  }
  return worst;
}

}  // namespace arcpilot::fw::proto
