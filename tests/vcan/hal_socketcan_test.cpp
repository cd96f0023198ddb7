// The HAL's SocketCAN backend (open_bus("socketcan:vcan0")) on a real vcan0: run
// where vcan0 exists (the host, or the runner's VM).
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "arcpilot/hal/can.hpp"
#include "arcpilot/hal/linux/bus.hpp"

namespace {

using arcpilot::hal::CanFrame;
using arcpilot::hal::RxStatus;
using arcpilot::hal::host::LinuxCanBus;
using arcpilot::hal::host::open_bus;

constexpr std::uint32_t kWaitUs = 2'000'000;   // a frame on a local vcan arrives well within this
constexpr std::uint32_t kSilenceUs = 200'000;  // how long "nothing more arrives" is watched

CanFrame frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t first) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

TEST(HalSocketCan, FilteredPeerReceivesAndAnswersOnVcan0) {
  std::string error;
  std::unique_ptr<LinuxCanBus> sil = open_bus("socketcan:vcan0", error);
  ASSERT_NE(sil, nullptr) << error;
  EXPECT_EQ(sil->spec(), "socketcan:vcan0");
  std::unique_ptr<LinuxCanBus> fw = sil->open_peer(error);
  ASSERT_NE(fw, nullptr) << error;
  ASSERT_TRUE(fw->set_filter(0x123, 0x7FF));

  ASSERT_TRUE(sil->send(frame(0x456, 2, 0x10)));
  const CanFrame sent = frame(0x123, 8, 0xA0);
  ASSERT_TRUE(sil->send(sent));

  CanFrame got;
  ASSERT_EQ(fw->receive(got, kWaitUs), RxStatus::kFrame);
  EXPECT_EQ(got.id, 0x123u) << "the kernel filter let another ID through";
  ASSERT_EQ(got.dlc, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(got.data[i], sent.data[i]) << "byte " << i;
  EXPECT_EQ(fw->receive(got, kSilenceUs), RxStatus::kTimeout) << "unexpected ID 0x" << std::hex << got.id;

  const CanFrame reply = frame(0x124, 3, 0x01);
  ASSERT_TRUE(fw->send(reply));
  ASSERT_EQ(sil->receive(got, kWaitUs), RxStatus::kFrame);
  EXPECT_EQ(got.id, 0x124u);
  ASSERT_EQ(got.dlc, 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(got.data[i], reply.data[i]) << "byte " << i;

  EXPECT_EQ(sil->counters().tx, 2u);
  EXPECT_EQ(sil->counters().rx, 1u);
  EXPECT_EQ(fw->counters().tx, 1u);
  EXPECT_EQ(fw->counters().rx, 1u);
  EXPECT_EQ(fw->counters().errors, 0u);
  EXPECT_EQ(fw->counters().dropped, 0u);
}

TEST(HalSocketCan, MissingInterfaceGivesAReasonNotABus) {
  std::string error;
  EXPECT_EQ(open_bus("socketcan:vcan9", error), nullptr);
  EXPECT_NE(error.find("no interface 'vcan9'"), std::string::npos) << error;
}

}  // namespace
