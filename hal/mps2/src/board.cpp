#include "arcpilot/hal/mps2/board.hpp"

#include "arcpilot/hal/mps2/flash_sections.hpp"
#include "arcpilot/hal/mps2/semihost.hpp"
#include "arcpilot/hal/mps2/systick.hpp"

namespace arcpilot::hal::mps2 {

std::uint64_t SysTickClock::now_us() const { return systick_cycles() / (kCoreClockHz / 1'000'000u); }

std::span<const std::uint8_t> SectionWeightStorage::weights() const {
  const auto window = weights_window();
  // Erased flash reads 0xFF: the linker's placeholder or a wiped sector.
  bool erased = true;
  for (std::size_t i = 0; i < 16 && i < window.size(); ++i) erased = erased && window[i] == 0xFF;
  return erased ? std::span<const std::uint8_t>{} : window;
}

void SemihostLog::write(LogLevel level, const char* line) {
  semihost_write("[");
  semihost_write(log_level_name(level));
  semihost_write("] ");
  semihost_write(line);
  semihost_write("\n");
}

}  // namespace arcpilot::hal::mps2
