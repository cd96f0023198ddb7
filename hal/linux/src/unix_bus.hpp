// A CAN bus over a Unix-domain socket, for hosts without vcan. See docs/PROTOCOL.md.
#pragma once

#include <memory>
#include <string>

#include "arcpilot/hal/linux/bus.hpp"

namespace arcpilot::hal::host {

std::unique_ptr<LinuxCanBus> open_unix_bus(const std::string& path, std::string& error);

}  // namespace arcpilot::hal::host
