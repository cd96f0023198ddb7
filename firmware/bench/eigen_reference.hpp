// The ARC policy network written plainly with fixed-size Eigen matrices, on the
// weights of an f32 blob: the yardstick Policy::act must not be slower than.
#pragma once

#include <memory>
#include <span>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/history.hpp"

namespace arcpilot::bench {

class EigenReference {
 public:
  // Copies the tensors of a parsed f32 ARC blob; nullptr for anything else.
  static std::unique_ptr<EigenReference> from_blob(std::span<const std::uint8_t> blob);
  virtual ~EigenReference() = default;
  virtual float act(const fw::ObsWindow& window) const = 0;
};

}  // namespace arcpilot::bench
