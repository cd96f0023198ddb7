// Cycle counter from SysTick. QEMU models no DWT cycle counter, so the 24-bit
// SysTick down-counter, clocked by the core clock and extended in software by its
// wrap interrupt, is the one time base that exists both on the board and in QEMU.
#pragma once

#include <cstdint>

#include "arcpilot/hal/mps2/board_limits.hpp"

namespace arcpilot::hal::mps2 {

void systick_start();            // reload 2^24 - 1, core clock, wrap interrupt on
std::uint64_t systick_cycles();  // core cycles since systick_start()
void systick_wrap_isr();         // SysTick_Handler calls this

}  // namespace arcpilot::hal::mps2
