// The SLCAN adapter side (hal/slcan device.hpp): every command's reply in both
// channel states, frames delivered or refused, bad lines answered BEL and
// counted, the reply buffer limit, slcand's and python-can's start sequences.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "arcpilot/hal/slcan/device.hpp"

namespace hal = arcpilot::hal;
namespace slcan = arcpilot::hal::slcan;

namespace {

struct Result {
  std::string reply;
  std::vector<hal::CanFrame> frames;
};

Result feed(slcan::Device& dev, const std::string& text) {
  Result r;
  for (const char c : text) {
    char buf[slcan::kReplyMax];
    hal::CanFrame f;
    bool ready = true;
    const std::size_t n = dev.feed(static_cast<std::uint8_t>(c), buf, sizeof buf, f, ready);
    EXPECT_LE(n, slcan::kReplyMax);
    r.reply.append(buf, n);
    if (ready) r.frames.push_back(f);
  }
  return r;
}

std::string reply(slcan::Device& dev, const std::string& text) { return feed(dev, text).reply; }

}  // namespace

TEST(SlcanDevice, OpenAtBootDeliversFramesAtOnce) {
  slcan::Device dev(true);
  EXPECT_TRUE(dev.open());
  const Result r = feed(dev, "t1232ABCD\r");
  EXPECT_EQ(r.reply, "z\r");
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].id, 0x123u);
  EXPECT_EQ(r.frames[0].dlc, 2);
  EXPECT_EQ(r.frames[0].data[0], 0xAB);
  EXPECT_EQ(dev.counters().frames, 1u);
}

TEST(SlcanDevice, ClosedAtBootRefusesFramesUntilOpened) {
  slcan::Device dev(false);
  EXPECT_FALSE(dev.open());
  Result r = feed(dev, "t1230\r");
  EXPECT_EQ(r.reply, "\a");
  EXPECT_TRUE(r.frames.empty());
  EXPECT_EQ(dev.counters().dropped_closed, 1u);
  EXPECT_EQ(reply(dev, "O\r"), "\r");
  EXPECT_TRUE(dev.open());
  r = feed(dev, "T1234ABCD1FF\r");
  EXPECT_EQ(r.reply, "Z\r");
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.frames[0].id, 0x1234ABCDu | hal::kCanIdExtendedFlag);
  EXPECT_EQ(r.frames[0].data[0], 0xFF);
}

TEST(SlcanDevice, RemoteFramesAreAckedByIdWidth) {
  slcan::Device dev(true);
  Result r = feed(dev, "r1238\rR000000013\r");
  EXPECT_EQ(r.reply, "z\rZ\r");
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.frames[0].id, 0x123u | hal::kCanIdRemoteFlag);
  EXPECT_EQ(r.frames[0].dlc, 8);
  EXPECT_EQ(r.frames[1].id, 1u | hal::kCanIdRemoteFlag | hal::kCanIdExtendedFlag);
}

TEST(SlcanDevice, SlcandStartSequenceWorksFromEitherState) {
  for (const bool boot_open : {false, true}) {
    slcan::Device dev(boot_open);
    EXPECT_EQ(reply(dev, "\r\r\r"), "");  // the flush: no reply
    EXPECT_EQ(reply(dev, "C\r"), "\r");
    EXPECT_FALSE(dev.open());
    EXPECT_EQ(reply(dev, "S6\r"), "\r");
    EXPECT_EQ(dev.bitrate_code(), 6);
    EXPECT_EQ(reply(dev, "O\r"), "\r");
    EXPECT_TRUE(dev.open());
    EXPECT_EQ(feed(dev, "t7FF0\r").frames.size(), 1u);
    EXPECT_EQ(dev.counters().bells, 0u);
  }
}

TEST(SlcanDevice, OpenWhenOpenAndBitrateWhenOpenAreRefused) {
  slcan::Device dev(true);
  EXPECT_EQ(reply(dev, "O\r"), "\a");
  EXPECT_EQ(reply(dev, "L\r"), "\a");
  EXPECT_EQ(reply(dev, "S4\r"), "\a");
  EXPECT_EQ(dev.bitrate_code(), slcan::kDefaultBitrateCode);
  EXPECT_EQ(reply(dev, "Z1\r"), "\a");
  EXPECT_FALSE(dev.timestamps());
  EXPECT_EQ(dev.counters().refused, 4u);
  EXPECT_EQ(dev.counters().bells, 4u);
  EXPECT_TRUE(dev.open());
}

TEST(SlcanDevice, EveryBitrateCodeWhileClosed) {
  slcan::Device dev(false);
  for (int code = 0; code <= slcan::kBitrateCodeMax; ++code) {
    EXPECT_EQ(reply(dev, std::string{'S', static_cast<char>('0' + code), '\r'}), "\r");
    EXPECT_EQ(dev.bitrate_code(), code);
  }
  EXPECT_EQ(reply(dev, "S9\r"), "\a");  // malformed: a bad code
  EXPECT_EQ(dev.bitrate_code(), slcan::kBitrateCodeMax);
  EXPECT_EQ(dev.counters().bad_lines, 1u);
}

TEST(SlcanDevice, CloseAlwaysAnswersCr) {
  slcan::Device dev(false);
  EXPECT_EQ(reply(dev, "C\r"), "\r");
  EXPECT_EQ(reply(dev, "O\rC\rC\r"), "\r\r\r");
  EXPECT_FALSE(dev.open());
}

TEST(SlcanDevice, InformationQueries) {
  for (const bool boot_open : {false, true}) {
    slcan::Device dev(boot_open);
    EXPECT_EQ(reply(dev, "V\r"), "V1013\r");
    EXPECT_EQ(reply(dev, "v\r"), "v0001\r");
    EXPECT_EQ(reply(dev, "N\r"), "NAP01\r");
    EXPECT_EQ(dev.counters().commands, 3u);
  }
}

