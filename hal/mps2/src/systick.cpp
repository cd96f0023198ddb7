#include "arcpilot/hal/mps2/systick.hpp"

namespace arcpilot::hal::mps2 {
namespace {

volatile std::uint32_t& reg(std::uintptr_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }

constexpr std::uintptr_t kSysTickCsr = 0xE000E010;
constexpr std::uintptr_t kSysTickRvr = 0xE000E014;
constexpr std::uintptr_t kSysTickCvr = 0xE000E018;
constexpr std::uintptr_t kScbIcsr = 0xE000ED04;
constexpr std::uint32_t kIcsrPendStSet = 1u << 26;
constexpr std::uint32_t kCsrEnable = 1u << 0, kCsrTickInt = 1u << 1, kCsrCoreClock = 1u << 2;
constexpr std::uint32_t kReload = 0x00FFFFFF;
constexpr std::uint64_t kPeriod = std::uint64_t{kReload} + 1;

volatile std::uint32_t g_wraps = 0;

}  // namespace

void systick_start() {
  reg(kSysTickCsr) = 0;
  reg(kSysTickRvr) = kReload;
  reg(kSysTickCvr) = 0;  // any write clears the counter
  g_wraps = 0;
  reg(kSysTickCsr) = kCsrEnable | kCsrTickInt | kCsrCoreClock;
}

void systick_wrap_isr() { g_wraps = g_wraps + 1; }

std::uint64_t systick_cycles() {
  std::uint32_t primask = 0;
  asm volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  const std::uint32_t value = reg(kSysTickCvr);
  const bool wrap_pending = (reg(kScbIcsr) & kIcsrPendStSet) != 0;
  std::uint64_t wraps = g_wraps;
  asm volatile("msr primask, %0" ::"r"(primask) : "memory");
  // A wrap not yet counted by the ISR: it happened before the read if the counter
  // had already reloaded (value in the upper half), after it otherwise.
  if (wrap_pending && value > kReload / 2) ++wraps;
  return wraps * kPeriod + (kReload - value);
}

}  // namespace arcpilot::hal::mps2
