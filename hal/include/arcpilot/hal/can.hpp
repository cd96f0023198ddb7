// The CAN bus as the firmware sees it: classic CAN 2.0 frames with 11-bit IDs.
// Backends (Linux SocketCAN, Unix-socket bus, loopback, MPS2 board) implement CanBus.
#pragma once

#include <cstdint>

namespace arcpilot::hal {

inline constexpr std::uint32_t kCanStdIdMask = 0x7FFu;
inline constexpr std::uint8_t kCanMaxDlc = 8;
// A backend that receives an extended or remote frame passes it on with these flags
// set on the ID, so that the decoder sees (and counts) it instead of it vanishing.
inline constexpr std::uint32_t kCanIdExtendedFlag = 1u << 31;
inline constexpr std::uint32_t kCanIdRemoteFlag = 1u << 30;

struct CanFrame {
  std::uint32_t id = 0;  // 11-bit standard ID, plus the flags above
  std::uint8_t dlc = 0;  // 0..8; anything larger is malformed
  std::uint8_t data[kCanMaxDlc] = {};
};

// Monotonic counters since the bus was opened (they wrap at 2^32).
struct CanCounters {
  std::uint32_t rx = 0;       // frames delivered by receive()
  std::uint32_t tx = 0;       // frames accepted by send()
  std::uint32_t errors = 0;   // bus error frames / transport errors
  std::uint32_t dropped = 0;  // frames lost: queue full, peer gone, malformed record
};

// The receive acceptance filter: one ID/mask pair, as a CAN controller's filter
// bank holds it (AP_HAL's CANIface::configureFilters, Zephyr's can_add_rx_filter).
// - A standard data frame passes when (frame.id & mask) == (id & mask).
// - mask 0 is an open filter: every frame passes, extended and remote ones too
//   (with their flag bits, so that the decoder sees and counts them).
// - With a non-zero mask, extended and remote frames never pass.
// - Error frames are never delivered, whatever the filter (they count as errors).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;

  // id and mask are 11-bit values.
  constexpr bool valid() const { return id <= kCanStdIdMask && mask <= kCanStdIdMask; }
  constexpr bool accepts(const CanFrame& f) const {
    if (mask == 0) return true;
    if ((f.id & (kCanIdExtendedFlag | kCanIdRemoteFlag)) != 0) return false;
    return (f.id & mask) == (id & mask);
  }
};

enum class [[nodiscard]] RxStatus : std::uint8_t{
    kFrame = 0,    // a frame was written to the output
    kTimeout = 1,  // nothing arrived within the timeout
    kError = 2,    // the transport failed (counted in errors); try again later
};

class CanBus {
 public:
  // Queue one frame for transmission. False when it could not be queued (counted).
  [[nodiscard]] virtual bool send(const CanFrame& frame) = 0;
  // Wait at most timeout_us for one frame (0: poll without waiting).
  virtual RxStatus receive(CanFrame& out, std::uint32_t timeout_us) = 0;
  virtual CanCounters counters() const = 0;
  // Replaces the acceptance filter (open after the bus is opened). It holds from
  // the return on for everything receive() delivers, frames that arrived before
  // the call and wait in a queue included; frames it stops are not counted.
  // False, with the filter unchanged, when id or mask has bits above 0x7FF or
  // the transport could not apply it.
  [[nodiscard]] virtual bool set_filter(std::uint32_t id, std::uint32_t mask) = 0;

 protected:
  // Not deletable through the interface: no deleting destructor, so a bare-metal
  // image never links operator delete. Owners hold the concrete type.
  ~CanBus() = default;
};

}  // namespace arcpilot::hal
