#include "arcpilot/fw/crc32.hpp"

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

using arcpilot::fw::Crc32;
using arcpilot::fw::crc32;

namespace {
std::span<const std::uint8_t> bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// Bitwise reference, independent of the table code.
std::uint32_t crc_bitwise(std::span<const std::uint8_t> b) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (auto v : b) {
    c ^= v;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return ~c;
}
}  // namespace

TEST(Crc32, CheckValue) {
  EXPECT_EQ(crc32(bytes("123456789")), 0xCBF43926u);  // the IEEE CRC-32 check value
  EXPECT_EQ(crc32({}), 0u);
}

TEST(Crc32, MatchesBitwiseAtEveryLengthAndSplit) {
  std::vector<std::uint8_t> data(67);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 37 + 11);
  for (std::size_t n = 0; n <= data.size(); ++n) {
    const std::span<const std::uint8_t> s(data.data(), n);
    ASSERT_EQ(crc32(s), crc_bitwise(s)) << n;
    for (std::size_t cut = 0; cut <= n; cut += 5) {
      Crc32 c;
      c.update(s.first(cut));
      c.update(s.subspan(cut));
      ASSERT_EQ(c.value(), crc_bitwise(s)) << n << " " << cut;
    }
  }
}
