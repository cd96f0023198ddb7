#include "arcpilot/hal/mps2/wake_timer.hpp"

#include "arcpilot/hal/mps2/board_limits.hpp"
#include "arcpilot/hal/mps2/mmio.hpp"

namespace arcpilot::hal::mps2 {
namespace {

constexpr std::uintptr_t kBase = 0x40000000u;
constexpr std::uintptr_t kCtrl = kBase + 0x0, kValue = kBase + 0x4, kReload = kBase + 0x8, kIntClear = kBase + 0xC;
constexpr std::uint32_t kCtrlEnable = 1u << 0, kCtrlIrqEnable = 1u << 3;
constexpr std::uint32_t kIrq = 8;

}  // namespace

void wake_timer_start(std::uint32_t period_us) {
  const std::uint32_t counts = period_us * (kCoreClockHz / 1'000'000u);
  mmio(kCtrl) = 0;
  mmio(kReload) = counts;
  mmio(kValue) = counts;
  mmio(kIntClear) = 1;
  mmio(kCtrl) = kCtrlEnable | kCtrlIrqEnable;
  nvic_enable(kIrq);
}

void wake_timer_isr() { mmio(kIntClear) = 1; }

}  // namespace arcpilot::hal::mps2
