// FlightApp in process over the loopback bus, with a hand-driven clock.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/rng.hpp"
#include "frames.hpp"

namespace fw = arcpilot::fw;
namespace proto = arcpilot::fw::proto;
namespace hal = arcpilot::hal;
namespace host = arcpilot::hal::host;

namespace {

class FakeClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now; }
  std::uint64_t now = 1000;
};

class NullLog final : public hal::Log {
 public:
  void write(hal::LogLevel, const char* line) override { lines.emplace_back(line); }
  std::vector<std::string> lines;
};

struct Rig {
  explicit Rig(std::uint64_t seed, std::uint32_t status_period_us = 100000) {
    std::string error;
    fw_bus = host::open_bus("loopback", error);
    sil = fw_bus->open_peer(error);
    blob = arcpilot::tools::make_random_blob(seed, fw::NumberType::kF32, arcpilot::arch::Algorithm::kArc);
    fw::FlightAppConfig cfg;
    cfg.status_period_us = status_period_us;
    app = std::make_unique<fw::FlightApp>(*fw_bus, clock, log, controller, cfg);
  }
  std::vector<hal::CanFrame> drain() {
    std::vector<hal::CanFrame> out;
    hal::CanFrame f;
    while (sil->receive(f, 0) == hal::RxStatus::kFrame) out.push_back(f);
    return out;
  }
  void tick(std::uint32_t t, std::uint8_t flags, bool with_data = true) {
    if (with_data) {
      for (const auto& f : arcpilot::test::sensor_frames(arcpilot::test::make_set(t))) ASSERT_TRUE(sil->send(f));
    }
    ASSERT_TRUE(sil->send(arcpilot::test::sync_frame(t, flags)));
    app->poll();
  }

  std::unique_ptr<host::LinuxCanBus> fw_bus, sil;
  FakeClock clock;
  NullLog log;
  fw::Controller controller{&clock};
  std::vector<std::uint8_t> blob;
  std::unique_ptr<fw::FlightApp> app;
};

std::vector<std::uint32_t> ids(const std::vector<hal::CanFrame>& frames) {
  std::vector<std::uint32_t> out;
  for (const auto& f : frames) out.push_back(f.id);
  return out;
}

}  // namespace

TEST(ProtocolFlightApp, InitSendsStatusAndEachSyncIsAnswered) {
  Rig rig(3);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  EXPECT_EQ(ids(rig.drain()),
            (std::vector<std::uint32_t>{proto::id::kStatus, proto::id::kHealth, proto::id::kFlight, proto::id::kDiag}));
  rig.tick(1, proto::kSyncNewEpisode);
  const auto out = rig.drain();
  ASSERT_EQ(ids(out), (std::vector<std::uint32_t>{proto::id::kCommand, proto::id::kStatus, proto::id::kHealth,
                                                  proto::id::kFlight}));
  proto::CommandMsg cmd;
  ASSERT_EQ(proto::decode(out[0], cmd), proto::DecodeStatus::kOk);
  EXPECT_EQ(cmd.tick, 1u);
  EXPECT_EQ(cmd.mode, fw::FwState::kActive);
  EXPECT_EQ(rig.app->counters().syncs, 1u);
  EXPECT_EQ(rig.app->counters().episodes, 1u);
}

// The Flight frame after each command: APPROACH and the policy, then from the
// capture TRACK, the orbit tracker or its escape rule, and the counts since the arm.
TEST(ProtocolFlightApp, FlightFrameReportsTheModeAndWhoFlew) {
  Rig rig(3);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  (void)rig.drain();
  const auto flight_of = [](const std::vector<hal::CanFrame>& out) {
    proto::FlightMsg m;
    for (const auto& f : out) {
      if (proto::decode(f, m) == proto::DecodeStatus::kOk) return m;
    }
    ADD_FAILURE() << "no Flight frame";
    return m;
  };
  const auto fly = [&](std::uint32_t t, float d0, float range) {
    fw::SensorSet s = arcpilot::test::make_set(t);
    s.d0_m = d0;
    s.ranges_m.fill(range);
    for (const auto& f : arcpilot::test::sensor_frames(s)) EXPECT_TRUE(rig.sil->send(f));
    EXPECT_TRUE(rig.sil->send(arcpilot::test::sync_frame(t, t == 1 ? proto::kSyncNewEpisode : 0)));
    rig.app->poll();
    return flight_of(rig.drain());
  };
  proto::FlightMsg m = fly(1, 300.0f, 50.0f);
  EXPECT_EQ(m.tick16, 1u);
  EXPECT_EQ(m.mode, 0u);
  EXPECT_EQ(m.pilot, proto::kPilotPolicy);
  EXPECT_EQ(m.track_ticks, 0u);
  m = fly(2, 19.0f, 50.0f);  // captured, open ground: the orbit law flies
  EXPECT_EQ(m.mode, 1u);
  EXPECT_EQ(m.pilot, proto::kPilotOrbit);
  EXPECT_EQ(m.track_ticks, 1u);
  EXPECT_EQ(m.escapes, 0u);
  m = fly(3, 19.0f, 6.0f);  // walled in: no orbit is clear
  EXPECT_EQ(m.pilot, proto::kPilotEscape);
  EXPECT_EQ(m.track_ticks, 2u);
  EXPECT_EQ(m.escapes, 1u);
  EXPECT_EQ(rig.controller.status().escapes, 1u);
}

