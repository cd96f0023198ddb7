// hal::CanFrame <-> struct can_frame, and the bus factory's error messages.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <cerrno>

#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/can_frame_linux.hpp"

namespace hal = arcpilot::hal;
namespace host = arcpilot::hal::host;

TEST(HalFrame, StandardFrameRoundTrips) {
  hal::CanFrame in;
  in.id = 0x7FF;
  in.dlc = 8;
  for (int i = 0; i < 8; ++i) in.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  struct can_frame lf;
  ASSERT_TRUE(host::to_linux(in, lf));
  EXPECT_EQ(lf.can_id, 0x7FFu);
  EXPECT_EQ(lf.len, 8);
  EXPECT_EQ(lf.data[7], 0xA7);
  hal::CanFrame out;
  ASSERT_EQ(host::from_linux(lf, out), host::LinuxFrameKind::kData);
  EXPECT_EQ(out.id, in.id);
  EXPECT_EQ(out.dlc, in.dlc);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(out.data[i], in.data[i]);
}

TEST(HalFrame, ShortFrameCopiesOnlyItsBytes) {
  hal::CanFrame in;
  in.id = 0x123;
  in.dlc = 2;
  in.data[0] = 1;
  in.data[1] = 2;
  in.data[2] = 99;  // beyond the DLC: not sent
  struct can_frame lf;
  ASSERT_TRUE(host::to_linux(in, lf));
  EXPECT_EQ(lf.len, 2);
  EXPECT_EQ(lf.data[2], 0);
}

TEST(HalFrame, ExtendedRemoteAndErrorFramesKeepTheirKind) {
  struct can_frame lf {};
  lf.can_id = 0x1ABCDEF | CAN_EFF_FLAG;
  lf.len = 8;
  hal::CanFrame out;
  ASSERT_EQ(host::from_linux(lf, out), host::LinuxFrameKind::kData);
  EXPECT_EQ(out.id, 0x1ABCDEFu | hal::kCanIdExtendedFlag);
  struct can_frame back;
  ASSERT_TRUE(host::to_linux(out, back));
  EXPECT_EQ(back.can_id, lf.can_id);

  lf.can_id = 0x110 | CAN_RTR_FLAG;
  lf.len = 0;
  ASSERT_EQ(host::from_linux(lf, out), host::LinuxFrameKind::kData);
  EXPECT_EQ(out.id, 0x110u | hal::kCanIdRemoteFlag);

  lf.can_id = CAN_ERR_FLAG | 0x004;  // controller problem
  EXPECT_EQ(host::from_linux(lf, out), host::LinuxFrameKind::kError);
}

TEST(HalFrame, UnsendableFramesRefused) {
  hal::CanFrame in;
  in.id = 0x800;  // more than 11 bits without the extended flag
  in.dlc = 8;
  struct can_frame lf {};
  lf.can_id = 0x55;
  EXPECT_FALSE(host::to_linux(in, lf));
  in.id = 0x100;
  in.dlc = 9;
  EXPECT_FALSE(host::to_linux(in, lf));
  EXPECT_EQ(lf.can_id, 0x55u);  // untouched
}

TEST(HalFrame, OversizeDlcPassedOnForTheDecoderToReject) {
  struct can_frame lf {};
  lf.can_id = 0x110;
  lf.len = 15;
  hal::CanFrame out;
  ASSERT_EQ(host::from_linux(lf, out), host::LinuxFrameKind::kData);
  EXPECT_EQ(out.dlc, 15);
}

TEST(HalBusFactory, UnknownSpecExplainsTheChoices) {
  std::string error;
  EXPECT_EQ(host::open_bus("can0", error), nullptr);
  EXPECT_NE(error.find("expected socketcan:IFACE, unix:PATH, slcan:PATH or loopback"), std::string::npos) << error;
  EXPECT_EQ(host::open_bus("unix:", error), nullptr);
  EXPECT_NE(error.find("socket path"), std::string::npos) << error;
  EXPECT_EQ(host::open_bus("socketcan:", error), nullptr);
  EXPECT_NE(error.find("bad interface name"), std::string::npos) << error;
}

// Without AF_CAN in the kernel (this project's development machines) the error
// says so; with it but without the interface, it gives the commands that create vcan0.
TEST(HalSocketCan, MissingSupportOrInterfaceIsExplained) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const bool have_af_can = probe >= 0;
  if (probe >= 0) ::close(probe);
  std::string error;
  auto bus = host::open_bus("socketcan:arcnosuch0", error);
  ASSERT_EQ(bus, nullptr);
  if (have_af_can) {
    EXPECT_NE(error.find("no interface 'arcnosuch0'"), std::string::npos) << error;
    EXPECT_NE(error.find("sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0"),
              std::string::npos)
        << error;
  } else {
    EXPECT_NE(error.find("this kernel has no CAN support"), std::string::npos) << error;
    EXPECT_NE(error.find("unix:"), std::string::npos) << error;
  }
}
