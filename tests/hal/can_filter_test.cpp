// hal::CanBus::set_filter on the loopback and the Unix-socket bus (the SocketCAN
// backend runs the same body on vcan0: tests/vcan/hal_socketcan_filter_test.cpp).
#include "hal/can_filter_contract.hpp"

namespace arcpilot::test {
namespace {

INSTANTIATE_TEST_SUITE_P(Backends, HalCanFilter, ::testing::Values(BusKind::kLoopback, BusKind::kUnix));

TEST(HalCanFilterRule, MatchesMaskedStandardIdsAndOpensAtMaskZero) {
  const hal::CanFilter f{0x100, 0x700};
  hal::CanFrame x;
  x.id = 0x1FF;
  EXPECT_TRUE(f.accepts(x));
  x.id = 0x200;
  EXPECT_FALSE(f.accepts(x));
  x.id = 0x110 | hal::kCanIdExtendedFlag;
  EXPECT_FALSE(f.accepts(x));
  x.id = 0x110 | hal::kCanIdRemoteFlag;
  EXPECT_FALSE(f.accepts(x));
  EXPECT_TRUE(hal::CanFilter{}.accepts(x));
  x.id = 0x110 | hal::kCanIdExtendedFlag;
  EXPECT_TRUE(hal::CanFilter{}.accepts(x));
  EXPECT_TRUE(f.valid());
  EXPECT_TRUE((hal::CanFilter{0x7FF, 0x7FF}.valid()));
  EXPECT_FALSE((hal::CanFilter{0x800, 0x700}.valid()));
  EXPECT_FALSE((hal::CanFilter{0x100, 0x800}.valid()));
}

}  // namespace
}  // namespace arcpilot::test
