// The SLCAN line codec (hal/slcan codec.hpp): every frame form round trip,
// command and reply lines, every error class counted, byte-at-a-time framing,
// LF and BEL, the line length limit, recovery after garbage.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "arcpilot/hal/slcan/codec.hpp"

namespace hal = arcpilot::hal;
namespace slcan = arcpilot::hal::slcan;

namespace {

// Feeds text byte by byte, collecting every completed item.
std::vector<slcan::Item> feed(slcan::LineDecoder& d, const std::string& text) {
  std::vector<slcan::Item> items;
  for (const char c : text) {
    slcan::Item it;
    if (d.feed(static_cast<std::uint8_t>(c), it)) items.push_back(it);
  }
  return items;
}

// The single item of one line.
slcan::Item one(const std::string& line) {
  slcan::LineDecoder d;
  const auto items = feed(d, line + "\r");
  EXPECT_EQ(items.size(), 1u) << line;
  return items.empty() ? slcan::Item{} : items[0];
}

std::string encode(const hal::CanFrame& f) {
  char buf[slcan::kFrameTextMax];
  const std::size_t n = slcan::encode_frame(f, buf, sizeof buf);
  return std::string(buf, n);
}

hal::CanFrame make(std::uint32_t id, std::uint8_t dlc) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  if ((id & hal::kCanIdRemoteFlag) == 0) {
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + 17 * i);
  }
  return f;
}

void expect_same(const hal::CanFrame& a, const hal::CanFrame& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.dlc, b.dlc);
  EXPECT_EQ(0, std::memcmp(a.data, b.data, sizeof a.data));
}

}  // namespace

TEST(SlcanCodec, LimitsAreTheDocumentedOnes) {
  EXPECT_EQ(slcan::kLineMax, 30u);
  EXPECT_EQ(slcan::kFrameTextMax, 27u);
  EXPECT_EQ(slcan::kFrameTextMaxTimestamped, 31u);
}

TEST(SlcanCodec, EncodesTheLawicelForms) {
  hal::CanFrame f;
  f.id = 0x123;
  f.dlc = 2;
  f.data[0] = 0xDE;
  f.data[1] = 0x0a;
  EXPECT_EQ(encode(f), "t1232DE0A\r");
  f.id = 0x1ABCDEF0 | hal::kCanIdExtendedFlag;
  EXPECT_EQ(encode(f), "T1ABCDEF02DE0A\r");
  f.id = 0x7FF | hal::kCanIdRemoteFlag;
  f.dlc = 5;
  EXPECT_EQ(encode(f), "r7FF5\r");
  f.id = 0x1FFFFFFF | hal::kCanIdRemoteFlag | hal::kCanIdExtendedFlag;
  f.dlc = 0;
  EXPECT_EQ(encode(f), "R1FFFFFFF0\r");
  f.id = 0;
  EXPECT_EQ(encode(f), "t0000\r");
}

TEST(SlcanCodec, EveryFrameFormRoundTripsForEveryDlc) {
  const std::uint32_t ids[] = {0x000,
                               0x7FF,
                               0x123,
                               0x000 | hal::kCanIdExtendedFlag,
                               0x1FFFFFFF | hal::kCanIdExtendedFlag,
                               0x0ABCDEF1 | hal::kCanIdExtendedFlag,
                               0x456 | hal::kCanIdRemoteFlag,
                               0x1234567 | hal::kCanIdExtendedFlag | hal::kCanIdRemoteFlag};
  for (const std::uint32_t id : ids) {
    for (std::uint8_t dlc = 0; dlc <= hal::kCanMaxDlc; ++dlc) {
      const hal::CanFrame f = make(id, dlc);
      const std::string text = encode(f);
      ASSERT_FALSE(text.empty());
      EXPECT_LE(text.size(), slcan::kFrameTextMax);
      EXPECT_EQ(text.back(), '\r');
      const slcan::Item it = one(text.substr(0, text.size() - 1));
      ASSERT_EQ(it.kind, slcan::Kind::kFrame) << text;
      EXPECT_FALSE(it.has_timestamp);
      expect_same(it.frame, f);
    }
  }
}

