#include "arcpilot/fw/version.hpp"

namespace arcpilot::fw {
const char* version() { return "0.1.0"; }
}  // namespace arcpilot::fw
