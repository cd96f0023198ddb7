// `arcpilot-fw` as a child process on a socket bus: started with the blob in its
// emulated flash file, watched, and stopped with SIGTERM at the end.
//
// The flash file is never a file in a folder: the blob goes into an anonymous
// memory file (memfd) that the child inherits and opens as /proc/self/fd/N. No
// name exists that a crash, a signal or SIGKILL could leave behind, and there
// is no window between creating and removing one. (The fallback where memfd is
// missing is a temporary file unlinked at once, which is nearly as good.) The
// child also gets SIGTERM when the SIL process dies, however it dies.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace arcpilot::sil {

class FirmwareProcess {
 public:
  FirmwareProcess() = default;
  ~FirmwareProcess() { stop(); }
  FirmwareProcess(const FirmwareProcess&) = delete;
  FirmwareProcess& operator=(const FirmwareProcess&) = delete;

  // Throws tools::Error when the binary is missing or fork/exec fails. The
  // child's stderr goes to `stderr_log` unless that is empty; `extra` are more
  // arcpilot-fw flags.
  void start(const std::filesystem::path& binary, const std::string& bus, std::span<const std::uint8_t> flash,
             const std::filesystem::path& stderr_log, const std::vector<std::string>& extra = {});
  // Any other runner of the firmware (qemu-system-arm for the board image);
  // argv[0] is looked up in PATH. stderr as for start().
  void start_command(const std::vector<std::string>& argv, const std::filesystem::path& stderr_log);
  // The exit description when the child has ended ("exited with code 3", "killed by signal 11").
  std::optional<std::string> ended();
  // SIGTERM, then SIGKILL after a grace period; returns the exit code (or -signal).
  int stop();

 private:
  void spawn(std::vector<std::string> args, const std::filesystem::path& stderr_log, int inherit_fd);

  pid_t pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
};

// The arcpilot-fw next to the running executable.
std::filesystem::path default_firmware_binary();
// Empty when `binary` is an executable file, else why it cannot be started.
std::string firmware_binary_problem(const std::filesystem::path& binary);

}  // namespace arcpilot::sil
