// The HAL implementations of the MPS2-AN386 board: SysTick clock, weight storage
// from the .weights section, log over semihosting. The board has no CAN
// controller: its CanBus is SLCAN over UART0 (slcan_uart_bus.hpp).
#pragma once

#include <cstdint>
#include <span>

#include "arcpilot/hal/hal.hpp"

namespace arcpilot::hal::mps2 {

class SysTickClock final : public Clock {
 public:
  std::uint64_t now_us() const override;  // systick_start() must have run (reset does it)
};

class SectionWeightStorage final : public WeightStorage {
 public:
  // The whole .weights window; empty when the section still holds erased flash.
  std::span<const std::uint8_t> weights() const override;
};

class SemihostLog final : public Log {
 public:
  void write(LogLevel level, const char* line) override;  // "[level] line\n"
};

}  // namespace arcpilot::hal::mps2
