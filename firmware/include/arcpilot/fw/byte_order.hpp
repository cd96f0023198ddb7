// Little-endian integers in byte buffers, bytewise: valid at any alignment on
// any host. The blob format and every host reader of little-endian files use
// these; the CAN codec has its own field-level access (protocol.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace arcpilot::fw {

inline std::uint16_t get_u16(std::span<const std::uint8_t> b, std::size_t off) {
  return static_cast<std::uint16_t>(b[off] | (b[off + 1] << 8));
}
inline std::uint32_t get_u32(std::span<const std::uint8_t> b, std::size_t off) {
  return std::uint32_t{b[off]} | (std::uint32_t{b[off + 1]} << 8) | (std::uint32_t{b[off + 2]} << 16) |
         (std::uint32_t{b[off + 3]} << 24);
}
inline std::uint64_t get_u64(std::span<const std::uint8_t> b, std::size_t off) {
  return std::uint64_t{get_u32(b, off)} | (std::uint64_t{get_u32(b, off + 4)} << 32);
}
inline void put_u16(std::span<std::uint8_t> b, std::size_t off, std::uint16_t v) {
  b[off] = static_cast<std::uint8_t>(v & 0xFFu);
  b[off + 1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::span<std::uint8_t> b, std::size_t off, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) b[off + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFu);
}
inline void put_u64(std::span<std::uint8_t> b, std::size_t off, std::uint64_t v) {
  put_u32(b, off, static_cast<std::uint32_t>(v & 0xFFFFFFFFu));
  put_u32(b, off + 4, static_cast<std::uint32_t>(v >> 32));
}

}  // namespace arcpilot::fw
