// The in-process bus.
#include <gtest/gtest.h>

#include "arcpilot/hal/linux/bus.hpp"

namespace hal = arcpilot::hal;
namespace host = arcpilot::hal::host;

namespace {
hal::CanFrame frame(std::uint32_t id, std::uint8_t b0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = 8;
  f.data[0] = b0;
  return f;
}
}  // namespace

TEST(HalLoopback, EveryOtherEndpointReceivesInOrderNoEcho) {
  std::string error;
  auto a = host::open_bus("loopback", error);
  ASSERT_NE(a, nullptr) << error;
  auto b = a->open_peer(error);
  auto c = a->open_peer(error);
  ASSERT_NE(b, nullptr);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(a->spec(), "loopback");
  for (std::uint8_t i = 0; i < 5; ++i) ASSERT_TRUE(a->send(frame(0x100, i)));
  ASSERT_TRUE(b->send(frame(0x200, 42)));
  hal::CanFrame f;
  for (auto* ep : {b.get(), c.get()}) {
    for (std::uint8_t i = 0; i < 5; ++i) {
      ASSERT_EQ(ep->receive(f, 0), hal::RxStatus::kFrame);
      EXPECT_EQ(f.id, 0x100u);
      EXPECT_EQ(f.data[0], i);
    }
  }
  ASSERT_EQ(a->receive(f, 1000), hal::RxStatus::kFrame);
  EXPECT_EQ(f.id, 0x200u);
  ASSERT_EQ(c->receive(f, 0), hal::RxStatus::kFrame);
  EXPECT_EQ(f.data[0], 42);
  EXPECT_EQ(b->receive(f, 0), hal::RxStatus::kTimeout);  // no echo of its own frame
  EXPECT_EQ(a->receive(f, 0), hal::RxStatus::kTimeout);
  EXPECT_EQ(a->counters().tx, 5u);
  EXPECT_EQ(a->counters().rx, 1u);
  EXPECT_EQ(c->counters().rx, 6u);
}

TEST(HalLoopback, SeparateBusesDoNotMix) {
  std::string error;
  auto a = host::open_bus("loopback", error);
  auto other = host::open_bus("loopback", error);
  ASSERT_TRUE(a->send(frame(0x100, 1)));
  hal::CanFrame f;
  EXPECT_EQ(other->receive(f, 0), hal::RxStatus::kTimeout);
}

TEST(HalLoopback, FilterAndOverflowCounted) {
  std::string error;
  auto a = host::open_bus("loopback", error);
  auto b = a->open_peer(error);
  ASSERT_TRUE(b->set_filter(0x100, 0x700));
  ASSERT_TRUE(a->send(frame(0x300, 0)));  // filtered away at b
  for (int i = 0; i < 5000; ++i) ASSERT_TRUE(a->send(frame(0x101, 0)));
  EXPECT_EQ(b->counters().dropped, 5000u - 4096u);
  hal::CanFrame f;
  int got = 0;
  while (b->receive(f, 0) == hal::RxStatus::kFrame) {
    EXPECT_EQ(f.id, 0x101u);
    ++got;
  }
  EXPECT_EQ(got, 4096);
  hal::CanFrame bad = frame(0x100, 0);
  bad.dlc = 9;
  EXPECT_FALSE(a->send(bad));
  EXPECT_EQ(a->counters().dropped, 1u);
}

TEST(HalLoopback, EndpointLeavingDoesNotDisturbOthers) {
  std::string error;
  auto a = host::open_bus("loopback", error);
  auto b = a->open_peer(error);
  {
    auto c = a->open_peer(error);
    ASSERT_TRUE(a->send(frame(0x100, 1)));
  }
  ASSERT_TRUE(a->send(frame(0x100, 2)));
  hal::CanFrame f;
  ASSERT_EQ(b->receive(f, 0), hal::RxStatus::kFrame);
  ASSERT_EQ(b->receive(f, 0), hal::RxStatus::kFrame);
  EXPECT_EQ(f.data[0], 2);
}
