#include "arcpilot/hal/mps2/flash_sections.hpp"

extern "C" const std::uint8_t __weights_window_start[];  // NOLINT: linker symbols
extern "C" const std::uint8_t __weights_window_size[];
extern "C" const std::uint8_t __golden_window_start[];
extern "C" const std::uint8_t __golden_window_size[];

namespace arcpilot::hal::mps2 {
namespace {
// A linker-defined absolute symbol's value is its address.
std::size_t symbol_value(const std::uint8_t* sym) { return reinterpret_cast<std::uintptr_t>(sym); }
}  // namespace

std::span<const std::uint8_t> weights_window() { return {__weights_window_start, symbol_value(__weights_window_size)}; }

std::span<const std::uint8_t> golden_window() { return {__golden_window_start, symbol_value(__golden_window_size)}; }

}  // namespace arcpilot::hal::mps2