TEST(SlcanDevice, StatusFlagsAreReportedOnceWhileOpen) {
  slcan::Device dev(false);
  EXPECT_EQ(reply(dev, "F\r"), "\a");  // closed
  EXPECT_EQ(reply(dev, "O\rF\r"), "\rF00\r");
  dev.raise_flags(slcan::kFlagDataOverrun);
  dev.raise_flags(slcan::kFlagBusError);
  EXPECT_EQ(reply(dev, "F\r"), "F88\r");
  EXPECT_EQ(reply(dev, "F\r"), "F00\r");  // cleared by the read
}

TEST(SlcanDevice, TimestampModeWhileClosed) {
  slcan::Device dev(false);
  EXPECT_EQ(reply(dev, "Z1\r"), "\r");
  EXPECT_TRUE(dev.timestamps());
  EXPECT_EQ(reply(dev, "Z0\r"), "\r");
  EXPECT_FALSE(dev.timestamps());
}

TEST(SlcanDevice, ListenOnlyRefusesFramesFromTheHost) {
  slcan::Device dev(false);
  EXPECT_EQ(reply(dev, "L\r"), "\r");
  EXPECT_TRUE(dev.open());
  EXPECT_TRUE(dev.listen_only());
  const Result r = feed(dev, "t1230\r");
  EXPECT_EQ(r.reply, "\a");
  EXPECT_TRUE(r.frames.empty());
  EXPECT_EQ(dev.counters().dropped_closed, 1u);
  EXPECT_EQ(reply(dev, "C\rO\r"), "\r\r");
  EXPECT_FALSE(dev.listen_only());
}

TEST(SlcanDevice, BadLinesAreAnsweredBelAndCountedByClass) {
  slcan::Device dev(true);
  const std::string lines[] = {
      std::string(slcan::kLineMax + 1, 't'),  // overlong
      std::string("t12\x02") + "0",           // binary
      "t12G0",                                // bad hex
      "t1239",                                // dlc above 8
      "t1232AA",                              // data length against dlc
      "t8000",                                // 11-bit id above 0x7FF
      "Q",                                    // unknown
      "z",                                    // a reply sent to the device
      "V1013",                                // likewise
      "F00",                                  // likewise
  };
  for (const std::string& line : lines) {
    const Result r = feed(dev, line + "\r");
    EXPECT_EQ(r.reply, "\a") << line;
    EXPECT_TRUE(r.frames.empty()) << line;
  }
  EXPECT_EQ(dev.counters().bad_lines, 10u);
  EXPECT_EQ(dev.counters().bells, 10u);
  EXPECT_EQ(dev.counters().frames, 0u);
  EXPECT_EQ(dev.decoder_counters().overlong, 1u);
  EXPECT_EQ(dev.decoder_counters().binary, 1u);
  EXPECT_EQ(dev.decoder_counters().malformed, 4u);
  EXPECT_EQ(dev.decoder_counters().unknown, 1u);
  // And the channel still works.
  EXPECT_EQ(feed(dev, "t1230\r").frames.size(), 1u);
}

TEST(SlcanDevice, BelFromTheHostIsNotAnswered) {
  slcan::Device dev(true);
  EXPECT_EQ(reply(dev, "\a\a"), "");
  EXPECT_EQ(dev.decoder_counters().bells, 2u);
}

TEST(SlcanDevice, GarbageThenAGoodFrameIsDelivered) {
  slcan::Device dev(true);
  std::string garbage;
  for (int i = 0; i < 1000; ++i) garbage.push_back(static_cast<char>((i * 91 + 7) & 0xFF));
  (void)feed(dev, garbage);
  const Result r = feed(dev, "\rT1FFFFFFF80102030405060708\r");
  ASSERT_FALSE(r.frames.empty());
  EXPECT_EQ(r.frames.back().id, 0x1FFFFFFFu | hal::kCanIdExtendedFlag);
  EXPECT_EQ(r.frames.back().data[7], 8);
  EXPECT_EQ(r.reply.substr(r.reply.size() - 2), "Z\r");
}

TEST(SlcanDevice, AReplyThatDoesNotFitIsCountedNotWritten) {
  slcan::Device dev(true);
  char buf[slcan::kReplyMax] = {'x'};
  hal::CanFrame f;
  bool ready = false;
  std::size_t n = 0;
  for (const char c : std::string("V\r")) n = dev.feed(static_cast<std::uint8_t>(c), buf, 3, f, ready);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(buf[0], 'x');
  EXPECT_EQ(dev.counters().reply_overflow, 1u);
  dev.raise_flags(slcan::kFlagRxFifoFull);
  for (const char c : std::string("F\r")) n = dev.feed(static_cast<std::uint8_t>(c), buf, 2, f, ready);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(dev.flags(), slcan::kFlagRxFifoFull);  // not cleared: never reported
  // The frame is still delivered when its ack does not fit.
  for (const char c : std::string("t1230\r")) n = dev.feed(static_cast<std::uint8_t>(c), buf, 0, f, ready);
  EXPECT_TRUE(ready);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(dev.counters().reply_overflow, 3u);
}

TEST(SlcanDevice, PythonCanStartSequence) {
  // python-can's slcan interface: close, bitrate, open, each with its CR.
  slcan::Device dev(true);
  EXPECT_EQ(reply(dev, "C\rS8\rO\r"), "\r\r\r");
  EXPECT_EQ(dev.bitrate_code(), 8);
  EXPECT_TRUE(dev.open());
}
