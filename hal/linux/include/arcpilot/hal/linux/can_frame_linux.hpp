// hal::CanFrame <-> Linux struct can_frame (the 16-byte record every Linux
// transport carries). Only the Linux backends see struct can_frame.
#pragma once

#include <linux/can.h>

#include "arcpilot/hal/can.hpp"

namespace arcpilot::hal::host {

static_assert(sizeof(struct can_frame) == 16, "the unix bus record is the 16-byte can_frame");

// False (and `out` untouched) when the frame cannot be sent: DLC > 8, or an
// 11-bit ID with bits above 0x7FF.
bool to_linux(const CanFrame& in, struct can_frame& out);

enum class LinuxFrameKind : std::uint8_t {
  kData = 0,   // converted; extended/remote frames keep their kind in ID flag bits
  kError = 1,  // a bus error frame (CAN_ERR_FLAG): count it, do not deliver it
};
// Converts any record; a DLC above 8 is passed on as is (the decoder rejects it).
LinuxFrameKind from_linux(const struct can_frame& in, CanFrame& out);

}  // namespace arcpilot::hal::host
