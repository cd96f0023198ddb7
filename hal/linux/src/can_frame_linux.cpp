#include "arcpilot/hal/linux/can_frame_linux.hpp"

#include <cstring>

namespace arcpilot::hal::host {

bool to_linux(const CanFrame& in, struct can_frame& out) {
  if (in.dlc > kCanMaxDlc) return false;
  struct can_frame f {};
  if ((in.id & kCanIdExtendedFlag) != 0) {
    f.can_id = (in.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  } else {
    if ((in.id & ~kCanIdRemoteFlag) > kCanStdIdMask) return false;
    f.can_id = in.id & kCanStdIdMask;
  }
  if ((in.id & kCanIdRemoteFlag) != 0) f.can_id |= CAN_RTR_FLAG;
  f.len = in.dlc;
  std::memcpy(f.data, in.data, in.dlc);
  out = f;
  return true;
}

LinuxFrameKind from_linux(const struct can_frame& in, CanFrame& out) {
  if ((in.can_id & CAN_ERR_FLAG) != 0) return LinuxFrameKind::kError;
  CanFrame f;
  if ((in.can_id & CAN_EFF_FLAG) != 0) {
    f.id = (in.can_id & CAN_EFF_MASK) | kCanIdExtendedFlag;
  } else {
    f.id = in.can_id & CAN_SFF_MASK;
  }
  if ((in.can_id & CAN_RTR_FLAG) != 0) f.id |= kCanIdRemoteFlag;
  f.dlc = in.len;
  std::memcpy(f.data, in.data, in.len < kCanMaxDlc ? in.len : kCanMaxDlc);
  out = f;
  return LinuxFrameKind::kData;
}

}  // namespace arcpilot::hal::host
