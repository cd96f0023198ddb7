// Counts heap allocations made anywhere in the process while armed.
#pragma once

#include <cstddef>

namespace arcpilot::test {
void arm_alloc_hook();
// Disarms and returns the allocations seen since arm_alloc_hook().
std::size_t disarm_alloc_hook();
}  // namespace arcpilot::test
