// A bounded receive FIFO of frames in a fixed array behind the participant's
// acceptance filter: a backend that queues frames allocates once, when it is
// opened, never per frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "arcpilot/hal/can.hpp"

namespace arcpilot::hal::host::detail {

template <std::size_t N>
class FrameRing {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  enum class Push : std::uint8_t { kQueued, kFiltered, kFull };
  // kFull: the caller counts the drop.
  [[nodiscard]] Push push(const CanFrame& f) {
    if (!filter_.accepts(f)) return Push::kFiltered;
    if (size_ == N) return Push::kFull;
    buf_[(head_ + size_) % N] = f;
    ++size_;
    return Push::kQueued;
  }
  bool pop(CanFrame& out) {
    if (size_ == 0) return false;
    out = buf_[head_];
    head_ = (head_ + 1) % N;
    --size_;
    return true;
  }
  // CanBus::set_filter: a new filter also drops the queued frames it rejects
  // (kept in order), as a controller's filter bank would never have stored them.
  bool set_filter(std::uint32_t id, std::uint32_t mask) {
    const CanFilter filter{id, mask};
    if (!filter.valid()) return false;
    filter_ = filter;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < size_; ++i) {
      const CanFrame& f = buf_[(head_ + i) % N];
      if (filter_.accepts(f)) buf_[(head_ + kept++) % N] = f;
    }
    size_ = kept;
    return true;
  }

 private:
  CanFilter filter_{};
  std::array<CanFrame, N> buf_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace arcpilot::hal::host::detail
