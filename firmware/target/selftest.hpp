// The self-test: runs the Controller over the .golden records and prints one
// line per tick over semihosting; docs/TARGET.md describes the lines.
#pragma once

#include <cstdint>
#include <span>

namespace arcpilot::fw {
class Controller;
}

namespace arcpilot::target {

// `golden` is the whole .golden window. Returns an exit code of golden_format.hpp.
int run_selftest(fw::Controller& controller, std::span<const std::uint8_t> golden);

}  // namespace arcpilot::target
