// Memory-mapped register access and the NVIC and interrupt-mask operations the
// board drivers share.
#pragma once

#include <cstdint>

namespace arcpilot::hal::mps2 {

inline volatile std::uint32_t& mmio(std::uintptr_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }

inline void nvic_enable(std::uint32_t irq) { mmio(0xE000E100u + 4u * (irq / 32u)) = 1u << (irq % 32u); }

// Interrupts off for the lifetime of the guard, restored (not forced on) after.
class IrqGuard {
 public:
  IrqGuard() { asm volatile("mrs %0, primask\n cpsid i" : "=r"(primask_)::"memory"); }
  ~IrqGuard() { asm volatile("msr primask, %0" ::"r"(primask_) : "memory"); }
  IrqGuard(const IrqGuard&) = delete;
  IrqGuard& operator=(const IrqGuard&) = delete;

 private:
  std::uint32_t primask_ = 0;
};

}  // namespace arcpilot::hal::mps2
