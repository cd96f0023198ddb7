// A blob's bytes in 16-byte aligned storage: the firmware reads weights in place
// and refuses unaligned ones (kTensorMisaligned), like flash on the board.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace arcpilot::tools {

class AlignedBlob {
 public:
  explicit AlignedBlob(std::span<const std::uint8_t> bytes) : blocks_((bytes.size() + 15) / 16), size_(bytes.size()) {
    if (!bytes.empty()) std::memcpy(blocks_.data(), bytes.data(), bytes.size());
  }
  std::span<const std::uint8_t> bytes() const { return {reinterpret_cast<const std::uint8_t*>(blocks_.data()), size_}; }

 private:
  struct alignas(16) Block {
    std::uint8_t b[16];
  };
  std::vector<Block> blocks_;
  std::size_t size_;
};

}  // namespace arcpilot::tools
