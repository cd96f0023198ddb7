// The flight policy: a validated blob's weights, used in place, and the
// allocation-free inference over them (float32 or fixed point, by the blob).
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <span>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/policy_net.hpp"

namespace arcpilot::fw {

class Policy {
 public:
  // Views the weights in `flash`, which must outlive the Policy and start at a
  // 16-byte aligned address (the host build also copies the LSTM rows' 640
  // straddling weights at load: reload after rewriting flash). On error the
  // Policy is unchanged.
  BlobError load(std::span<const std::uint8_t> flash);
  void unload() { loaded_ = false; }
  bool loaded() const { return loaded_; }
  const BlobInfo& info() const { return info_; }

  // window[0] oldest .. window[kWindow-1] newest, normalised observations in
  // [0, 1]. Returns a_n in [-1, 1]; NaN/Inf propagate from the weights (f32), and
  // an unloaded Policy returns NaN (the limiter turns both into a fault).
  float act(const ObsWindow& window);

 private:
  BlobInfo info_{};
  bool loaded_ = false;
  nn::PolicyNet<nn::F32> f32_{};
  nn::PolicyNet<nn::Fixed> fixed_{};
  // One scratch area for whichever number type is loaded.
  static constexpr std::size_t kScratchBytes = sizeof(nn::Scratch<nn::F32>) > sizeof(nn::Scratch<nn::Fixed>)
                                                   ? sizeof(nn::Scratch<nn::F32>)
                                                   : sizeof(nn::Scratch<nn::Fixed>);
  alignas(16) std::byte scratch_[kScratchBytes]{};
  nn::Scratch<nn::F32>* s_f32_ = nullptr;
  nn::Scratch<nn::Fixed>* s_fixed_ = nullptr;
};

}  // namespace arcpilot::fw
