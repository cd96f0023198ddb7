// Cycle counter from SysTick. QEMU models no DWT cycle counter, so the 24-bit
// SysTick down-counter, clocked by the core clock and extended in software by its
// wrap interrupt, is the one time base that exists both on the board and in QEMU.
#pragma once

#include <cstdint>

namespace arcpilot::hal::mps2 {

// MPS2 core/SysTick clock (QEMU: SYSCLK_FRQ of hw/arm/mps2.c).
inline constexpr std::uint32_t kCoreClockHz = 25'000'000;

void systick_start();            // reload 2^24 - 1, core clock, wrap interrupt on
std::uint64_t systick_cycles();  // core cycles since systick_start()
void systick_wrap_isr();         // SysTick_Handler calls this

}  // namespace arcpilot::hal::mps2
