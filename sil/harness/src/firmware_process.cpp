#include "arcpilot/sil/firmware_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

namespace arcpilot::sil {

std::filesystem::path default_firmware_binary() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("arcpilot-fw") : self.parent_path() / "arcpilot-fw";
}

bool FirmwareProcess::start(const std::filesystem::path& binary, const std::string& bus,
                            const std::filesystem::path& flash, const std::filesystem::path& stderr_log,
                            std::string& error) {
  if (access(binary.c_str(), X_OK) != 0) {
    error = "firmware binary " + binary.string() + " not found or not executable";
    return false;
  }
  // Its info lines go to the run's firmware.log; on a terminal only warnings.
  std::vector<std::string> args{binary.string(), "--bus", bus, "--flash", flash.string(), "--log-level",
                                stderr_log.empty() ? "warn" : "info"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    error = std::string("fork failed: ") + std::strerror(errno);
    return false;
  }
  if (pid == 0) {
    if (!stderr_log.empty()) {
      const int fd = open(stderr_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  pid_ = pid;
  reaped_ = false;
  return true;
}

namespace {
std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "ended";
}
}  // namespace

std::optional<std::string> FirmwareProcess::ended() {
  if (pid_ < 0) return std::nullopt;
  if (!reaped_) {
    const pid_t r = waitpid(pid_, &status_, WNOHANG);
    if (r != pid_) return std::nullopt;
    reaped_ = true;
  }
  return describe(status_);
}

int FirmwareProcess::stop() {
  if (pid_ < 0) return 0;
  if (!reaped_) {
    kill(pid_, SIGTERM);
    for (int i = 0; i < 200 && !reaped_; ++i) {  // 2 s grace
      if (waitpid(pid_, &status_, WNOHANG) == pid_) reaped_ = true;
      else std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!reaped_) {
      kill(pid_, SIGKILL);
      while (waitpid(pid_, &status_, 0) < 0 && errno == EINTR) {
      }
      reaped_ = true;
    }
  }
  pid_ = -1;
  return WIFEXITED(status_) ? WEXITSTATUS(status_) : -(WIFSIGNALED(status_) ? WTERMSIG(status_) : 1);
}

}  // namespace arcpilot::sil
