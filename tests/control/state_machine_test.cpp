#include "arcpilot/fw/state_machine.hpp"

#include <gtest/gtest.h>

namespace fw = arcpilot::fw;
using fw::FwState;

namespace {

fw::StateMachine armed_active() {
  fw::StateMachine sm;
  sm.on_blob(true);
  sm.on_fresh(0);
  return sm;
}

}  // namespace

TEST(ControlStateMachine, StartsInBoot) {
  fw::StateMachine sm;
  EXPECT_EQ(sm.state(), FwState::kBoot);
  EXPECT_STREQ(fw::state_name(sm.state()), "BOOT");
}

TEST(ControlStateMachine, BadBlobStaysInBootWhateverHappens) {
  fw::StateMachine sm;
  sm.on_blob(false);
  EXPECT_EQ(sm.state(), FwState::kBoot);
  EXPECT_EQ(sm.on_fresh(0), FwState::kBoot);
  EXPECT_EQ(sm.on_stale(), FwState::kBoot);
  EXPECT_EQ(sm.on_fresh(fw::kFaultNonFinite), FwState::kBoot);
  sm.rearm();
  EXPECT_EQ(sm.state(), FwState::kBoot);
}

TEST(ControlStateMachine, GoodBlobGoesToStandbyThenActiveOnFirstSet) {
  fw::StateMachine sm;
  sm.on_blob(true);
  EXPECT_EQ(sm.state(), FwState::kStandby);
  EXPECT_TRUE(sm.needs_new_history());
  // Stale ticks before any data do not leave STANDBY.
  for (int i = 0; i < 10; ++i) EXPECT_EQ(sm.on_stale(), FwState::kStandby);
  EXPECT_EQ(sm.on_fresh(0), FwState::kActive);
  EXPECT_FALSE(sm.needs_new_history());
  EXPECT_EQ(sm.stale_ticks(), 0u);
}

TEST(ControlStateMachine, StaleForExactlyKStaleTicks) {
  static_assert(arcpilot::cfg::kStaleTicks == 3, "SPEC §4: stale for 3 ticks");
  auto sm = armed_active();
  EXPECT_EQ(sm.on_stale(), FwState::kActive);
  EXPECT_EQ(sm.on_stale(), FwState::kActive);
  EXPECT_EQ(sm.stale_ticks(), 2u);
  EXPECT_EQ(sm.on_stale(), FwState::kFailsafe);  // the third
  EXPECT_EQ(sm.stale_ticks(), 3u);
  EXPECT_EQ(sm.on_stale(), FwState::kFailsafe);
}

TEST(ControlStateMachine, FreshDataBeforeTheThirdStaleTickKeepsActive) {
  auto sm = armed_active();
  sm.on_stale();
  sm.on_stale();
  EXPECT_EQ(sm.on_fresh(0), FwState::kActive);
  EXPECT_FALSE(sm.needs_new_history());  // no FAILSAFE: the history continues
  // The count restarted: two more stale ticks are still fine.
  EXPECT_EQ(sm.on_stale(), FwState::kActive);
  EXPECT_EQ(sm.on_stale(), FwState::kActive);
  EXPECT_EQ(sm.on_stale(), FwState::kFailsafe);
}

TEST(ControlStateMachine, FailsafeRecoversOnFreshDataWithNewHistory) {
  auto sm = armed_active();
  for (int i = 0; i < 3; ++i) sm.on_stale();
  ASSERT_EQ(sm.state(), FwState::kFailsafe);
  EXPECT_TRUE(sm.needs_new_history());
  EXPECT_EQ(sm.on_fresh(0), FwState::kActive);
  EXPECT_EQ(sm.stale_ticks(), 0u);
}

TEST(ControlStateMachine, EachFailsafeFaultTripsFromActiveAndStandby) {
  for (std::uint16_t f :
       {std::uint16_t{fw::kFaultNonFinite}, std::uint16_t{fw::kFaultStale}, std::uint16_t{fw::kFaultSensorRange}}) {
    auto sm = armed_active();
    EXPECT_EQ(sm.on_fresh(f), FwState::kFailsafe) << f;
    EXPECT_EQ(sm.on_fresh(f), FwState::kFailsafe) << f;  // a fault keeps it there
    EXPECT_EQ(sm.on_fresh(0), FwState::kActive) << f;    // and clean data recovers
    fw::StateMachine standby;
    standby.on_blob(true);
    EXPECT_EQ(standby.on_fresh(f), FwState::kFailsafe) << f;
  }
}

TEST(ControlStateMachine, ReportOnlyFaultsDoNotTrip) {
  auto sm = armed_active();
  EXPECT_EQ(sm.on_fresh(fw::kFaultLimiter), FwState::kActive);
  EXPECT_EQ(sm.on_fresh(fw::kFaultBusDecode), FwState::kActive);
}

TEST(ControlStateMachine, RearmReturnsToStandby) {
  auto sm = armed_active();
  for (int i = 0; i < 3; ++i) sm.on_stale();
  sm.rearm();
  EXPECT_EQ(sm.state(), FwState::kStandby);
  EXPECT_EQ(sm.stale_ticks(), 0u);
  EXPECT_EQ(sm.on_fresh(0), FwState::kActive);
}

TEST(ControlStateMachine, StateNames) {
  EXPECT_STREQ(fw::state_name(FwState::kStandby), "STANDBY");
  EXPECT_STREQ(fw::state_name(FwState::kActive), "ACTIVE");
  EXPECT_STREQ(fw::state_name(FwState::kFailsafe), "FAILSAFE");
  // A state byte off a bus or out of a corrupt log still gets a printable name.
  EXPECT_STREQ(fw::state_name(static_cast<FwState>(4)), "UNKNOWN");
}

TEST(ControlStateMachine, SyncTimeoutActsOnActiveOnly) {
  fw::StateMachine boot;
  EXPECT_EQ(boot.on_sync_timeout(), FwState::kBoot);
  fw::StateMachine standby;
  standby.on_blob(true);
  EXPECT_EQ(standby.on_sync_timeout(), FwState::kStandby);
  auto sm = armed_active();
  EXPECT_EQ(sm.on_sync_timeout(), FwState::kFailsafe);
  EXPECT_EQ(sm.on_sync_timeout(), FwState::kFailsafe);
  EXPECT_EQ(sm.on_fresh(0), FwState::kActive);
}
