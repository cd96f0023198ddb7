// The fault-injection bus (fault_bus.hpp): each fault at P = 1 and P = 0, both
// directions, the delay line's tick, its bound, seeding, and the --faults parser.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "arcpilot/fw/protocol.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/sil/fault_bus.hpp"
#include "arcpilot/tools/error.hpp"

namespace arcpilot::sil {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

hal::CanFrame frame(std::uint32_t id, std::uint8_t n) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = 8;
  for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(n * 8 + i);
  return f;
}
hal::CanFrame sync(std::uint8_t n) { return frame(fw::proto::id::kSync, n); }
bool same(const hal::CanFrame& a, const hal::CanFrame& b) {
  return a.id == b.id && a.dlc == b.dlc && std::equal(a.data, a.data + 8, b.data);
}

// The SIL's end (with faults) and the firmware's end of a loopback bus.
struct Wire {
  std::unique_ptr<hal::host::LinuxCanBus> sil, fw;
  std::unique_ptr<FaultBus> bus;
  explicit Wire(const FaultSpec& spec, std::uint64_t seed = 1) {
    std::string err;
    sil = hal::host::open_bus("loopback", err);
    fw = sil->open_peer(err);
    bus = std::make_unique<FaultBus>(*sil, spec, seed);
    bus->arm();
  }
  // Everything that reached the firmware so far.
  std::vector<hal::CanFrame> at_fw() {
    std::vector<hal::CanFrame> out;
    hal::CanFrame f;
    while (fw->receive(f, 0) == hal::RxStatus::kFrame) out.push_back(f);
    return out;
  }
  std::vector<hal::CanFrame> at_sil() {
    std::vector<hal::CanFrame> out;
    hal::CanFrame f;
    while (bus->receive(f, 0) == hal::RxStatus::kFrame) out.push_back(f);
    return out;
  }
};

// Frames 0..n-1 (no SYNC) one way, then the other way.
std::vector<hal::CanFrame> frames(std::uint8_t n, std::uint32_t id = 0x110) {
  std::vector<hal::CanFrame> v;
  for (std::uint8_t i = 0; i < n; ++i) v.push_back(frame(id, i));
  return v;
}

TEST(FaultBus, NoFaultsPassesEveryFrameUntouched) {
  Wire w(parse_fault_spec("none"));
  for (const auto& f : frames(5)) ASSERT_TRUE(w.bus->send(f));
  const auto got = w.at_fw();
  ASSERT_EQ(got.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_TRUE(same(got[i], frames(5)[i]));
  for (const auto& f : frames(3, 0x100)) ASSERT_TRUE(w.fw->send(f));
  EXPECT_EQ(w.at_sil().size(), 3u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).frames, 0u);  // not even looked at
}

TEST(FaultBus, DropAtOneLosesEveryFrameBothWays) {
  Wire w(parse_fault_spec("drop=1"));
  for (const auto& f : frames(6)) ASSERT_TRUE(w.bus->send(f));
  EXPECT_TRUE(w.at_fw().empty());
  for (const auto& f : frames(4, 0x100)) ASSERT_TRUE(w.fw->send(f));
  EXPECT_TRUE(w.at_sil().empty());
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).dropped, 6u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToSil).dropped, 4u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToSil).frames, 4u);
}

TEST(FaultBus, CorruptAtOneFlipsExactlyOnePayloadBit) {
  Wire w(parse_fault_spec("corrupt=1,drop=0"));
  const auto sent = frames(50);
  for (const auto& f : sent) ASSERT_TRUE(w.bus->send(f));
  const auto got = w.at_fw();
  ASSERT_EQ(got.size(), sent.size());
  std::vector<int> bits_hit(64, 0);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].id, sent[i].id);
    EXPECT_EQ(got[i].dlc, sent[i].dlc);
    int flipped = 0;
    for (int b = 0; b < 8; ++b) flipped += std::popcount(static_cast<unsigned>(got[i].data[b] ^ sent[i].data[b]));
    EXPECT_EQ(flipped, 1) << "frame " << i;
  }
  for (const auto& f : frames(5, 0x100)) ASSERT_TRUE(w.fw->send(f));
  const auto back = w.at_sil();
  ASSERT_EQ(back.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_FALSE(same(back[i], frames(5, 0x100)[i]));
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).corrupted, 50u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).dropped, 0u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToSil).corrupted, 5u);
}

