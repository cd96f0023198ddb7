// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, init and final xor
// 0xFFFFFFFF), slicing-by-4 over constexpr tables. Streaming: feed spans in order.
#pragma once

#include <cstdint>
#include <span>

namespace arcpilot::fw {

class Crc32 {
 public:
  void update(std::span<const std::uint8_t> bytes);
  std::uint32_t value() const { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

std::uint32_t crc32(std::span<const std::uint8_t> bytes);

}  // namespace arcpilot::fw