// With the shield on, a Shield frame follows the Flight frame: pass, then an
// override and why, the count since the arm and the hold; off, none is sent.
TEST(ProtocolFlightApp, ShieldFrameReportsTheVerdictAndWhy) {
  Rig rig(3);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  const auto fly = [&](std::uint32_t t, float range) {
    fw::SensorSet s = arcpilot::test::make_set(t);
    s.d0_m = 300.0f;
    s.ranges_m.fill(range);
    for (const auto& f : arcpilot::test::sensor_frames(s)) EXPECT_TRUE(rig.sil->send(f));
    EXPECT_TRUE(rig.sil->send(arcpilot::test::sync_frame(t, t == 1 ? proto::kSyncNewEpisode : 0)));
    rig.app->poll();
    return rig.drain();
  };
  (void)rig.drain();
  EXPECT_EQ(ids(fly(1, 50.0f)), (std::vector<std::uint32_t>{proto::id::kCommand, proto::id::kStatus, proto::id::kHealth,
                                                            proto::id::kFlight}));
  rig.controller.set_shield(true);
  const auto shield_of = [](const std::vector<hal::CanFrame>& out) {
    proto::ShieldMsg m;
    for (const auto& f : out) {
      if (proto::decode(f, m) == proto::DecodeStatus::kOk) return m;
    }
    ADD_FAILURE() << "no Shield frame";
    return m;
  };
  proto::ShieldMsg m = shield_of(fly(2, 50.0f));
  EXPECT_EQ(m.tick16, 2u);
  EXPECT_EQ(m.state, proto::kShieldPass);
  EXPECT_EQ(m.reason, 0u);
  EXPECT_EQ(m.overrides, 0u);
  m = shield_of(fly(3, 12.0f));  // walls 12 m round: the tick's chord is clear, no escape orbit is
  EXPECT_EQ(m.state, proto::kShieldOverride);
  EXPECT_EQ(m.reason, static_cast<std::uint8_t>(fw::ShieldReason::kNoEscape));
  EXPECT_EQ(m.overrides, 1u);
  EXPECT_EQ(m.hold, rig.controller.params().shield_hold_steps);
  m = shield_of(fly(10, 50.0f));  // open again, after a gap: admitted, but the hold flies on
  EXPECT_EQ(m.state, proto::kShieldOverride);
  EXPECT_EQ(m.reason, static_cast<std::uint8_t>(fw::ShieldReason::kHold));
  EXPECT_EQ(m.overrides, 2u);
  EXPECT_EQ(m.hold, rig.controller.params().shield_hold_steps - 1u);
}

TEST(ProtocolFlightApp, HeartbeatFollowsTheClock) {
  Rig rig(3, 50000);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  rig.drain();
  rig.app->poll();
  EXPECT_TRUE(rig.drain().empty());  // not due yet
  rig.clock.now += 49999;
  rig.app->poll();
  EXPECT_TRUE(rig.drain().empty());
  rig.clock.now += 1;
  rig.app->poll();
  EXPECT_EQ(ids(rig.drain()),
            (std::vector<std::uint32_t>{proto::id::kStatus, proto::id::kHealth, proto::id::kFlight, proto::id::kDiag}));
  EXPECT_EQ(rig.app->counters().heartbeats, 1u);
}

