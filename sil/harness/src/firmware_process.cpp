#include "arcpilot/sil/firmware_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include "arcpilot/tools/error.hpp"

namespace arcpilot::sil {

std::filesystem::path default_firmware_binary() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("arcpilot-fw") : self.parent_path() / "arcpilot-fw";
}

std::string firmware_binary_problem(const std::filesystem::path& binary) {
  std::error_code ec;
  if (std::filesystem::is_directory(binary, ec))
    return binary.string() + ": is a directory, not the arcpilot-fw binary";
  if (!std::filesystem::is_regular_file(binary, ec) || access(binary.c_str(), X_OK) != 0) {
    return "firmware binary " + binary.string() + " not found or not executable";
  }
  return {};
}

namespace {

// The blob in an anonymous file: a memfd, else a temporary file unlinked at once.
int flash_fd(std::span<const std::uint8_t> blob) {
  int fd = memfd_create("arcpilot-fw-flash", MFD_CLOEXEC);
  if (fd < 0) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "arcpilot-fw-flash-XXXXXX").string();
    fd = mkostemp(tmpl.data(), O_CLOEXEC);
    if (fd >= 0) unlink(tmpl.c_str());
  }
  if (fd < 0) throw tools::Error(std::string("cannot create the firmware's flash file: ") + std::strerror(errno));
  for (std::size_t done = 0; done < blob.size();) {
    const ssize_t n = write(fd, blob.data() + done, blob.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      close(fd);
      throw tools::Error("cannot write the firmware's flash file: " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  return fd;
}

}  // namespace

void FirmwareProcess::start(const std::filesystem::path& binary, const std::string& bus,
                            std::span<const std::uint8_t> flash, const std::filesystem::path& stderr_log,
                            const std::vector<std::string>& extra) {
  if (std::string why = firmware_binary_problem(binary); !why.empty()) throw tools::Error(why);
  const int fd = flash_fd(flash);
  // Its info lines go to the run's firmware.log; on a terminal only warnings.
  std::vector<std::string> args{binary.string(),
                                "--bus",
                                bus,
                                "--flash",
                                "/proc/self/fd/" + std::to_string(fd),
                                "--log-level",
                                stderr_log.empty() ? "warn" : "info"};
  args.insert(args.end(), extra.begin(), extra.end());
  spawn(args, stderr_log, fd);
}

void FirmwareProcess::start_command(const std::vector<std::string>& argv, const std::filesystem::path& stderr_log) {
  if (argv.empty()) throw tools::Error("no command to start");
  spawn(argv, stderr_log, -1);
}

void FirmwareProcess::spawn(std::vector<std::string> args, const std::filesystem::path& stderr_log, int inherit_fd) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const std::string why = std::strerror(errno);
    if (inherit_fd >= 0) close(inherit_fd);
    throw tools::Error("fork failed: " + why);
  }
  if (pid == 0) {
    // Ends with the SIL, even when the SIL is killed (SIGKILL runs no cleanup).
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    if (inherit_fd >= 0) fcntl(inherit_fd, F_SETFD, 0);  // the flash file, inherited across exec
    if (!stderr_log.empty()) {
      const int log_fd = open(stderr_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (log_fd >= 0) dup2(log_fd, STDERR_FILENO);  // dup2 clears close-on-exec on the copy
    }
    execvp(argv[0], argv.data());
    _exit(127);
  }
  if (inherit_fd >= 0) close(inherit_fd);
  pid_ = pid;
  reaped_ = false;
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
      if (waitpid(pid_, &status_, WNOHANG) == pid_)
        reaped_ = true;
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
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
