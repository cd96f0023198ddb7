// The policy's input window h_t = (o_{t-4} .. o_t), oldest first (SPEC §2).
#pragma once

#include <array>
#include <cstddef>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/observation.hpp"
#include "arcpilot/fw/types.hpp"

namespace arcpilot::fw {

class History {
 public:
  // Starts a new episode: the next push fills the whole window with its
  // observation (SPEC: padded at episode start by repeating o_0).
  void reset() { count_ = 0; }

  void push(const Observation& o);

  // Valid after the first push. Row 0 is the oldest, row kWindow-1 the newest.
  const ObsWindow& window() const { return window_; }
  const Observation& newest() const { return window_[arch::kWindow - 1]; }
  // Observations pushed since reset, saturating at kWindow.
  std::size_t count() const { return count_; }
  bool empty() const { return count_ == 0; }

 private:
  ObsWindow window_{};
  std::size_t count_ = 0;
};

}  // namespace arcpilot::fw
