#include "arcpilot/hal/linux/bus.hpp"

#include "loopback.hpp"
#include "socketcan.hpp"
#include "unix_bus.hpp"

namespace arcpilot::hal::host {

bool filter_accepts(const BusOptions& options, const CanFrame& frame) {
  if (options.filter_mask == 0) return true;
  if ((frame.id & (kCanIdExtendedFlag | kCanIdRemoteFlag)) != 0) return false;
  return (frame.id & options.filter_mask) == (options.filter_id & options.filter_mask);
}

std::unique_ptr<LinuxCanBus> open_bus(std::string_view spec, std::string& error, const BusOptions& options) {
  constexpr std::string_view kSocketCan = "socketcan:";
  constexpr std::string_view kUnix = "unix:";
  if (spec == "loopback") return open_loopback(options);
  if (spec.substr(0, kSocketCan.size()) == kSocketCan) {
    return open_socketcan(std::string(spec.substr(kSocketCan.size())), options, error);
  }
  if (spec.substr(0, kUnix.size()) == kUnix) {
    return open_unix_bus(std::string(spec.substr(kUnix.size())), options, error);
  }
  error = "unknown bus '" + std::string(spec) + "': expected socketcan:IFACE, unix:PATH or loopback";
  return nullptr;
}

}  // namespace arcpilot::hal::host
