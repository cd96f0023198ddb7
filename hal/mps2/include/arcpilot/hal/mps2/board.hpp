// The HAL implementations of the MPS2-AN386 board: SysTick clock, weight storage
// from the .weights section, log over semihosting, and a CAN bus that is absent
// (the board has no CAN controller; the image runs the self-test instead).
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

class AbsentCanBus final : public CanBus {
 public:
  static constexpr bool present() { return false; }
  bool send(const CanFrame& frame) override;                           // always false, counted dropped
  RxStatus receive(CanFrame& out, std::uint32_t timeout_us) override;  // always kError, counted
  CanCounters counters() const override { return counters_; }
  // Nothing is ever delivered, so every valid filter holds; no controller to set.
  bool set_filter(std::uint32_t id, std::uint32_t mask) override { return CanFilter{id, mask}.valid(); }

 private:
  CanCounters counters_{};
};

}  // namespace arcpilot::hal::mps2
