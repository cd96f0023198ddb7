// SocketCAN raw socket on a named interface.
#pragma once

#include <memory>
#include <string>

#include "arcpilot/hal/linux/bus.hpp"

namespace arcpilot::hal::host {

std::unique_ptr<LinuxCanBus> open_socketcan(const std::string& iface, std::string& error);

}  // namespace arcpilot::hal::host
