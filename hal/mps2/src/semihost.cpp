#include "arcpilot/hal/mps2/semihost.hpp"

namespace arcpilot::hal::mps2 {
namespace {

// Operation numbers and the exit reason from the Arm semihosting specification.
constexpr std::uint32_t kSysWriteC = 0x03;
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::uint32_t call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void semihost_write(const char* text) { call(kSysWrite0, text); }

void semihost_putc(char c) { call(kSysWriteC, &c); }

void semihost_exit(std::uint32_t code) {
  // SYS_EXIT_EXTENDED takes {reason, subcode}; QEMU exits with subcode.
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, code};
  call(kSysExitExtended, block);
  for (;;) asm volatile("bkpt 0");  // no semihosting host: stay halted
}

}  // namespace arcpilot::hal::mps2