TEST(FaultBus, DuplicateAtOneSendsEveryFrameTwice) {
  Wire w(parse_fault_spec("duplicate=1"));
  for (const auto& f : frames(3)) ASSERT_TRUE(w.bus->send(f));
  const auto got = w.at_fw();
  ASSERT_EQ(got.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_TRUE(same(got[i], frames(3)[i / 2])) << i;
  for (const auto& f : frames(2, 0x100)) ASSERT_TRUE(w.fw->send(f));
  EXPECT_EQ(w.at_sil().size(), 4u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).duplicated, 3u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToSil).duplicated, 2u);
}

TEST(FaultBus, ReorderAtOneSwapsEachFrameWithTheNext) {
  Wire w(parse_fault_spec("reorder=1"));
  const auto sent = frames(5);  // A B C D E -> B A D C, E held for the next frame
  for (const auto& f : sent) ASSERT_TRUE(w.bus->send(f));
  const auto got = w.at_fw();
  ASSERT_EQ(got.size(), 4u);
  EXPECT_TRUE(same(got[0], sent[1]));
  EXPECT_TRUE(same(got[1], sent[0]));
  EXPECT_TRUE(same(got[2], sent[3]));
  EXPECT_TRUE(same(got[3], sent[2]));
  EXPECT_EQ(w.bus->in_flight(FaultDir::kToFirmware), 1u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).reordered, 3u);
  for (const auto& f : frames(2, 0x100)) ASSERT_TRUE(w.fw->send(f));
  const auto back = w.at_sil();
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(same(back[0], frames(2, 0x100)[1]));
  EXPECT_TRUE(same(back[1], frames(2, 0x100)[0]));
}

// The tick is the SIL's SYNC: tick n's frames reach the firmware right after
// SYNC(n+D), and the firmware's answers in tick n reach the SIL then too.
TEST(FaultBus, DelayHoldsFramesForThatManySyncs) {
  Wire w(parse_fault_spec("delay=2"));
  for (std::uint8_t n = 0; n < 5; ++n) {
    ASSERT_TRUE(w.bus->send(frame(0x110, n)));
    ASSERT_TRUE(w.bus->send(sync(n)));
    const auto got = w.at_fw();
    if (n < 2) {
      EXPECT_TRUE(got.empty()) << "tick " << int{n};
    } else {
      ASSERT_EQ(got.size(), 2u) << "tick " << int{n};
      EXPECT_TRUE(same(got[0], frame(0x110, static_cast<std::uint8_t>(n - 2))));
      EXPECT_TRUE(same(got[1], sync(static_cast<std::uint8_t>(n - 2))));
    }
    // The firmware's answer in tick n.
    ASSERT_TRUE(w.fw->send(frame(0x100, n)));
    const auto back = w.at_sil();
    if (n < 2) {
      EXPECT_TRUE(back.empty()) << "tick " << int{n};
    } else {
      ASSERT_EQ(back.size(), 1u) << "tick " << int{n};
      EXPECT_TRUE(same(back[0], frame(0x100, static_cast<std::uint8_t>(n - 2))));
    }
  }
  EXPECT_EQ(w.bus->tick(), 5u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).delayed, 10u);
  EXPECT_EQ(w.bus->counters(FaultDir::kToSil).delayed, 5u);
  EXPECT_EQ(w.bus->in_flight(FaultDir::kToFirmware), 4u);  // ticks 3 and 4
}

TEST(FaultBus, DelayLineIsBounded) {
  Wire w(parse_fault_spec("delay=100"));
  const std::size_t n = kFaultQueueFrames + 500;
  for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(w.bus->send(frame(0x110, static_cast<std::uint8_t>(i))));
  EXPECT_EQ(w.bus->in_flight(FaultDir::kToFirmware), kFaultQueueFrames);
  EXPECT_EQ(w.bus->counters(FaultDir::kToFirmware).overflow, 500u);
}

