// Monotonic time for the firmware: periodic status and inference timing.
#pragma once

#include <cstdint>

namespace arcpilot::hal {

class Clock {
 public:
  // Microseconds since an arbitrary origin; never goes backwards.
  virtual std::uint64_t now_us() const = 0;

 protected:
  // Not deletable through the interface: no deleting destructor, so a bare-metal
  // image never links operator delete. Owners hold the concrete type.
  ~Clock() = default;
};

}  // namespace arcpilot::hal
