#include "arcpilot/hal/linux/platform.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace arcpilot::hal::host {

std::uint64_t MonotonicClock::now_us() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

bool FileWeightStorage::load(const std::string& path, std::string& error) {
  size_ = 0;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = "cannot open flash file '" + path + "': " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    error = path + ": is a directory, not a flash file";
    ::close(fd);
    return false;
  }
  // Read one byte past the partition to tell "fits exactly" from "too large".
  std::size_t total = 0;
  std::uint8_t extra = 0;
  for (;;) {
    std::uint8_t* dst = total < bytes_.size() ? bytes_.data() + total : &extra;
    const std::size_t want = total < bytes_.size() ? bytes_.size() - total : 1;
    const ssize_t n = ::read(fd, dst, want);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = "cannot read flash file '" + path + "': " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    if (n == 0) break;
    total += static_cast<std::size_t>(n);
    if (total > bytes_.size()) {
      error = "flash file '" + path + "' is larger than the " + std::to_string(bytes_.size()) + "-byte flash partition";
      ::close(fd);
      return false;
    }
  }
  ::close(fd);
  size_ = total;
  return true;
}

void StderrLog::write(LogLevel level, const char* line) {
  if (static_cast<int>(level) > static_cast<int>(threshold_)) return;
  std::fprintf(stderr, "%s: %s: %s\n", prefix_, log_level_name(level), line);
}

}  // namespace arcpilot::hal::host