TEST(ProtocolFlightApp, StaleThenNewEpisodeRearms) {
  Rig rig(4);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  rig.tick(1, proto::kSyncNewEpisode);
  for (std::uint32_t t = 2; t <= 4; ++t) rig.tick(t, 0, false);
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kFailsafe);
  rig.tick(5, proto::kSyncNewEpisode, false);  // a new episode re-arms, even before data
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kStandby);
  rig.tick(6, 0);
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kActive);
  EXPECT_EQ(rig.app->counters().episodes, 2u);
}

TEST(ProtocolFlightApp, RejectedFrameRaisesTheReportOnlyFault) {
  Rig rig(5);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  rig.drain();
  hal::CanFrame bad;
  bad.id = 0x7AB;  // outside the protocol's acceptance filter, which init() set: never seen
  bad.dlc = 8;
  ASSERT_TRUE(rig.sil->send(bad));
  bad.id = 0x1AB;  // inside it, but no message: rejected
  ASSERT_TRUE(rig.sil->send(bad));
  rig.tick(1, proto::kSyncNewEpisode);
  const auto out = rig.drain();
  ASSERT_EQ(out.size(), 4u);
  proto::StatusMsg st;
  ASSERT_EQ(proto::decode(out[1], st), proto::DecodeStatus::kOk);
  EXPECT_NE(st.faults & fw::kFaultBusDecode, 0);
  EXPECT_EQ(st.state, fw::FwState::kActive);
  EXPECT_EQ(rig.app->decoder().counters().unknown_id, 1u);
  EXPECT_EQ(rig.app->decoder().counters().frames, 7u);  // 0x1AB, five sensor frames, SYNC
}

TEST(ProtocolFlightApp, EmptyFlashStaysInBootAndAnswers) {
  Rig rig(6);
  EXPECT_NE(rig.app->init({}), fw::BlobError::kOk);
  ASSERT_FALSE(rig.log.lines.empty());
  EXPECT_EQ(rig.log.lines[0].rfind("refusing to arm: weight blob rejected (", 0), 0u) << rig.log.lines[0];
  rig.drain();
  rig.tick(1, proto::kSyncNewEpisode);
  const auto out = rig.drain();
  ASSERT_EQ(out.size(), 4u);
  proto::CommandMsg cmd;
  ASSERT_EQ(proto::decode(out[0], cmd), proto::DecodeStatus::kOk);
  EXPECT_EQ(cmd.mode, fw::FwState::kBoot);
  EXPECT_EQ(cmd.a_lat_mps2, 0.0f);
}

namespace {

std::optional<proto::CommandMsg> command_of(const std::vector<hal::CanFrame>& frames) {
  for (const auto& f : frames) {
    proto::CommandMsg cmd;
    if (proto::decode(f, cmd) == proto::DecodeStatus::kOk) return cmd;
  }
  return std::nullopt;
}

}  // namespace

TEST(ProtocolFlightApp, WatchdogTurnsActiveToLoiterAndTheNextSetFliesAgain) {
  Rig rig(7, 100000);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  rig.tick(1, proto::kSyncNewEpisode);
  ASSERT_EQ(rig.controller.status().state, fw::FwState::kActive);
  rig.drain();
  rig.clock.now += arcpilot::cfg::kSyncTimeoutUs - 1;
  rig.app->poll();
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kActive);
  EXPECT_EQ(rig.app->counters().watchdog_trips, 0u);
  rig.drain();
  rig.clock.now += 1;
  rig.app->poll();
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kFailsafe);
  EXPECT_EQ(rig.app->counters().watchdog_trips, 1u);
  const auto trip = rig.drain();
  const auto loiter = command_of(trip);
  ASSERT_TRUE(loiter.has_value());
  EXPECT_EQ(loiter->mode, fw::FwState::kFailsafe);
  EXPECT_EQ(loiter->tick, 1u);
  EXPECT_GT(loiter->a_lat_mps2, 0.0f);  // the left-turn loiter, ramped by the jerk limit
  proto::StatusMsg st;
  ASSERT_EQ(proto::decode(trip.at(1), st), proto::DecodeStatus::kOk);
  EXPECT_NE(st.faults & fw::kFaultSyncTimeout, 0);
  // Each heartbeat repeats the loiter while the bus stays silent; one trip only.
  rig.clock.now += 100000;
  rig.app->poll();
  const auto beat = rig.drain();
  ASSERT_EQ(ids(beat), (std::vector<std::uint32_t>{proto::id::kCommand, proto::id::kStatus, proto::id::kHealth,
                                                   proto::id::kFlight, proto::id::kDiag}));
  EXPECT_EQ(command_of(beat)->a_lat_mps2, loiter->a_lat_mps2);
  EXPECT_EQ(rig.app->counters().watchdog_trips, 1u);
  // Fresh data returns: ACTIVE, and the heartbeat carries no command any more.
  rig.tick(2, 0);
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kActive);
  rig.drain();
  rig.clock.now += 100000;
  rig.app->poll();
  EXPECT_FALSE(command_of(rig.drain()).has_value());
}

