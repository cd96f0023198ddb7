// The bus decoder: fresh sets, and every rejection path counted.
#include <gtest/gtest.h>

#include "arcpilot/fw/bus_decoder.hpp"
#include "frames.hpp"

using arcpilot::fw::BusDecoder;
using arcpilot::fw::FeedResult;
using arcpilot::hal::CanFrame;
using arcpilot::test::make_set;
using arcpilot::test::sensor_frames;
using arcpilot::test::sync_frame;
namespace proto = arcpilot::fw::proto;

namespace {

void feed_all(BusDecoder& d, const std::vector<CanFrame>& frames) {
  for (const auto& f : frames) ASSERT_EQ(d.feed(f), FeedResult::kStored);
}

void expect_invariant(const BusDecoder& d) {
  const auto& c = d.counters();
  EXPECT_EQ(c.frames, c.accepted + c.rejected());
}

}  // namespace

TEST(ProtocolDecoder, CompleteSetThenSyncIsFresh) {
  BusDecoder d;
  const auto want = make_set(7);
  feed_all(d, sensor_frames(want));
  ASSERT_EQ(d.feed(sync_frame(7, proto::kSyncNewEpisode)), FeedResult::kFresh);
  const auto& got = d.sensor_set();
  EXPECT_EQ(got.tick, 7u);
  EXPECT_NEAR(got.psi_rad, want.psi_rad, 1e-6f);
  EXPECT_EQ(got.speed_mps, want.speed_mps);
  EXPECT_NEAR(got.chi_rad, want.chi_rad, 1e-6f);
  EXPECT_NEAR(got.d0_m, want.d0_m, 1e-4f);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_NEAR(got.ranges_m[i], want.ranges_m[i], 1e-3f);
  EXPECT_EQ(d.sync().tick, 7u);
  EXPECT_EQ(d.sync().flags, proto::kSyncNewEpisode);
  EXPECT_EQ(d.counters().syncs_fresh, 1u);
  EXPECT_EQ(d.counters().accepted, 6u);
  expect_invariant(d);
}

TEST(ProtocolDecoder, FramesInAnyOrderAndManyTicks) {
  BusDecoder d;
  for (std::uint32_t t = 65530; t < 65545; ++t) {  // across the 16-bit tick wrap
    auto frames = sensor_frames(make_set(t));
    std::swap(frames[0], frames[4]);
    std::swap(frames[1], frames[3]);
    feed_all(d, frames);
    ASSERT_EQ(d.feed(sync_frame(t)), FeedResult::kFresh) << t;
    EXPECT_EQ(d.sensor_set().tick, t);
  }
  EXPECT_EQ(d.counters().rejected(), 0u);
}

TEST(ProtocolDecoder, EachMissingFrameMakesTheSyncStale) {
  for (std::size_t missing = 0; missing < 5; ++missing) {
    BusDecoder d;
    auto frames = sensor_frames(make_set(3));
    frames.erase(frames.begin() + static_cast<std::ptrdiff_t>(missing));
    feed_all(d, frames);
    EXPECT_EQ(d.feed(sync_frame(3)), FeedResult::kStale) << missing;
    EXPECT_EQ(d.counters().syncs_stale, 1u);
    // The partial set is spent: the next tick needs its own complete set.
    feed_all(d, sensor_frames(make_set(4)));
    EXPECT_EQ(d.feed(sync_frame(4)), FeedResult::kFresh);
  }
}

TEST(ProtocolDecoder, SyncWithoutAnyDataIsStale) {
  BusDecoder d;
  EXPECT_EQ(d.feed(sync_frame(0)), FeedResult::kStale);
  EXPECT_EQ(d.sync().tick, 0u);
  EXPECT_TRUE(d.have_sync());
}

TEST(ProtocolDecoder, WrongDlcCounted) {
  BusDecoder d;
  auto frames = sensor_frames(make_set(1));
  CanFrame bad = frames[0];
  bad.dlc = 6;
  EXPECT_EQ(d.feed(bad), FeedResult::kRejected);
  bad.dlc = 12;
  EXPECT_EQ(d.feed(bad), FeedResult::kRejected);
  EXPECT_EQ(d.counters().wrong_dlc, 2u);
  feed_all(d, frames);  // the rejected copies left nothing behind
  EXPECT_EQ(d.feed(sync_frame(1)), FeedResult::kFresh);
  expect_invariant(d);
}

