// The rest of the HAL on Linux: monotonic clock, emulated flash file, stderr log.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "arcpilot/hal/clock.hpp"
#include "arcpilot/hal/log.hpp"
#include "arcpilot/hal/weight_storage.hpp"

namespace arcpilot::hal::host {

class MonotonicClock final : public Clock {
 public:
  std::uint64_t now_us() const override;  // CLOCK_MONOTONIC
};

// Size of the emulated flash partition that holds the blob.
inline constexpr std::size_t kFlashPartitionBytes = 256 * 1024;

// The emulated flash: a whole file read into a fixed buffer on a cache line
// (the firmware needs 16 bytes; at 64 the f32 Dense 200x200 rows' 32-byte
// loads never straddle two lines). The buffer is large: keep instances static.
class FileWeightStorage final : public WeightStorage {
 public:
  // False with a one-line reason when the file cannot be read or exceeds the
  // partition; the previous contents are then cleared.
  bool load(const std::string& path, std::string& error);
  std::span<const std::uint8_t> weights() const override { return {bytes_.data(), size_}; }

 private:
  alignas(64) std::array<std::uint8_t, kFlashPartitionBytes> bytes_{};
  std::size_t size_ = 0;
};

class StderrLog final : public Log {
 public:
  StderrLog(const char* prefix, LogLevel threshold) : prefix_(prefix), threshold_(threshold) {}
  void write(LogLevel level, const char* line) override;
  void set_threshold(LogLevel threshold) { threshold_ = threshold; }

 private:
  const char* prefix_;
  LogLevel threshold_;
};

}  // namespace arcpilot::hal::host