TEST(ProtocolFlightApp, WatchdogLeavesStandbyAloneAndCanBeTurnedOff) {
  Rig rig(7);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  rig.clock.now += 10 * arcpilot::cfg::kSyncTimeoutUs;
  rig.app->poll();
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kStandby);
  EXPECT_EQ(rig.app->counters().watchdog_trips, 0u);

  Rig off(8);
  fw::FlightAppConfig cfg;
  cfg.sync_timeout_us = 0;
  off.app = std::make_unique<fw::FlightApp>(*off.fw_bus, off.clock, off.log, off.controller, cfg);
  ASSERT_EQ(off.app->init(off.blob), fw::BlobError::kOk);
  off.tick(1, proto::kSyncNewEpisode);
  off.clock.now += 10 * arcpilot::cfg::kSyncTimeoutUs;
  off.app->poll();
  EXPECT_EQ(off.controller.status().state, fw::FwState::kActive);
}

TEST(ProtocolFlightApp, GarbageSyncAtBootDoesNotLockTheFirmwareOut) {
  Rig rig(9);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  ASSERT_TRUE(rig.sil->send(arcpilot::test::sync_frame(0xFFFFFFFFu)));  // before any good SYNC: the anchor
  rig.app->poll();
  rig.drain();
  std::vector<bool> answered;
  for (std::uint32_t t = 100; t < 106; ++t) {
    rig.tick(t, t == 100 ? proto::kSyncNewEpisode : 0);
    const auto cmd = command_of(rig.drain());
    answered.push_back(cmd.has_value() && cmd->tick == t);
  }
  // The new-episode SYNC re-anchors at once; every tick is answered.
  EXPECT_EQ(answered, std::vector<bool>(6, true));
  EXPECT_EQ(rig.controller.status().state, fw::FwState::kActive);
}

// 10^5 valid frames of random protocol IDs and fields, then a SIL: the
// firmware flies fresh sets again within cfg::kResyncSyncs ticks, and never
// sends a non-finite or out-of-range command in between.
TEST(ProtocolFlightApp, HundredThousandRandomProtocolFramesThenGoodTraffic) {
  Rig rig(10, 0);
  ASSERT_EQ(rig.app->init(rig.blob), fw::BlobError::kOk);
  for (std::uint32_t t = 1; t <= 5; ++t) rig.tick(t, t == 1 ? proto::kSyncNewEpisode : 0);
  arcpilot::tools::Rng rng(4242);
  for (int k = 0; k < 100000; ++k) {
    const auto& m = proto::kMessages[static_cast<std::size_t>(rng.uniform_int(0, proto::kMessageCount - 1))];
    hal::CanFrame f;
    f.id = m.id;
    f.dlc = m.dlc;
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng.uniform_int(0, 255));
    ASSERT_TRUE(rig.sil->send(f));
    if (k % 16 == 15) {
      rig.app->poll();
      for (const auto& out : rig.drain()) {
        proto::CommandMsg cmd;
        if (proto::decode(out, cmd) != proto::DecodeStatus::kOk) continue;
        ASSERT_TRUE(std::isfinite(cmd.a_lat_mps2));
        ASSERT_LE(std::fabs(cmd.a_lat_mps2), rig.controller.params().lat_acc_limit_mps2);
      }
    }
  }
  rig.app->poll();
  rig.drain();
  const std::uint32_t g = 6;  // the SIL goes on with its own ticks
  for (std::uint32_t k = 0; k < 10; ++k) {
    rig.tick(g + k, 0);
    const auto cmd = command_of(rig.drain());
    if (k < arcpilot::cfg::kResyncSyncs) continue;
    ASSERT_TRUE(cmd.has_value()) << k;
    EXPECT_EQ(cmd->tick, g + k);
    EXPECT_EQ(cmd->mode, fw::FwState::kActive) << k;
  }
  EXPECT_GT(rig.app->decoder().counters().resyncs, 0u);
}
