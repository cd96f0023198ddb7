#include "arcpilot/hal/mps2/watchdog.hpp"

#include "arcpilot/hal/mps2/board_limits.hpp"
#include "arcpilot/hal/mps2/mmio.hpp"

namespace arcpilot::hal::mps2 {
namespace {

constexpr std::uintptr_t kBase = 0x40008000u;
constexpr std::uintptr_t kLoad = kBase + 0x000, kControl = kBase + 0x008, kIntClr = kBase + 0x00C;
constexpr std::uintptr_t kRis = kBase + 0x010, kLock = kBase + 0xC00;
constexpr std::uint32_t kControlIntEn = 1u << 0, kControlResEn = 1u << 1;
constexpr std::uint32_t kUnlock = 0x1ACCE551u;

}  // namespace

void watchdog_start(std::uint32_t stage_ms) {
  mmio(kLock) = kUnlock;
  mmio(kLoad) = stage_ms * (kCoreClockHz / 1000u);
  mmio(kControl) = kControlIntEn | kControlResEn;
  mmio(kLock) = 0;
}

void watchdog_kick() {
  mmio(kLock) = kUnlock;
  mmio(kIntClr) = 1;  // clears the interrupt and reloads the counter
  mmio(kLock) = 0;
}

bool watchdog_expired_once() { return (mmio(kRis) & 1u) != 0; }

}  // namespace arcpilot::hal::mps2
