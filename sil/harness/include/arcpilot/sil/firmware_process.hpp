// `arcpilot-fw` as a child process on a socket bus: started with the blob in its
// emulated flash file, watched, and stopped with SIGTERM at the end.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>

namespace arcpilot::sil {

class FirmwareProcess {
 public:
  FirmwareProcess() = default;
  ~FirmwareProcess() { stop(); }
  FirmwareProcess(const FirmwareProcess&) = delete;
  FirmwareProcess& operator=(const FirmwareProcess&) = delete;

  // False with a reason when the binary is missing or fork/exec fails.
  bool start(const std::filesystem::path& binary, const std::string& bus, const std::filesystem::path& flash,
             const std::filesystem::path& stderr_log, std::string& error);
  // The exit description when the child has ended ("exited with code 3", "killed by signal 11").
  std::optional<std::string> ended();
  // SIGTERM, then SIGKILL after a grace period; returns the exit code (or -signal).
  int stop();

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
};

// The arcpilot-fw next to the running executable.
std::filesystem::path default_firmware_binary();

}  // namespace arcpilot::sil
