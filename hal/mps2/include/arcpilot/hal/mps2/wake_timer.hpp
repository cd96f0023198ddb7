// A periodic interrupt from CMSDK APB timer 0 (0x40000000, IRQ 8) whose only job
// is to end WFI, so that a wait for UART bytes honours its timeout. Off until
// started: the self-test's instruction counts see no extra interrupts.
#pragma once

#include <cstdint>

namespace arcpilot::hal::mps2 {

void wake_timer_start(std::uint32_t period_us);
void wake_timer_isr();  // TIMER0's handler calls this

// Sleeps until the next interrupt unless `ready` already holds; checked with
// interrupts off so that an interrupt between the check and WFI still wakes it.
template <typename Ready>
void sleep_unless(Ready ready) {
  asm volatile("cpsid i" ::: "memory");
  if (!ready()) asm volatile("dsb\n wfi" ::: "memory");
  asm volatile("cpsie i" ::: "memory");
}

}  // namespace arcpilot::hal::mps2
