#include "arcpilot/fw/history.hpp"

namespace arcpilot::fw {

void History::push(const Observation& o) {
  if (count_ == 0) {
    for (auto& row : window_) row = o;
  } else {
    // Shift by one row: 4 x 12 floats, cheaper than a ring plus a copy out.
    for (std::size_t i = 0; i + 1 < arch::kWindow; ++i) window_[i] = window_[i + 1];
    window_[arch::kWindow - 1] = o;
  }
  if (count_ < arch::kWindow) ++count_;
}

}  // namespace arcpilot::fw
