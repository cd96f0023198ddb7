// Deadline arithmetic for poll loops that take a timeout in microseconds.
#pragma once

#include <poll.h>
#include <time.h>

#include <cstdint>

namespace arcpilot::hal::host::detail {

inline std::uint64_t mono_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

// ppoll until `deadline_us` (CLOCK_MONOTONIC). Returns ppoll's result; 0 once the
// deadline has passed; -1 with errno EINTR when a signal arrived.
inline int poll_until(pollfd* fds, nfds_t n, std::uint64_t deadline_us) {
  const std::uint64_t now = mono_us();
  const std::uint64_t left = deadline_us > now ? deadline_us - now : 0;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(left / 1000000u);
  ts.tv_nsec = static_cast<long>((left % 1000000u) * 1000u);
  return ppoll(fds, n, &ts, nullptr);
}

}  // namespace arcpilot::hal::host::detail
