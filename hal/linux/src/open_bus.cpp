#include "arcpilot/hal/linux/bus.hpp"

#include "arcpilot/hal/linux/slcan_bus.hpp"

#include "loopback.hpp"
#include "socketcan.hpp"
#include "unix_bus.hpp"

namespace arcpilot::hal::host {

std::unique_ptr<LinuxCanBus> open_bus(std::string_view spec, std::string& error) {
  constexpr std::string_view kSocketCan = "socketcan:";
  constexpr std::string_view kUnix = "unix:";
  constexpr std::string_view kSlcan = "slcan:";
  if (spec == "loopback") return open_loopback();
  if (spec.substr(0, kSocketCan.size()) == kSocketCan) {
    return open_socketcan(std::string(spec.substr(kSocketCan.size())), error);
  }
  if (spec.substr(0, kUnix.size()) == kUnix) {
    return open_unix_bus(std::string(spec.substr(kUnix.size())), error);
  }
  if (spec.substr(0, kSlcan.size()) == kSlcan) return open_slcan(std::string(spec.substr(kSlcan.size())), error);
  if (spec == "slcan") {
    error = "slcan: missing path: expected slcan:PATH, PATH a tty/pty or a Unix stream socket";
    return nullptr;
  }
  error = "unknown bus '" + std::string(spec) + "': expected socketcan:IFACE, unix:PATH, slcan:PATH or loopback";
  return nullptr;
}

}  // namespace arcpilot::hal::host