TEST(SlcanCodec, TimestampedFramesRoundTrip) {
  const hal::CanFrame f = make(0x1FFFFFFF | hal::kCanIdExtendedFlag, 8);
  char buf[slcan::kFrameTextMaxTimestamped];
  const std::size_t n = slcan::encode_frame_timestamped(f, 0xEA5F, buf, sizeof buf);
  ASSERT_EQ(n, slcan::kFrameTextMaxTimestamped);
  const std::string text(buf, n);
  EXPECT_EQ(text.substr(text.size() - 5), "EA5F\r");
  EXPECT_EQ(n - 1, slcan::kLineMax);  // the longest line there is
  const slcan::Item it = one(text.substr(0, n - 1));
  ASSERT_EQ(it.kind, slcan::Kind::kFrame);
  expect_same(it.frame, f);
  EXPECT_TRUE(it.has_timestamp);
  EXPECT_EQ(it.timestamp_ms, 0xEA5F);
  const slcan::Item r = one("r1232beef");  // remote, dlc 2, timestamp 0xBEEF (lower case)
  ASSERT_EQ(r.kind, slcan::Kind::kFrame);
  EXPECT_EQ(r.frame.id, 0x123u | hal::kCanIdRemoteFlag);
  EXPECT_EQ(r.frame.dlc, 2);
  EXPECT_EQ(r.timestamp_ms, 0xBEEF);
}

TEST(SlcanCodec, DecodesLowerCaseHex) {
  const slcan::Item it = one("t7ff2abcd");
  ASSERT_EQ(it.kind, slcan::Kind::kFrame);
  EXPECT_EQ(it.frame.id, 0x7FFu);
  EXPECT_EQ(it.frame.data[0], 0xAB);
  EXPECT_EQ(it.frame.data[1], 0xCD);
}

TEST(SlcanCodec, EncodeRefusesInvalidFramesAndSmallBuffers) {
  char buf[slcan::kFrameTextMax];
  hal::CanFrame f = make(0x123, 8);
  f.dlc = 9;
  EXPECT_EQ(slcan::encode_frame(f, buf, sizeof buf), 0u);
  f = make(0x800, 1);  // a standard id needs 11 bits
  EXPECT_EQ(slcan::encode_frame(f, buf, sizeof buf), 0u);
  f = make(0x20000000 | hal::kCanIdExtendedFlag, 1);  // 30 bits
  EXPECT_EQ(slcan::encode_frame(f, buf, sizeof buf), 0u);
  f = make(0x123, 8);  // "t1238" + 16 + CR = 22
  EXPECT_EQ(slcan::encode_frame(f, buf, 21), 0u);
  EXPECT_EQ(slcan::encode_frame(f, buf, 22), 22u);
  EXPECT_EQ(slcan::encode_frame(f, nullptr, 22), 0u);
  std::memset(buf, 'x', sizeof buf);
  EXPECT_EQ(slcan::encode_frame(make(0x1FFFFFFF | hal::kCanIdExtendedFlag, 8), buf, 26), 0u);
  EXPECT_EQ(buf[0], 'x');  // nothing written
  EXPECT_EQ(slcan::encode_frame(make(0x1FFFFFFF | hal::kCanIdExtendedFlag, 8), buf, 27), 27u);
}

