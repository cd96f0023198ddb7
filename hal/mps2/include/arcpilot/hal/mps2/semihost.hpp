// ARM semihosting (the debugger/QEMU console): text output and ending the run
// with an exit code. Works only with a semihosting host attached (QEMU with
// -semihosting-config enable=on); on a board without one, bkpt halts the core.
#pragma once

#include <cstdint>

namespace arcpilot::hal::mps2 {

void semihost_write(const char* text);                // NUL-terminated, SYS_WRITE0
void semihost_putc(char c);                           // SYS_WRITEC
[[noreturn]] void semihost_exit(std::uint32_t code);  // SYS_EXIT_EXTENDED

}  // namespace arcpilot::hal::mps2
