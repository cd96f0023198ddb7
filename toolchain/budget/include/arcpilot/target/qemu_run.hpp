// Running the image under qemu-system-arm -M mps2-an386 with semihosting, and
// reading what it printed. With `icount` the virtual clock advances exactly one
// nanosecond per guest instruction (-icount shift=0), which turns the image's
// SysTick cycle counts into instruction counts (docs/TARGET.md).
#pragma once

#include <filesystem>
#include <string>

namespace arcpilot::target {

struct QemuResult {
  int exit_code = -1;       // the image's semihosting exit code
  std::string output;       // semihosting console text
  std::string diagnostics;  // QEMU's own stderr
};

struct QemuOptions {
  std::filesystem::path qemu = "qemu-system-arm";
  bool icount = true;
  int timeout_s = 60;
};

// Throws tools::Error when QEMU cannot start, crashes or times out.
QemuResult run_image(const std::filesystem::path& elf, const QemuOptions& opt);

// ns of virtual time per SysTick count at the MPS2 core clock (25 MHz): with
// -icount shift=0 that is instructions per count.
inline constexpr double kInstructionsPerSysTickCount = 40.0;

}  // namespace arcpilot::target
