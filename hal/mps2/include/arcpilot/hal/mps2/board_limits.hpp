// The board backend's fixed sizes and periods, in one place (the firmware's own
// sizes are in firmware's arch.hpp, which the HAL may not include).
#pragma once

#include <cstddef>
#include <cstdint>

namespace arcpilot::hal::mps2 {

// MPS2 core, SysTick, APB timer, UART and watchdog clock (QEMU: SYSCLK_FRQ of hw/arm/mps2.c).
inline constexpr std::uint32_t kCoreClockHz = 25'000'000;

// UART0 line rate. QEMU delivers bytes as fast as the guest takes them whatever
// the divisor; a board at this rate moves 11,520 bytes/s (about 90 SLCAN frames
// per control tick of 1 s, the protocol needs 8).
inline constexpr std::uint32_t kUartBaud = 115'200;
// Ring sizes, powers of two. RX holds 89 ms of line time at kUartBaud, more than
// the slowest control step (~2 ms) plus a poll's frame work, so the RX interrupt
// never finds it full while the loop runs.
inline constexpr std::size_t kUartRxRing = 1024;
inline constexpr std::size_t kUartTxRing = 1024;

// Bytes one CanBus::receive() call takes from the RX ring at most before it
// returns, so a stream of garbage cannot hold the loop inside receive().
inline constexpr std::size_t kSlcanBytesPerReceive = 2 * kUartRxRing;

// The wake-up tick that ends WFI for receive timeouts (CMSDK APB timer 0).
inline constexpr std::uint32_t kWakeTickUs = 1000;

// Watchdog: the interrupt (NMI) after this long without a kick, the reset after
// twice this long. Far above the loop's longest iteration (poll timeout 10 ms
// plus frame work) so that a host stalling QEMU's vCPU thread does not trip it.
inline constexpr std::uint32_t kWatchdogStageMs = 1000;

}  // namespace arcpilot::hal::mps2