std::vector<hal::CanFrame> through(const FaultSpec& spec, std::uint64_t seed) {
  Wire w(spec, seed);
  std::vector<hal::CanFrame> out;
  for (std::uint8_t n = 0; n < 200; ++n) {
    for (const auto& f : frames(3)) (void)w.bus->send(f);
    (void)w.bus->send(sync(n));
    for (const auto& f : w.at_fw()) out.push_back(f);
  }
  return out;
}

TEST(FaultBus, SeededStreamsAreReproducible) {
  const FaultSpec spec = parse_fault_spec("drop=0.2,corrupt=0.2,duplicate=0.2,reorder=0.2,delay=1");
  const auto a = through(spec, 42), b = through(spec, 42), c = through(spec, 43);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(same(a[i], b[i])) << i;
  bool differ = a.size() != c.size();
  for (std::size_t i = 0; !differ && i < a.size(); ++i) differ = !same(a[i], c[i]);
  EXPECT_TRUE(differ);
  EXPECT_NE(fault_seed(1, 0), fault_seed(1, 1));
  EXPECT_NE(fault_seed(1, 0), fault_seed(2, 0));
}

TEST(FaultBus, LogsEveryFaultAndResetsOnReseed) {
  Wire w(parse_fault_spec("drop=1"));
  std::ostringstream log;
  w.bus->set_log(&log);
  ASSERT_TRUE(w.bus->send(frame(0x110, 0)));
  ASSERT_TRUE(w.bus->send(sync(0)));
  EXPECT_EQ(log.str(), "tick,direction,fault,id,detail\n0,sil_to_fw,drop,0x110,\n0,sil_to_fw,drop,0x11F,\n");
  Wire d(parse_fault_spec("delay=3"));
  ASSERT_TRUE(d.bus->send(frame(0x110, 0)));
  d.bus->reseed(7);
  EXPECT_EQ(d.bus->in_flight(FaultDir::kToFirmware), 0u);
}

TEST(FaultSpec, ParsesAndPrintsCanonically) {
  EXPECT_FALSE(parse_fault_spec("").any());
  EXPECT_FALSE(parse_fault_spec("none").any());
  const FaultSpec s = parse_fault_spec("reorder=0.01,delay=2,drop=.5,duplicate=1,corrupt=0");
  EXPECT_DOUBLE_EQ(s.drop, 0.5);
  EXPECT_DOUBLE_EQ(s.duplicate, 1.0);
  EXPECT_DOUBLE_EQ(s.reorder, 0.01);
  EXPECT_EQ(s.delay, 2u);
  EXPECT_EQ(s.text(), "drop=0.5,delay=2,duplicate=1,reorder=0.01");
  EXPECT_EQ(parse_fault_spec(s.text()), s);
  EXPECT_EQ(parse_fault_spec("drop=0").text(), "none");
  EXPECT_EQ(parse_fault_spec("delay=100").delay, kMaxFaultDelayTicks);
}

TEST(FaultSpec, RefusesBadSpecsSayingWhy) {
  const auto refuses = [](const std::string& text, const std::string& what) {
    EXPECT_THAT([&] { (void)parse_fault_spec(text); },
                ThrowsMessage<tools::Error>(testing::AllOf(testing::StartsWith("--faults: "), HasSubstr(what))))
        << text;
  };
  refuses("jitter=0.1", "unknown key 'jitter' (keys: drop, corrupt, delay, duplicate, reorder)");
  refuses("drop", "'drop' is not KEY=VALUE");
  refuses("drop=0.1,", "empty item");
  refuses(",drop=0.1", "empty item");
  refuses("drop=0.1,drop=0.2", "'drop' given twice");
  refuses("drop=1.5", "drop must be a probability in 0..1");
  refuses("corrupt=-0.1", "corrupt must be a probability in 0..1");
  refuses("duplicate=1e-2", "plain decimal");
  refuses("reorder=", "reorder must be a probability");
  refuses("reorder=0x1", "reorder must be a probability");
  refuses("drop=.", "drop must be a probability");
  refuses("delay=101", "delay must be a whole number of ticks in 0..100, got '101'");
  refuses("delay=-1", "delay must be a whole number of ticks");
  refuses("delay=1.5", "delay must be a whole number of ticks");
  refuses("delay=99999999999", "delay must be a whole number of ticks");
  refuses("DROP=0.1", "unknown key 'DROP'");
}

}  // namespace
}  // namespace arcpilot::sil
