// Lockstep against the in-process FlightApp: the SIL's tick follows the
// firmware's modulo 2^32, so even a firmware whose last SYNC was the top of the
// tick range is flown without a missed deadline.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/platform.hpp"
#include "arcpilot/sil/lockstep.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"

namespace arcpilot::sil {
namespace {

namespace proto = fw::proto;

TEST(SilLockstep, FollowsAFirmwareWhoseLastSyncWasTheTopOfTheTickRange) {
  std::string err;
  auto sil_bus = hal::host::open_bus("loopback", err);
  ASSERT_TRUE(sil_bus) << err;
  auto fw_bus = sil_bus->open_peer(err);
  ASSERT_TRUE(fw_bus) << err;
  hal::host::MonotonicClock clock;
  hal::host::StderrLog log("fw", hal::LogLevel::kError);
  fw::Controller ctrl(&clock);
  fw::FlightAppConfig cfg;
  cfg.poll_timeout_us = 0;
  cfg.status_period_us = 0;
  fw::FlightApp app(*fw_bus, clock, log, ctrl, cfg);
  const tools::AlignedBlob blob(tools::make_random_blob(31, fw::NumberType::kF32, arch::Algorithm::kArc));
  ASSERT_EQ(app.init(blob.bytes()), fw::BlobError::kOk);

  hal::CanFrame boot_status;
  while (sil_bus->receive(boot_status, 0) == hal::RxStatus::kFrame) {
  }
  // Another bus session ended on tick 2^32 - 1.
  hal::CanFrame sync;
  (void)proto::encode(proto::SyncMsg{0xFFFFFFFFu, 0, proto::kSyncNewEpisode}, sync);
  ASSERT_TRUE(sil_bus->send(sync));
  app.poll();

  Lockstep lockstep(*sil_bus, LockstepOptions{}, [&app] { app.poll(); });
  ASSERT_TRUE(lockstep.wait_for_status(100'000));
  EXPECT_EQ(lockstep.last_status().tick, 0xFFFFFFFFu);
  fw::SensorSet s;
  s.speed_mps = 3.0f;
  s.d0_m = 300.0f;
  s.ranges_m.fill(50.0f);
  for (std::uint32_t t = 0; t < 20; ++t) {
    s.tick = t;
    const fw::Command c = lockstep.exchange(s, t * 1000, t == 0);
    ASSERT_FALSE(lockstep.command_missed()) << "tick " << t;
    EXPECT_EQ(c.mode, fw::FwState::kActive);
  }
  EXPECT_EQ(lockstep.counters().missed_deadlines, 0u);
  EXPECT_EQ(app.decoder().sync().tick, 19u);  // wrapped: 2^32 - 1, then 0 ... 19
}

// A firmware whose heartbeat repeats a tick's Flight and Shield frames: each
// tick is counted once, and the frames of the last tick (read during the next
// one) not at all.
TEST(SilLockstep, CountsEachTicksFlightAndShieldFramesOnce) {
  std::string err;
  auto sil_bus = hal::host::open_bus("loopback", err);
  ASSERT_TRUE(sil_bus) << err;
  auto fw_bus = sil_bus->open_peer(err);
  ASSERT_TRUE(fw_bus) << err;
  const auto answer = [&] {
    hal::CanFrame f;
    while (fw_bus->receive(f, 0) == hal::RxStatus::kFrame) {
      proto::SyncMsg sync;
      if (proto::decode(f, sync) != proto::DecodeStatus::kOk) continue;
      const std::uint16_t t16 = proto::tick16(sync.tick);
      hal::CanFrame out;  // in FlightApp's order: the command first
      (void)proto::encode(proto::CommandMsg{sync.tick, 0.0f, fw::FwState::kActive}, out);
      ASSERT_TRUE(fw_bus->send(out));
      (void)proto::encode(proto::StatusMsg{sync.tick, fw::FwState::kActive, 0, 0}, out);
      ASSERT_TRUE(fw_bus->send(out));
      for (int copy = 0; copy < 2; ++copy) {
        (void)proto::encode(proto::FlightMsg{t16, 1, proto::kPilotEscape, 0, 0}, out);
        ASSERT_TRUE(fw_bus->send(out));
        (void)proto::encode(proto::ShieldMsg{t16, proto::kShieldOverride, 3, 0, 0}, out);
        ASSERT_TRUE(fw_bus->send(out));
      }
    }
  };
  hal::CanFrame st;
  (void)proto::encode(proto::StatusMsg{0, fw::FwState::kStandby, 0, 0}, st);
  ASSERT_TRUE(fw_bus->send(st));
  Lockstep lockstep(*sil_bus, LockstepOptions{}, answer);
  ASSERT_TRUE(lockstep.wait_for_status(100'000));
  fw::SensorSet s;
  s.speed_mps = 3.0f;
  s.d0_m = 300.0f;
  s.ranges_m.fill(50.0f);
  constexpr std::uint32_t kTicks = 12;
  for (std::uint32_t t = 0; t < kTicks; ++t) {
    s.tick = t;
    (void)lockstep.exchange(s, t * 1000, t == 0);
    ASSERT_FALSE(lockstep.command_missed()) << "tick " << t;
  }
  const LockstepCounters& c = lockstep.counters();
  EXPECT_EQ(c.track_reported, kTicks - 1);
  EXPECT_EQ(c.escapes_reported, kTicks - 1);
  EXPECT_EQ(c.overrides_reported, kTicks - 1);
  EXPECT_EQ(c.override_reasons_reported[3], kTicks - 1);
}

}  // namespace
}  // namespace arcpilot::sil
