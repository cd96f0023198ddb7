// Helpers of the blob tests: aligned copies and in-place field edits.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/crc32.hpp"

namespace blobtest {

// A 16-byte aligned buffer (vector storage is, with operator new) plus an offset.
struct Buffer {
  std::vector<std::uint8_t> storage;
  std::size_t shift = 0;
  Buffer(const std::vector<std::uint8_t>& b, std::size_t s) : storage(b.size() + 32), shift(s) {
    std::memcpy(storage.data() + shift, b.data(), b.size());
    size = b.size();
  }
  std::size_t size = 0;
  std::span<const std::uint8_t> span() const { return {storage.data() + shift, size}; }
};

inline void fix_crc(std::vector<std::uint8_t>& b) {
  using namespace arcpilot::fw::blob;
  using arcpilot::fw::get_u16, arcpilot::fw::get_u32, arcpilot::fw::get_u64;
  using arcpilot::fw::put_u16, arcpilot::fw::put_u32, arcpilot::fw::put_u64;
  arcpilot::fw::Crc32 c;
  const std::size_t total = get_u32(b, kOffTotalSize) <= b.size() ? get_u32(b, kOffTotalSize) : b.size();
  const std::span<const std::uint8_t> s(b.data(), total);
  c.update(s.first(kOffCrc));
  c.update(s.subspan(kOffCrc + 4));
  put_u32(b, kOffCrc, c.value());
}

inline arcpilot::fw::BlobError parse(const std::vector<std::uint8_t>& b) {
  arcpilot::fw::BlobInfo info;
  return arcpilot::fw::parse_blob(b, info);
}

}  // namespace blobtest