TEST(ProtocolDecoder, UnknownAndForeignIdsCounted) {
  BusDecoder d;
  CanFrame f = sensor_frames(make_set(1))[0];
  for (std::uint32_t id : {0x000u, 0x7FFu, 0x115u, 0x11Eu, proto::id::kNav | arcpilot::hal::kCanIdExtendedFlag,
                           proto::id::kSync | arcpilot::hal::kCanIdRemoteFlag}) {
    f.id = id;
    EXPECT_EQ(d.feed(f), FeedResult::kRejected);
  }
  EXPECT_EQ(d.counters().unknown_id, 6u);
  // Another firmware's command or status on the bus is not ours to consume.
  CanFrame cmd;
  (void)proto::encode(proto::CommandMsg{1, 0.1f, arcpilot::fw::FwState::kActive}, cmd);
  EXPECT_EQ(d.feed(cmd), FeedResult::kRejected);
  CanFrame st;
  (void)proto::encode(proto::StatusMsg{}, st);
  EXPECT_EQ(d.feed(st), FeedResult::kRejected);
  EXPECT_EQ(d.counters().foreign, 2u);
  expect_invariant(d);
}

TEST(ProtocolDecoder, OutOfRangeValuesCounted) {
  BusDecoder d;
  auto frames = sensor_frames(make_set(2));
  const auto& nav = proto::message(proto::Msg::kNav);
  CanFrame bad = frames[0];
  proto::write_raw(bad, proto::signals_of(nav)[1], 3141601);  // psi just above 3.1416 rad
  EXPECT_EQ(d.feed(bad), FeedResult::kRejected);
  CanFrame neg = frames[0];
  proto::write_raw(neg, proto::signals_of(nav)[1], -8388608);  // most negative 24-bit value
  EXPECT_EQ(d.feed(neg), FeedResult::kRejected);
  CanFrame range = frames[2];
  proto::write_raw(range, proto::signals_of(proto::message(proto::Msg::kRangesA))[2], 0xFFFF);
  EXPECT_EQ(d.feed(range), FeedResult::kRejected);
  CanFrame sync = sync_frame(2);
  sync.data[7] = 0x02;  // undefined SYNC flag
  EXPECT_EQ(d.feed(sync), FeedResult::kRejected);
  EXPECT_EQ(d.counters().out_of_range, 4u);
  feed_all(d, frames);
  EXPECT_EQ(d.feed(sync_frame(2)), FeedResult::kFresh);
  expect_invariant(d);
}

TEST(ProtocolDecoder, SyncOutsideTheWindowAndRepeatedCounted) {
  BusDecoder d;
  feed_all(d, sensor_frames(make_set(10)));
  ASSERT_EQ(d.feed(sync_frame(10)), FeedResult::kFresh);
  EXPECT_EQ(d.feed(sync_frame(10)), FeedResult::kRejected);
  EXPECT_EQ(d.counters().duplicate, 1u);
  EXPECT_EQ(d.feed(sync_frame(9)), FeedResult::kRejected);  // behind
  EXPECT_EQ(d.feed(sync_frame(0)), FeedResult::kRejected);
  EXPECT_EQ(d.feed(sync_frame(19)), FeedResult::kRejected);  // one past the window
  EXPECT_EQ(d.counters().out_of_sequence, 2u + 1u);
  EXPECT_EQ(d.sync().tick, 10u);  // the rejected SYNCs changed nothing
  feed_all(d, sensor_frames(make_set(18)));
  EXPECT_EQ(d.feed(sync_frame(18)), FeedResult::kFresh);  // the window's far edge: 7 SYNCs lost
  EXPECT_EQ(d.counters().resyncs, 0u);
  expect_invariant(d);
}

