// The board image as the SIL's firmware (processor in the loop, docs/TARGET.md
// "Flying the image"): the blob flashed into a copy of the Cortex-M4F image,
// qemu-system-arm -M mps2-an386 running it with UART0 on a Unix socket, and the
// SLCAN bus to that socket. The simulator still owns time: the image answers
// every SYNC as arcpilot-fw does.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include "arcpilot/sil/firmware_process.hpp"

namespace arcpilot::sil {

inline constexpr const char* kTargetBoard = "mps2-an386";  // the one board with an image
inline constexpr std::uint32_t kTargetTimeoutMs = 5000;    // the SIL's per-tick deadline for it

struct TargetOptions {
  std::filesystem::path image;                     // empty: default_target_image()
  std::filesystem::path qemu = "qemu-system-arm";  // looked up in PATH
  // -icount shift=0: 1 ns of virtual time per instruction, so the image's
  // inference_us x 1000 is its instruction count (docs/TARGET.md, "Budgets").
  bool icount = false;
};

class TargetImage {
 public:
  TargetImage() = default;
  ~TargetImage();
  TargetImage(const TargetImage&) = delete;
  TargetImage& operator=(const TargetImage&) = delete;

  // Flashes the blob into a copy of the image in a private temporary folder and
  // starts QEMU; its stderr (QEMU's diagnostics and the image's semihosting
  // console) goes to `log` unless that is empty. Throws tools::Error for a
  // missing image or QEMU, a blob the flasher refuses, or a failed start.
  void start(const TargetOptions& opt, std::span<const std::uint8_t> blob, const std::filesystem::path& log);
  // Waits until QEMU listens on the UART socket; false when it ended or the time ran out.
  bool wait_listening(std::chrono::milliseconds limit);
  std::string bus_spec() const { return "slcan:" + socket_.string(); }
  std::optional<std::string> ended();  // "qemu-system-arm exited with code 1" once it has ended
  void stop();                         // ends QEMU and removes the temporary folder

 private:
  FirmwareProcess qemu_;
  std::filesystem::path dir_;
  std::filesystem::path socket_;
};

// The image the host build cross-built (build/<preset>/cortex-m4f/bin/...).
std::filesystem::path default_target_image();
// The QEMU command line that runs `elf` with UART0 on `uart_socket` (a listening server).
std::vector<std::string> qemu_command(const std::filesystem::path& qemu, const std::filesystem::path& elf,
                                      const std::filesystem::path& uart_socket, bool icount = false);

}  // namespace arcpilot::sil
