#include "arcpilot/hal/slcan/device.hpp"

namespace arcpilot::hal::slcan {

namespace {

constexpr char kHexUpper[] = "0123456789ABCDEF";
constexpr std::size_t kFlagsReplyLen = 4;  // "Fxx\r"

// Copies a reply constant's text (without its NUL) plus a CR into buf.
template <std::size_t N>
std::size_t with_cr(const char (&text)[N], char (&buf)[kReplyMax]) {
  static_assert(N <= kReplyMax);
  for (std::size_t i = 0; i + 1 < N; ++i) buf[i] = text[i];
  buf[N - 1] = static_cast<char>(kCr);
  return N;
}

}  // namespace

std::size_t Device::feed(std::uint8_t byte, char* reply, std::size_t cap, CanFrame& frame_out, bool& frame_ready) {
  frame_ready = false;
  Item item;
  if (!decoder_.feed(byte, item)) return 0;
  return answer(item, reply, cap, frame_out, frame_ready);
}

std::size_t Device::write(const char* text, std::size_t n, char* reply, std::size_t cap) {
  if (reply == nullptr || n > cap) {
    ++counters_.reply_overflow;
    return 0;
  }
  for (std::size_t i = 0; i < n; ++i) reply[i] = text[i];
  return n;
}

std::size_t Device::ok(char* reply, std::size_t cap) {
  ++counters_.commands;
  const char cr = static_cast<char>(kCr);
  return write(&cr, 1, reply, cap);
}

std::size_t Device::refuse(char* reply, std::size_t cap) {
  ++counters_.refused;
  ++counters_.bells;
  const char bel = static_cast<char>(kBel);
  return write(&bel, 1, reply, cap);
}

std::size_t Device::bad(char* reply, std::size_t cap) {
  ++counters_.bad_lines;
  ++counters_.bells;
  const char bel = static_cast<char>(kBel);
  return write(&bel, 1, reply, cap);
}

std::size_t Device::answer(const Item& item, char* reply, std::size_t cap, CanFrame& frame_out, bool& frame_ready) {
  char buf[kReplyMax] = {};
  switch (item.kind) {
    case Kind::kEmpty:
    case Kind::kBell: return 0;
    case Kind::kFrame: {
      if (!open_ || listen_only_) {
        ++counters_.dropped_closed;
        return refuse(reply, cap);
      }
      frame_out = item.frame;
      frame_ready = true;
      ++counters_.frames;
      buf[0] = (item.frame.id & kCanIdExtendedFlag) != 0 ? 'Z' : 'z';
      buf[1] = static_cast<char>(kCr);
      return write(buf, 2, reply, cap);
    }
    case Kind::kOpen:
    case Kind::kListen:
      if (open_) return refuse(reply, cap);
      open_ = true;
      listen_only_ = item.kind == Kind::kListen;
      return ok(reply, cap);
    case Kind::kClose:
      open_ = false;
      listen_only_ = false;
      return ok(reply, cap);
    case Kind::kBitrate:
      if (open_ || item.bitrate_code > kBitrateCodeMax) return refuse(reply, cap);
      bitrate_code_ = item.bitrate_code;
      return ok(reply, cap);
    case Kind::kTimestampMode:
      if (open_) return refuse(reply, cap);
      timestamps_ = item.value != 0;
      return ok(reply, cap);
    case Kind::kVersion:
    case Kind::kVersionDetail:
    case Kind::kSerial: {
      if (item.has_value) return bad(reply, cap);  // a reply sent to the device
      const std::size_t n = item.kind == Kind::kVersion         ? with_cr(kVersionReply, buf)
                            : item.kind == Kind::kVersionDetail ? with_cr(kVersionDetailReply, buf)
                                                                : with_cr(kSerialReply, buf);
      ++counters_.commands;
      return write(buf, n, reply, cap);
    }
    case Kind::kFlags:
      if (item.has_value) return bad(reply, cap);
      if (!open_) return refuse(reply, cap);
      buf[0] = 'F';
      buf[1] = kHexUpper[flags_ >> 4];
      buf[2] = kHexUpper[flags_ & 0xFu];
      buf[3] = static_cast<char>(kCr);
      ++counters_.commands;
      if (cap >= kFlagsReplyLen && reply != nullptr) flags_ = 0;  // cleared once reported
      return write(buf, kFlagsReplyLen, reply, cap);
    case Kind::kAck:
    case Kind::kAckExtended:
    case Kind::kMalformed:
    case Kind::kOverlong:
    case Kind::kBinary:
    case Kind::kUnknown: return bad(reply, cap);
  }
  return bad(reply, cap);
}

}  // namespace arcpilot::hal::slcan