// The attacks that locked the old decoder out, each answered within the window rule.
TEST(ProtocolDecoder, GarbageSyncAtTheTopOfTheTickRangeCostsNothing) {
  BusDecoder d;
  feed_all(d, sensor_frames(make_set(99)));
  ASSERT_EQ(d.feed(sync_frame(99)), FeedResult::kFresh);
  EXPECT_EQ(d.feed(sync_frame(0xFFFFFFFFu)), FeedResult::kRejected);
  for (std::uint32_t t = 100; t < 110; ++t) {
    feed_all(d, sensor_frames(make_set(t)));
    ASSERT_EQ(d.feed(sync_frame(t)), FeedResult::kFresh) << t;
  }
  EXPECT_EQ(d.counters().out_of_sequence, 1u);
  expect_invariant(d);
}

TEST(ProtocolDecoder, GarbageFirstSyncIsLeftAfterThreeGoodOnes) {
  BusDecoder d;
  ASSERT_EQ(d.feed(sync_frame(0xFFFFFFFFu)), FeedResult::kStale);  // nothing to compare with: the anchor
  for (std::uint32_t t = 100; t < 102; ++t) {
    feed_all(d, sensor_frames(make_set(t)));
    EXPECT_EQ(d.feed(sync_frame(t)), FeedResult::kRejected) << t;
  }
  feed_all(d, sensor_frames(make_set(102)));
  EXPECT_EQ(d.feed(sync_frame(102)), FeedResult::kFresh);  // the third in a row re-anchors
  EXPECT_EQ(d.counters().resyncs, 1u);
  feed_all(d, sensor_frames(make_set(103)));
  EXPECT_EQ(d.feed(sync_frame(103)), FeedResult::kFresh);
  expect_invariant(d);
}

TEST(ProtocolDecoder, TickWrapsAroundTwoToTheThirtyTwo) {
  BusDecoder d;
  for (std::uint32_t t = 0xFFFFFFFDu, k = 0; k < 6; ++t, ++k) {
    feed_all(d, sensor_frames(make_set(t)));
    ASSERT_EQ(d.feed(sync_frame(t)), FeedResult::kFresh) << t;
  }
  EXPECT_EQ(d.sync().tick, 2u);
  EXPECT_EQ(d.counters().rejected(), 0u);
}

TEST(ProtocolDecoder, NewEpisodeSyncReanchorsAtOnce) {
  BusDecoder d;
  feed_all(d, sensor_frames(make_set(5000)));
  ASSERT_EQ(d.feed(sync_frame(5000)), FeedResult::kFresh);
  feed_all(d, sensor_frames(make_set(7)));  // a new bus session starting low
  EXPECT_EQ(d.feed(sync_frame(7, proto::kSyncNewEpisode)), FeedResult::kFresh);
  EXPECT_EQ(d.counters().resyncs, 1u);
  feed_all(d, sensor_frames(make_set(8)));
  EXPECT_EQ(d.feed(sync_frame(8)), FeedResult::kFresh);
  expect_invariant(d);
}

TEST(ProtocolDecoder, SyncFarAheadIsRejectedAndGoodTicksGoOn) {
  BusDecoder d;
  feed_all(d, sensor_frames(make_set(10)));
  ASSERT_EQ(d.feed(sync_frame(10)), FeedResult::kFresh);
  EXPECT_EQ(d.feed(sync_frame(1010)), FeedResult::kRejected);
  for (std::uint32_t t = 11; t < 20; ++t) {
    feed_all(d, sensor_frames(make_set(t)));
    ASSERT_EQ(d.feed(sync_frame(t)), FeedResult::kFresh) << t;
  }
  expect_invariant(d);
}

TEST(ProtocolDecoder, SyncAtTheWindowsEdgeCostsAtMostThreeTicks) {
  // A valid-looking SYNC 8 ahead is accepted and moves the anchor; the good
  // ticks behind it re-anchor on the third.
  BusDecoder d;
  feed_all(d, sensor_frames(make_set(10)));
  ASSERT_EQ(d.feed(sync_frame(10)), FeedResult::kFresh);
  EXPECT_EQ(d.feed(sync_frame(18)), FeedResult::kStale);
  std::vector<FeedResult> got;
  for (std::uint32_t t = 11; t < 16; ++t) {
    for (const auto& f : sensor_frames(make_set(t))) (void)d.feed(f);
    got.push_back(d.feed(sync_frame(t)));
  }
  EXPECT_EQ(got, (std::vector<FeedResult>{FeedResult::kRejected, FeedResult::kRejected, FeedResult::kStale,
                                          FeedResult::kFresh, FeedResult::kFresh}));
  expect_invariant(d);
}

