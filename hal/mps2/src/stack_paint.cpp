#include "arcpilot/hal/mps2/stack_paint.hpp"

#include <cstdint>

extern "C" std::uint32_t __stack_bottom[];  // NOLINT: linker script symbols
extern "C" std::uint32_t __stack_top[];

namespace arcpilot::hal::mps2 {
namespace {
constexpr std::uint32_t kPaint = 0xC0FFEE55u;
// Words left unpainted below the painter's own stack pointer (its frame and
// whatever the compiler spills while painting).
constexpr std::size_t kMarginWords = 16;
}  // namespace

void stack_paint() {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  volatile std::uint32_t* p = __stack_bottom;
  std::uint32_t* const end = sp - kMarginWords;
  while (p < end) *p++ = kPaint;  // bounded by the stack size
}

std::size_t stack_size_bytes() {
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                  reinterpret_cast<std::uintptr_t>(__stack_bottom));
}

std::size_t stack_used_bytes() {
  const volatile std::uint32_t* p = __stack_bottom;
  const std::uint32_t* const top = __stack_top;
  while (p < top && *p == kPaint) ++p;
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(top) - reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace arcpilot::hal::mps2
