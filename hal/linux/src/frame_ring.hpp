// A bounded receive FIFO of frames in a fixed array: a backend that queues
// frames allocates once, when it is opened, never per frame.
#pragma once

#include <array>
#include <cstddef>

#include "arcpilot/hal/can.hpp"

namespace arcpilot::hal::host::detail {

template <std::size_t N>
class FrameRing {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  // False when full (the caller counts the drop).
  bool push(const CanFrame& f) {
    if (size_ == N) return false;
    buf_[(head_ + size_) % N] = f;
    ++size_;
    return true;
  }
  bool pop(CanFrame& out) {
    if (size_ == 0) return false;
    out = buf_[head_];
    head_ = (head_ + 1) % N;
    --size_;
    return true;
  }
  // Keeps the frames the filter accepts, in order.
  void retain(const CanFilter& filter) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < size_; ++i) {
      const CanFrame& f = buf_[(head_ + i) % N];
      if (filter.accepts(f)) buf_[(head_ + kept++) % N] = f;
    }
    size_ = kept;
  }

 private:
  std::array<CanFrame, N> buf_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace arcpilot::hal::host::detail