TEST(ProtocolDecoder, SensorFrameFarAheadDoesNotBlockTheNextSet) {
  BusDecoder d;
  feed_all(d, sensor_frames(make_set(10)));
  ASSERT_EQ(d.feed(sync_frame(10)), FeedResult::kFresh);
  EXPECT_EQ(d.feed(sensor_frames(make_set(1000))[0]), FeedResult::kStored);  // 990 ahead
  feed_all(d, sensor_frames(make_set(11)));
  EXPECT_EQ(d.feed(sync_frame(11)), FeedResult::kFresh);
  EXPECT_EQ(d.counters().mixed_sets, 1u);
  expect_invariant(d);
}

TEST(ProtocolDecoder, DuplicateSensorFrameCountedAndFirstCopyKept) {
  BusDecoder d;
  auto frames = sensor_frames(make_set(5));
  feed_all(d, frames);
  CanFrame dup;
  (void)proto::encode(proto::NavMsg{5, 1.0f, 3.0f}, dup);  // same tick, other value
  EXPECT_EQ(d.feed(dup), FeedResult::kRejected);
  EXPECT_EQ(d.feed(frames[3]), FeedResult::kRejected);
  EXPECT_EQ(d.counters().duplicate, 2u);
  ASSERT_EQ(d.feed(sync_frame(5)), FeedResult::kFresh);
  EXPECT_NEAR(d.sensor_set().psi_rad, make_set(5).psi_rad, 1e-6f);
  expect_invariant(d);
}

TEST(ProtocolDecoder, SetMixedFromTwoTicksNeverComesOut) {
  BusDecoder d;
  auto old_frames = sensor_frames(make_set(20));
  auto new_frames = sensor_frames(make_set(21));
  // nav and target of tick 20, then the ranges of tick 21: the tick-20 part is dropped.
  ASSERT_EQ(d.feed(old_frames[0]), FeedResult::kStored);
  ASSERT_EQ(d.feed(old_frames[1]), FeedResult::kStored);
  ASSERT_EQ(d.feed(new_frames[2]), FeedResult::kStored);
  EXPECT_EQ(d.counters().mixed_sets, 1u);
  ASSERT_EQ(d.feed(new_frames[3]), FeedResult::kStored);
  ASSERT_EQ(d.feed(new_frames[4]), FeedResult::kStored);
  // The rest of tick 20 starts tick 20 over: whichever tick comes, one tick only.
  EXPECT_EQ(d.feed(old_frames[2]), FeedResult::kStored);
  EXPECT_EQ(d.counters().mixed_sets, 2u);
  // SYNC 21 with only tick 20's range frame pending: stale, not a set made of both ticks.
  EXPECT_EQ(d.feed(sync_frame(21)), FeedResult::kStale);
  expect_invariant(d);
}

TEST(ProtocolDecoder, SetForAnotherTickIsStale) {
  BusDecoder d;
  feed_all(d, sensor_frames(make_set(30)));
  EXPECT_EQ(d.feed(sync_frame(31)), FeedResult::kStale);  // complete, but for tick 30
  // A set for a tick after the SYNC is kept for its own SYNC.
  feed_all(d, sensor_frames(make_set(33)));
  EXPECT_EQ(d.feed(sync_frame(32)), FeedResult::kStale);
  EXPECT_EQ(d.feed(sync_frame(33)), FeedResult::kFresh);
  EXPECT_EQ(d.counters().syncs_stale, 2u);
}

TEST(ProtocolDecoder, LateFramesAfterTheirSyncCounted) {
  BusDecoder d;
  auto frames = sensor_frames(make_set(40));
  feed_all(d, {frames.begin(), frames.begin() + 4});
  EXPECT_EQ(d.feed(sync_frame(40)), FeedResult::kStale);
  EXPECT_EQ(d.feed(frames[4]), FeedResult::kRejected);  // its SYNC has passed
  EXPECT_EQ(d.counters().late, 1u);
  expect_invariant(d);
}
