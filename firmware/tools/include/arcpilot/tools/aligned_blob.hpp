// A blob's bytes in aligned storage: the firmware reads weights in place and
// refuses tensors off a 16-byte boundary (kTensorMisaligned), like flash on the
// board. The base is a cache line, as the host firmware's emulated flash, so
// the f32 kernels' 32-byte loads of the large layer never straddle two lines.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace arcpilot::tools {

class AlignedBlob {
 public:
  explicit AlignedBlob(std::span<const std::uint8_t> bytes)
      : blocks_((bytes.size() + sizeof(Block) - 1) / sizeof(Block)), size_(bytes.size()) {
    // Copied block by block: GCC 12 sees a bound it cannot prove in one memcpy
    // of bytes.size() (-Wstringop-overflow) when the copy is inlined.
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      const std::size_t at = i * sizeof(Block);
      std::memcpy(blocks_[i].b, bytes.data() + at, std::min(sizeof(Block), size_ - at));
    }
  }
  std::span<const std::uint8_t> bytes() const { return {reinterpret_cast<const std::uint8_t*>(blocks_.data()), size_}; }

 private:
  struct alignas(64) Block {
    std::uint8_t b[64];
  };
  std::vector<Block> blocks_;
  std::size_t size_;
};

}  // namespace arcpilot::tools
