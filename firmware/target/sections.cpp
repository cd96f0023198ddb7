// Initial contents of the patchable sections: erased flash (0xFF), which no blob or
// vector reader accepts. `arcpilot blob flash` and the self-test harness replace them.
#include <cstdint>

__attribute__((section(".weights"), used, aligned(16)))
const std::uint8_t g_weights_erased[16] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
                                           0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
__attribute__((section(".golden"), used, aligned(16)))
const std::uint8_t g_golden_erased[16] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
                                          0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