TEST(SlcanCodec, CommandAndReplyLines) {
  EXPECT_EQ(one("O").kind, slcan::Kind::kOpen);
  EXPECT_EQ(one("L").kind, slcan::Kind::kListen);
  EXPECT_EQ(one("C").kind, slcan::Kind::kClose);
  for (int code = 0; code <= 8; ++code) {
    const slcan::Item it = one(std::string{'S', static_cast<char>('0' + code)});
    EXPECT_EQ(it.kind, slcan::Kind::kBitrate);
    EXPECT_EQ(it.bitrate_code, code);
  }
  slcan::Item it = one("V");
  EXPECT_EQ(it.kind, slcan::Kind::kVersion);
  EXPECT_FALSE(it.has_value);
  it = one("V1013");
  EXPECT_EQ(it.kind, slcan::Kind::kVersion);
  EXPECT_TRUE(it.has_value);
  EXPECT_EQ(it.value, 0x1013u);
  EXPECT_EQ(one("v").kind, slcan::Kind::kVersionDetail);
  it = one("v0001");
  EXPECT_EQ(it.kind, slcan::Kind::kVersionDetail);
  EXPECT_EQ(it.value, 1u);
  EXPECT_EQ(one("N").kind, slcan::Kind::kSerial);
  it = one("NAP01");
  EXPECT_EQ(it.kind, slcan::Kind::kSerial);
  EXPECT_TRUE(it.has_value);
  EXPECT_EQ(it.value, 0x41503031u);
  EXPECT_EQ(one("F").kind, slcan::Kind::kFlags);
  it = one("F8a");
  EXPECT_EQ(it.kind, slcan::Kind::kFlags);
  EXPECT_EQ(it.value, 0x8Au);
  it = one("Z1");
  EXPECT_EQ(it.kind, slcan::Kind::kTimestampMode);
  EXPECT_EQ(it.value, 1u);
  EXPECT_EQ(one("Z0").value, 0u);
  EXPECT_EQ(one("z").kind, slcan::Kind::kAck);
  EXPECT_EQ(one("Z").kind, slcan::Kind::kAckExtended);
  EXPECT_EQ(one("").kind, slcan::Kind::kEmpty);
}

TEST(SlcanCodec, BadArgumentsAreMalformedAndCounted) {
  const char* bad[] = {
      "O1", "C ", "L0", "S9", "S", "S00", "Sx", "V10", "V101G", "N12", "NA-01", "F1", "FGG", "Z2", "Z00", "zz",
      // frames: bad hex, dlc above 8 or not a digit, length against dlc, 11-bit id above 0x7FF
      "t12G0", "t1231A", "t1231ABC", "t12390011223344556677", "t123A", "t123", "t", "t8000", "tFFF0", "T2000000000",
      "T1234567", "T12345678", "r123", "r1231AA", "R1234567", "t1232AABBCCD", "t1230GGGG", "T1234567G0"};
  slcan::LineDecoder d;
  std::uint32_t want = 0;
  for (const char* line : bad) {
    const auto items = feed(d, std::string(line) + "\r");
    ASSERT_EQ(items.size(), 1u) << line;
    EXPECT_EQ(items[0].kind, slcan::Kind::kMalformed) << line;
    EXPECT_EQ(d.counters().malformed, ++want) << line;
  }
  EXPECT_EQ(d.counters().frames, 0u);
  EXPECT_EQ(d.counters().lines, want);
}

TEST(SlcanCodec, EachErrorClassHasItsOwnCounter) {
  slcan::LineDecoder d;
  auto items = feed(d, "X\r");  // unknown letter
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kUnknown);
  EXPECT_EQ(d.counters().unknown, 1u);
  items = feed(d, std::string("t12\x01") + "30\r");  // binary
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kBinary);
  EXPECT_EQ(d.counters().binary, 1u);
  items = feed(d, std::string(slcan::kLineMax + 5, 'A') + "\r");  // overlong
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kOverlong);
  EXPECT_EQ(d.counters().overlong, 1u);
  items = feed(d, "t8000\r");  // malformed (id)
  EXPECT_EQ(d.counters().malformed, 1u);
  EXPECT_EQ(d.counters().lines, 4u);
  EXPECT_EQ(d.counters().frames, 0u);
  // 0x80..0xFF and DEL are binary too; a second bad byte in one line counts once.
  items = feed(d, std::string("t\x80\x7F\xFF") + "\r");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kBinary);
  EXPECT_EQ(d.counters().binary, 2u);
}

