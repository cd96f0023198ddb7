// Stack painting: the reset handler fills the unused stack with a pattern; the
// deepest word that no longer holds it is the high-water mark (docs/TARGET.md).
#pragma once

#include <cstddef>

namespace arcpilot::hal::mps2 {

void stack_paint();              // reset only: paints below the caller's frame
std::size_t stack_size_bytes();  // reserved by the linker script
std::size_t stack_used_bytes();  // high-water mark since stack_paint()

}  // namespace arcpilot::hal::mps2
