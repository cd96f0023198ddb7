// SLCAN (the Lawicel CAN232/CANUSB ASCII protocol) line codec, shared by the
// host backend (hal/linux, "slcan:PATH") and the MPS2 board's UART CanBus.
// Bare-metal clean: no heap, no exceptions, no stdio; every buffer is a named
// constant below and every loop is bounded by one. docs/SLCAN.md has the whole
// mapping.
//
// Lines are ASCII, ended by CR (0x0D). The decoder takes one byte at a time:
// - CR ends a line; a bare CR is an empty line (Kind::kEmpty: the reply to O, C,
//   Sn, ..., and what slcand sends three of to flush an adapter's buffer).
// - LF (0x0A) between lines is ignored, so CR LF endings work; an LF inside a
//   line is a non-printable byte like any other (the line is discarded).
// - BEL (0x07, an adapter's error reply) is an item by itself (Kind::kBell),
//   wherever it comes; a partial line it interrupts is discarded (truncated).
// - A line of more than kLineMax bytes before its CR is counted overlong and
//   discarded up to its CR (Kind::kOverlong at the CR), never parsed.
// - A line holding a byte outside 0x20..0x7E (other than the above) is counted
//   binary and discarded up to its CR (Kind::kBinary at the CR).
//
// Frame lines (hex digits in either case; encode_frame writes upper case):
//   tIIIL<data>          standard data frame, III <= 0x7FF, L = dlc 0..8,
//                        <data> exactly 2*L hex digits
//   TIIIIIIIIL<data>     extended data frame, 29-bit id <= 0x1FFFFFFF
//                        (kCanIdExtendedFlag is set on the CanFrame's id)
//   rIIIL / RIIIIIIIIL   remote frames (kCanIdRemoteFlag; no data, dlc kept)
// Each may carry a 4-hex-digit timestamp suffix (an adapter's "Z1" mode, in
// ms 0..0xFFFF), reported in Item::timestamp_ms. A bad hex digit, a dlc above 8,
// a length that is neither the dlc's nor the dlc's plus 4, or a standard id
// above 0x7FF makes the line Kind::kMalformed.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arcpilot/hal/can.hpp"

namespace arcpilot::hal::slcan {

inline constexpr std::uint8_t kCr = 0x0D;
inline constexpr std::uint8_t kLf = 0x0A;
inline constexpr std::uint8_t kBel = 0x07;

inline constexpr std::size_t kStdIdDigits = 3;
inline constexpr std::size_t kExtIdDigits = 8;
inline constexpr std::size_t kTimestampDigits = 4;
inline constexpr std::uint32_t kExtIdMax = 0x1FFFFFFFu;
// The longest accepted line without its CR: 'T' + 8 id digits + 1 dlc digit +
// 16 data digits + a 4-digit timestamp = 30.
inline constexpr std::size_t kLineMax = 1 + kExtIdDigits + 1 + 2 * kCanMaxDlc + kTimestampDigits;
// The longest frame encode_frame writes, CR included: 'T' + 8 + 1 + 16 + CR = 27
// (kFrameTextMaxTimestamped with a timestamp suffix: 31).
inline constexpr std::size_t kFrameTextMax = 1 + kExtIdDigits + 1 + 2 * kCanMaxDlc + 1;
inline constexpr std::size_t kFrameTextMaxTimestamped = kFrameTextMax + kTimestampDigits;
static_assert(kLineMax == 30 && kFrameTextMax == 27);

enum class Kind : std::uint8_t {
  kEmpty,          // a bare CR
  kFrame,          // t/T/r/R: Item::frame (and timestamp_ms if has_timestamp)
  kOpen,           // "O"
  kListen,         // "L": open listen-only
  kClose,          // "C"
  kBitrate,        // "S0".."S8": Item::bitrate_code
  kVersion,        // "V", or the reply "Vhhss" (has_value: value = 0xhhss)
  kVersionDetail,  // "v", or the reply "vmmnn" (has_value)
  kSerial,         // "N", or the reply "Nxxxx" (has_value: 4 alphanumerics packed, first in the high byte)
  kFlags,          // "F", or the reply "Fxx" (has_value: value = the flag byte)
  kTimestampMode,  // "Z0" / "Z1" (value 0 or 1)
  kAck,            // "z": a standard frame was queued
  kAckExtended,    // "Z": an extended frame was queued
  kBell,           // BEL: an error reply
  kMalformed,      // a known command or frame letter with a bad argument
  kOverlong,       // more than kLineMax bytes before the CR (discarded)
  kBinary,         // a non-printable byte in the line (discarded)
  kUnknown,        // a line starting with a letter this codec does not know
};

struct Item {
  Kind kind = Kind::kEmpty;
  CanFrame frame{};
  std::uint8_t bitrate_code = 0;  // kBitrate: the n of "Sn" (0..8)
  bool has_value = false;         // the line carried an argument (replies, Z0/Z1)
  std::uint32_t value = 0;
  bool has_timestamp = false;  // kFrame with a timestamp suffix
  std::uint16_t timestamp_ms = 0;
};

// Monotonic since construction (they wrap at 2^32).
struct DecoderCounters {
  std::uint32_t lines = 0;      // CRs seen (every line, empty and discarded ones included)
  std::uint32_t frames = 0;     // kFrame items
  std::uint32_t malformed = 0;  // kMalformed items
  std::uint32_t overlong = 0;   // lines longer than kLineMax
  std::uint32_t binary = 0;     // lines with a non-printable byte
  std::uint32_t unknown = 0;    // kUnknown items
  std::uint32_t bells = 0;      // BEL bytes
  std::uint32_t truncated = 0;  // partial lines cut by a BEL
};

class LineDecoder {
 public:
  // Takes one byte; true when it completed an item (written to out; out is
  // untouched otherwise).
  bool feed(std::uint8_t byte, Item& out);
  const DecoderCounters& counters() const { return counters_; }
  // Drops a partial line (not counted), e.g. after the transport reconnects.
  void reset() {
    len_ = 0;
    discard_ = Discard::kNone;
  }

 private:
  enum class Discard : std::uint8_t { kNone, kOverlong, kBinary };
  void parse(Item& out);

  char buf_[kLineMax] = {};
  std::size_t len_ = 0;
  Discard discard_ = Discard::kNone;
  DecoderCounters counters_;
};

// Writes f as a frame line with its CR ("t1238DEADBEEF00000000\r"); returns the
// bytes written, 0 when it does not fit in cap or f is not a valid frame (dlc
// above 8, a standard id above 0x7FF, an extended id above 0x1FFFFFFF, or stray
// bits between the id and the flags). Nothing is written when it returns 0.
std::size_t encode_frame(const CanFrame& f, char* out, std::size_t cap);
// The same with a 4-hex-digit timestamp suffix before the CR (an adapter in Z1 mode).
std::size_t encode_frame_timestamped(const CanFrame& f, std::uint16_t timestamp_ms, char* out, std::size_t cap);

// True when f is a frame encode_frame writes (see there).
bool frame_encodable(const CanFrame& f);

}  // namespace arcpilot::hal::slcan