TEST(SlcanCodec, ALineOfExactlyLineMaxIsAcceptedOneMoreIsOverlong) {
  // "T" + 8 + "8" + 16 + 4-digit timestamp = kLineMax.
  const std::string longest = "T1FFFFFFF8" + std::string(16, 'E') + "1234";
  ASSERT_EQ(longest.size(), slcan::kLineMax);
  slcan::LineDecoder d;
  auto items = feed(d, longest + "\r");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kFrame);
  EXPECT_EQ(items[0].timestamp_ms, 0x1234);
  items = feed(d, longest + "5\r");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kOverlong);
  EXPECT_EQ(d.counters().overlong, 1u);
  EXPECT_EQ(d.counters().malformed, 0u);  // never parsed
  // An overlong line that would parse as a frame once cut is still never trusted.
  items = feed(d, "t1230" + std::string(slcan::kLineMax, '0') + "\rt1230\r");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kOverlong);
  EXPECT_EQ(items[1].kind, slcan::Kind::kFrame);
  EXPECT_EQ(d.counters().frames, 2u);
}

TEST(SlcanCodec, ALineSplitAcrossFeedsIsOneItem) {
  slcan::LineDecoder d;
  EXPECT_TRUE(feed(d, "t12").empty());
  EXPECT_TRUE(feed(d, "32A").empty());
  const auto items = feed(d, "ABB\r");
  ASSERT_EQ(items.size(), 1u);
  ASSERT_EQ(items[0].kind, slcan::Kind::kFrame);
  EXPECT_EQ(items[0].frame.id, 0x123u);
  EXPECT_EQ(items[0].frame.data[1], 0xBB);
  // The item is only written when one completes.
  slcan::Item untouched;
  untouched.kind = slcan::Kind::kUnknown;
  EXPECT_FALSE(d.feed('t', untouched));
  EXPECT_EQ(untouched.kind, slcan::Kind::kUnknown);
}

TEST(SlcanCodec, LfBetweenLinesIsIgnoredInsideALineItIsBinary) {
  slcan::LineDecoder d;
  auto items = feed(d, "\nt1230\r\nO\r\n\n");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kFrame);
  EXPECT_EQ(items[1].kind, slcan::Kind::kOpen);
  EXPECT_EQ(d.counters().lines, 2u);
  items = feed(d, "t12\n30\r");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kBinary);
}

TEST(SlcanCodec, BelIsAnItemByItselfAndCutsAPartialLine) {
  slcan::LineDecoder d;
  auto items = feed(d, "\a");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kBell);
  EXPECT_EQ(d.counters().bells, 1u);
  EXPECT_EQ(d.counters().lines, 0u);
  items = feed(d, "t12\at1230\r");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kBell);
  EXPECT_EQ(items[1].kind, slcan::Kind::kFrame);
  EXPECT_EQ(d.counters().truncated, 1u);
  EXPECT_EQ(d.counters().bells, 2u);
  items = feed(d, "\r\a\r");  // replies as an adapter sends them: ack, error, ack
  ASSERT_EQ(items.size(), 3u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kEmpty);
  EXPECT_EQ(items[1].kind, slcan::Kind::kBell);
  EXPECT_EQ(items[2].kind, slcan::Kind::kEmpty);
}

TEST(SlcanCodec, AGoodFrameAfterGarbageIsDelivered) {
  std::string garbage;
  for (int i = 0; i < 600; ++i) garbage.push_back(static_cast<char>((i * 37 + 11) & 0xFF));
  slcan::LineDecoder d;
  (void)feed(d, garbage);
  const auto items = feed(d, "\rt7FF81122334455667788\r");
  ASSERT_GE(items.size(), 2u);
  const slcan::Item& last = items.back();
  ASSERT_EQ(last.kind, slcan::Kind::kFrame);
  EXPECT_EQ(last.frame.id, 0x7FFu);
  EXPECT_EQ(last.frame.dlc, 8);
  EXPECT_EQ(last.frame.data[7], 0x88);
  EXPECT_GT(d.counters().binary + d.counters().overlong + d.counters().malformed + d.counters().unknown, 0u);
}

TEST(SlcanCodec, ResetDropsAPartialLineUncounted) {
  slcan::LineDecoder d;
  (void)feed(d, "t12");
  d.reset();
  const auto items = feed(d, "O\r");
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].kind, slcan::Kind::kOpen);
  EXPECT_EQ(d.counters().malformed, 0u);
}
