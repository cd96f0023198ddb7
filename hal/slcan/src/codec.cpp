#include "arcpilot/hal/slcan/codec.hpp"

namespace arcpilot::hal::slcan {

namespace {

constexpr char kHexUpper[] = "0123456789ABCDEF";
constexpr std::uint8_t kFirstPrintable = 0x20;
constexpr std::uint8_t kLastPrintable = 0x7E;
constexpr std::size_t kVersionDigits = 4;  // "Vhhss", "vmmnn"
constexpr std::size_t kSerialChars = 4;    // "Nxxxx"
constexpr std::size_t kFlagDigits = 2;     // "Fxx"
constexpr std::uint32_t kIdFlags = kCanIdExtendedFlag | kCanIdRemoteFlag;

// The value of one hex digit, or -1.
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// Parses n (at most 8) hex digits at p into v; false on a bad digit.
bool parse_hex(const char* p, std::size_t n, std::uint32_t& v) {
  v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int d = hex_value(p[i]);
    if (d < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(d);
  }
  return true;
}

bool is_alnum(char c) { return (c >= '0' && c <= '9') || (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

void put_hex(std::uint32_t v, std::size_t digits, char* out) {
  for (std::size_t i = 0; i < digits; ++i) {
    out[digits - 1 - i] = kHexUpper[v & 0xFu];
    v >>= 4;
  }
}

// A frame line (buf[0] is t, T, r or R); false when malformed.
bool parse_frame(const char* buf, std::size_t len, Item& out) {
  const bool ext = buf[0] == 'T' || buf[0] == 'R';
  const bool remote = buf[0] == 'r' || buf[0] == 'R';
  const std::size_t id_digits = ext ? kExtIdDigits : kStdIdDigits;
  const std::size_t head = 1 + id_digits + 1;
  if (len < head) return false;
  std::uint32_t id = 0;
  if (!parse_hex(buf + 1, id_digits, id)) return false;
  if (id > (ext ? kExtIdMax : kCanStdIdMask)) return false;
  const char dlc_char = buf[1 + id_digits];
  if (dlc_char < '0' || dlc_char > '0' + kCanMaxDlc) return false;
  const auto dlc = static_cast<std::uint8_t>(dlc_char - '0');
  const std::size_t data_digits = remote ? 0 : 2u * dlc;
  const std::size_t body = head + data_digits;
  if (len != body && len != body + kTimestampDigits) return false;
  CanFrame f;
  f.id = id | (ext ? kCanIdExtendedFlag : 0u) | (remote ? kCanIdRemoteFlag : 0u);
  f.dlc = dlc;
  for (std::size_t i = 0; i < data_digits / 2; ++i) {
    std::uint32_t byte = 0;
    if (!parse_hex(buf + head + 2 * i, 2, byte)) return false;
    f.data[i] = static_cast<std::uint8_t>(byte);
  }
  if (len == body + kTimestampDigits) {
    std::uint32_t ts = 0;
    if (!parse_hex(buf + body, kTimestampDigits, ts)) return false;
    out.has_timestamp = true;
    out.timestamp_ms = static_cast<std::uint16_t>(ts);
  }
  out.kind = Kind::kFrame;
  out.frame = f;
  return true;
}

// A query ("V") or its reply ("V1013"): digits hex digits after the letter.
bool parse_query_or_hex(const char* buf, std::size_t len, std::size_t digits, Kind kind, Item& out) {
  if (len == 1) {
    out.kind = kind;
    return true;
  }
  if (len != 1 + digits || !parse_hex(buf + 1, digits, out.value)) return false;
  out.kind = kind;
  out.has_value = true;
  return true;
}

// A bare one-letter command.
bool parse_bare(std::size_t len, Kind kind, Item& out) {
  if (len != 1) return false;
  out.kind = kind;
  return true;
}

bool parse_serial(const char* buf, std::size_t len, Item& out) {
  if (len == 1) {
    out.kind = Kind::kSerial;
    return true;
  }
  if (len != 1 + kSerialChars) return false;
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < kSerialChars; ++i) {
    if (!is_alnum(buf[1 + i])) return false;
    v = (v << 8) | static_cast<std::uint8_t>(buf[1 + i]);
  }
  out.kind = Kind::kSerial;
  out.has_value = true;
  out.value = v;
  return true;
}

}  // namespace

bool LineDecoder::feed(std::uint8_t byte, Item& out) {
  if (byte == kBel) {
    ++counters_.bells;
    if (len_ > 0 && discard_ == Discard::kNone) ++counters_.truncated;
    reset();
    out = Item{};
    out.kind = Kind::kBell;
    return true;
  }
  if (byte == kCr) {
    ++counters_.lines;
    out = Item{};
    if (discard_ == Discard::kOverlong) {
      out.kind = Kind::kOverlong;
    } else if (discard_ == Discard::kBinary) {
      out.kind = Kind::kBinary;
    } else {
      parse(out);
    }
    reset();
    return true;
  }
  if (byte == kLf && len_ == 0 && discard_ == Discard::kNone) return false;  // between lines
  if (discard_ != Discard::kNone) return false;
  if (byte < kFirstPrintable || byte > kLastPrintable) {
    ++counters_.binary;
    discard_ = Discard::kBinary;
    return false;
  }
  if (len_ == kLineMax) {
    ++counters_.overlong;
    discard_ = Discard::kOverlong;
    return false;
  }
  buf_[len_++] = static_cast<char>(byte);
  return false;
}

void LineDecoder::parse(Item& out) {
  if (len_ == 0) {
    out.kind = Kind::kEmpty;
    return;
  }
  bool ok = true;
  switch (buf_[0]) {
    case 't':
    case 'T':
    case 'r':
    case 'R': ok = parse_frame(buf_, len_, out); break;
    case 'O': ok = parse_bare(len_, Kind::kOpen, out); break;
    case 'L': ok = parse_bare(len_, Kind::kListen, out); break;
    case 'C': ok = parse_bare(len_, Kind::kClose, out); break;
    case 'z': ok = parse_bare(len_, Kind::kAck, out); break;
    case 'S':
      ok = len_ == 2 && buf_[1] >= '0' && buf_[1] <= '8';
      if (ok) {
        out.kind = Kind::kBitrate;
        out.bitrate_code = static_cast<std::uint8_t>(buf_[1] - '0');
      }
      break;
    case 'V': ok = parse_query_or_hex(buf_, len_, kVersionDigits, Kind::kVersion, out); break;
    case 'v': ok = parse_query_or_hex(buf_, len_, kVersionDigits, Kind::kVersionDetail, out); break;
    case 'F': ok = parse_query_or_hex(buf_, len_, kFlagDigits, Kind::kFlags, out); break;
    case 'N': ok = parse_serial(buf_, len_, out); break;
    case 'Z':
      if (len_ == 1) {
        out.kind = Kind::kAckExtended;
      } else {
        ok = len_ == 2 && (buf_[1] == '0' || buf_[1] == '1');
        if (ok) {
          out.kind = Kind::kTimestampMode;
          out.has_value = true;
          out.value = buf_[1] == '1' ? 1u : 0u;
        }
      }
      break;
    default:
      out.kind = Kind::kUnknown;
      ++counters_.unknown;
      return;
  }
  if (!ok) {
    out = Item{};
    out.kind = Kind::kMalformed;
    ++counters_.malformed;
    return;
  }
  if (out.kind == Kind::kFrame) ++counters_.frames;
}

bool frame_encodable(const CanFrame& f) {
  if (f.dlc > kCanMaxDlc) return false;
  const std::uint32_t id = f.id & ~kIdFlags;
  return id <= ((f.id & kCanIdExtendedFlag) != 0 ? kExtIdMax : kCanStdIdMask);
}

namespace {

std::size_t encode(const CanFrame& f, const std::uint16_t* timestamp_ms, char* out, std::size_t cap) {
  if (out == nullptr || !frame_encodable(f)) return 0;
  const bool ext = (f.id & kCanIdExtendedFlag) != 0;
  const bool remote = (f.id & kCanIdRemoteFlag) != 0;
  const std::size_t id_digits = ext ? kExtIdDigits : kStdIdDigits;
  const std::size_t data_digits = remote ? 0 : 2u * f.dlc;
  const std::size_t ts_digits = timestamp_ms != nullptr ? kTimestampDigits : 0;
  const std::size_t n = 1 + id_digits + 1 + data_digits + ts_digits + 1;
  if (n > cap) return 0;
  char* p = out;
  *p++ = remote ? (ext ? 'R' : 'r') : (ext ? 'T' : 't');
  put_hex(f.id & ~kIdFlags, id_digits, p);
  p += id_digits;
  *p++ = static_cast<char>('0' + f.dlc);
  for (std::size_t i = 0; i < data_digits / 2; ++i) {
    put_hex(f.data[i], 2, p);
    p += 2;
  }
  if (timestamp_ms != nullptr) {
    put_hex(*timestamp_ms, kTimestampDigits, p);
    p += kTimestampDigits;
  }
  *p++ = static_cast<char>(kCr);
  return n;
}

}  // namespace

std::size_t encode_frame(const CanFrame& f, char* out, std::size_t cap) { return encode(f, nullptr, out, cap); }

std::size_t encode_frame_timestamped(const CanFrame& f, std::uint16_t timestamp_ms, char* out, std::size_t cap) {
  return encode(f, &timestamp_ms, out, cap);
}

}  // namespace arcpilot::hal::slcan
