// The "slcan:PATH" bus: an SLCAN (Lawicel ASCII) adapter on a serial line, as
// slcand drives one; PATH is a tty or pty (set raw, 115200 8N1) or a Unix
// stream socket (QEMU's "-chardev socket,...,server=on"), connected to as a
// client. The MPS2 board under QEMU speaks SLCAN on its UART (docs/SLCAN.md).
// open_bus("slcan:PATH") returns one; open_slcan gives the SLCAN counters too.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/slcan/codec.hpp"

namespace arcpilot::hal::host {

// What the line carried besides frames (monotonic since open).
struct SlcanLinkCounters {
  std::uint32_t acks = 0;           // "z"/"Z" (a frame we sent was queued) and bare CRs (a command's OK)
  std::uint32_t bells = 0;          // BEL replies after the start sequence (each also counted in errors)
  std::uint32_t bad_lines = 0;      // lines that were no frame, ack or BEL (each also counted in dropped)
  std::uint32_t start_replies = 0;  // replies to the start sequence, swallowed
  std::uint32_t start_refused = 0;  // of those, BELs (e.g. an adapter refusing C while closed)
  slcan::DecoderCounters decoder;   // the line decoder's own counts
};

class SlcanBus : public LinuxCanBus {
 public:
  virtual SlcanLinkCounters link_counters() const = 0;
};

// Opens PATH and sends slcand's start sequence ("\r\r\rC\rS6\rO\r"), waiting
// briefly for its three replies (they never count as errors). nullptr with a
// one-line reason when PATH is empty, missing, neither a tty nor a socket, or
// cannot be opened or configured.
std::unique_ptr<SlcanBus> open_slcan(const std::string& path, std::string& error);

}  // namespace arcpilot::hal::host
