// hal::CanBus::set_filter on SocketCAN (vcan0, kernel CAN_RAW_FILTER): the same
// body as the loopback's and the unix bus's (tests/hal/can_filter_contract.hpp).
#include "hal/can_filter_contract.hpp"

namespace arcpilot::test {
INSTANTIATE_TEST_SUITE_P(Backends, HalCanFilter, ::testing::Values(BusKind::kSocketCanVcan0));
}  // namespace arcpilot::test
