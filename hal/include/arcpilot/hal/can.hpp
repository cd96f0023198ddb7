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

enum class RxStatus : std::uint8_t {
  kFrame = 0,    // a frame was written to the output
  kTimeout = 1,  // nothing arrived within the timeout
  kError = 2,    // the transport failed (counted in errors); try again later
};

class CanBus {
 public:
  // Queue one frame for transmission. False when it could not be queued (counted).
  virtual bool send(const CanFrame& frame) = 0;
  // Wait at most timeout_us for one frame (0: poll without waiting).
  virtual RxStatus receive(CanFrame& out, std::uint32_t timeout_us) = 0;
  virtual CanCounters counters() const = 0;

 protected:
  // Not deletable through the interface: no deleting destructor, so a bare-metal
  // image never links operator delete. Owners hold the concrete type.
  ~CanBus() = default;
};

}  // namespace arcpilot::hal
