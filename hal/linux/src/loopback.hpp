// In-process bus: every endpoint receives what the others send, in order.
#pragma once

#include <memory>

#include "arcpilot/hal/linux/bus.hpp"

namespace arcpilot::hal::host {

std::unique_ptr<LinuxCanBus> open_loopback();

}  // namespace arcpilot::hal::host
