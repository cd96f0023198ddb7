// The adapter side of SLCAN: what the MPS2 board runs behind its UART so that a
// host sees an ordinary Lawicel USB-CAN adapter (Linux slcan + slcand,
// python-can's "slcan" interface, arcpilot's own "slcan:PATH" backend).
// Shared here so that it is host-testable and fuzzable; bare-metal clean like
// codec.hpp. docs/SLCAN.md has the mapping.
//
// The channel opens at boot when constructed with open_at_boot (the board does:
// the image flies with no host command), and the usual host sequence still
// works: slcand's "\r\r\r" (three empty lines, no reply), "C" (close), "Sn"
// (bitrate, only while closed), "O" (open).
//
// Replies, one per line (CR = 0x0D, BEL = 0x07, the error reply):
//   O        open: CR; BEL when already open
//   L        open listen-only (frames from the host refused): CR; BEL when open
//   C        close: CR (also when already closed)
//   S0..S8   bitrate code: CR while closed; BEL when open (or any other code)
//   Z0/Z1    timestamps off/on for frames the board sends: CR while closed; BEL when open
//   V        "V1013" CR (hardware 1.0, software 1.3: kVersionReply)
//   v        "v0001" CR (arcpilot 0.1: kVersionDetailReply)
//   N        "NAP01" CR (kSerialReply)
//   F        "Fxx" CR while open, xx = the status flags raised since the last F
//            (raise_flags; F clears them); BEL when closed
//   t/r      while open: the frame is delivered, reply "z" CR; closed or listen-only: BEL, dropped
//   T/R      the same with reply "Z" CR
//   bare CR  nothing (slcand's flush)
//   BEL      nothing (so two devices never ping-pong)
//   anything else (malformed, overlong, binary, unknown, replies such as "z" or
//   "V1013" sent to the device) BEL, counted.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arcpilot/hal/can.hpp"
#include "arcpilot/hal/slcan/codec.hpp"

namespace arcpilot::hal::slcan {

inline constexpr char kVersionReply[] = "V1013";
inline constexpr char kVersionDetailReply[] = "v0001";
inline constexpr char kSerialReply[] = "NAP01";
// The longest reply, CR included ("V1013\r", "NAP01\r").
inline constexpr std::size_t kReplyMax = sizeof kVersionReply;
static_assert(sizeof kVersionDetailReply <= kReplyMax && sizeof kSerialReply <= kReplyMax);
inline constexpr std::uint8_t kBitrateCodeMax = 8;      // S8: 1 Mbit/s
inline constexpr std::uint8_t kDefaultBitrateCode = 6;  // S6: 500 kbit/s

// The Lawicel status flag bits ("F" reply).
inline constexpr std::uint8_t kFlagRxFifoFull = 1u << 0;
inline constexpr std::uint8_t kFlagTxFifoFull = 1u << 1;
inline constexpr std::uint8_t kFlagErrorWarning = 1u << 2;
inline constexpr std::uint8_t kFlagDataOverrun = 1u << 3;
inline constexpr std::uint8_t kFlagErrorPassive = 1u << 5;
inline constexpr std::uint8_t kFlagArbitrationLost = 1u << 6;
inline constexpr std::uint8_t kFlagBusError = 1u << 7;

// Monotonic since construction (they wrap at 2^32).
struct DeviceCounters {
  std::uint32_t commands = 0;        // commands answered with CR or a value (frames not included)
  std::uint32_t frames = 0;          // frames delivered (frame_ready)
  std::uint32_t dropped_closed = 0;  // frames refused because the channel was closed or listen-only
  std::uint32_t refused = 0;         // commands refused (BEL): open when open, S/Z when open, F when closed, bad S
  std::uint32_t bad_lines = 0;       // malformed, overlong, binary, unknown or reply lines (BEL)
  std::uint32_t bells = 0;           // BEL replies written (every refusal and bad line)
  std::uint32_t reply_overflow = 0;  // replies not written because cap was too small
};

class Device {
 public:
  explicit Device(bool open_at_boot) : open_(open_at_boot) {}

  // Feeds one received byte. Writes the reply bytes, if this byte completed a
  // line that has one, to reply (at most kReplyMax; none, counted, when cap is
  // smaller than the reply) and returns their count. frame_ready is set to
  // whether this byte completed a frame the channel delivers (then frame_out
  // holds it; frame_out is untouched otherwise).
  std::size_t feed(std::uint8_t byte, char* reply, std::size_t cap, CanFrame& frame_out, bool& frame_ready);

  bool open() const { return open_; }
  bool listen_only() const { return listen_only_; }
  std::uint8_t bitrate_code() const { return bitrate_code_; }
  bool timestamps() const { return timestamps_; }
  // ORs status flags into the next "F" reply (the board: kFlagDataOverrun when
  // its receive queue overflows, ...).
  void raise_flags(std::uint8_t bits) { flags_ = static_cast<std::uint8_t>(flags_ | bits); }
  std::uint8_t flags() const { return flags_; }
  const DeviceCounters& counters() const { return counters_; }
  const DecoderCounters& decoder_counters() const { return decoder_.counters(); }

 private:
  std::size_t answer(const Item& item, char* reply, std::size_t cap, CanFrame& frame_out, bool& frame_ready);
  std::size_t write(const char* text, std::size_t n, char* reply, std::size_t cap);
  std::size_t ok(char* reply, std::size_t cap);
  std::size_t refuse(char* reply, std::size_t cap);
  std::size_t bad(char* reply, std::size_t cap);

  LineDecoder decoder_;
  DeviceCounters counters_;
  bool open_;
  bool listen_only_ = false;
  bool timestamps_ = false;
  std::uint8_t bitrate_code_ = kDefaultBitrateCode;
  std::uint8_t flags_ = 0;
};

}  // namespace arcpilot::hal::slcan
