#pragma once

namespace arcpilot::fw {
const char* version();
}  // namespace arcpilot::fw
