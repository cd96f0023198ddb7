// 10^5 random frames, valid and not, into the decoder: no crash, every frame
// counted once, whatever comes out fresh is a whole set of valid values, every
// accepted SYNC follows the window rule, and after any garbage good traffic is
// flown fresh again within cfg::kResyncSyncs ticks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "arcpilot/fw/bus_decoder.hpp"
#include "arcpilot/tools/rng.hpp"
#include "frames.hpp"

using arcpilot::fw::BusDecoder;
using arcpilot::fw::FeedResult;
using arcpilot::hal::CanFrame;
namespace proto = arcpilot::fw::proto;

TEST(ProtocolDecoderFuzz, RandomFramesKeepTheCountersConsistent) {
  arcpilot::tools::Rng rng(77);
  BusDecoder d;
  std::uint32_t tick = 1000;
  std::uint32_t stored = 0, rejected = 0, fresh = 0, stale = 0, last_sync = 0, resyncs = 0;
  bool any_sync = false;
  constexpr int kFrames = 100000;
  std::vector<CanFrame> burst;
  int fed = 0;
  while (fed < kFrames) {
    burst.clear();
    CanFrame f;
    const double kind = rng.uniform();
    if (kind < 0.03) {  // a clean tick: its five sensor frames, then its SYNC
      tick += 1;
      burst = arcpilot::test::sensor_frames(arcpilot::test::make_set(tick));
      burst.push_back(arcpilot::test::sync_frame(tick));
    } else if (kind < 0.3) {  // garbage
      f.id = static_cast<std::uint32_t>(rng.uniform_int(0, 0x7FF));
      if (rng.uniform() < 0.05) f.id |= arcpilot::hal::kCanIdExtendedFlag;
      f.dlc = static_cast<std::uint8_t>(rng.uniform_int(0, 15));
      for (auto& b : f.data) b = static_cast<std::uint8_t>(rng.uniform_int(0, 255));
    } else if (kind < 0.55) {  // a protocol ID with random payload and sometimes a bad DLC
      const auto& m = proto::kMessages[static_cast<std::size_t>(rng.uniform_int(0, proto::kMessageCount - 1))];
      f.id = m.id;
      f.dlc = rng.uniform() < 0.9 ? m.dlc : static_cast<std::uint8_t>(rng.uniform_int(0, 8));
      for (auto& b : f.data) b = static_cast<std::uint8_t>(rng.uniform_int(0, 255));
    } else if (kind < 0.9) {  // a valid sensor frame for a tick near the current one
      const auto t = static_cast<std::uint32_t>(static_cast<std::int64_t>(tick) + rng.uniform_int(-2, 2));
      const auto frames = arcpilot::test::sensor_frames(arcpilot::test::make_set(t));
      f = frames[static_cast<std::size_t>(rng.uniform_int(0, 4))];
    } else {  // SYNC, mostly forward
      tick = static_cast<std::uint32_t>(static_cast<std::int64_t>(tick) + rng.uniform_int(-1, 2));
      f = arcpilot::test::sync_frame(tick);
    }
    if (burst.empty()) burst.push_back(f);
    for (const CanFrame& frame : burst) {
      if (fed == kFrames) break;
      ++fed;
      switch (d.feed(frame)) {
        case FeedResult::kStored: ++stored; break;
        case FeedResult::kRejected: ++rejected; break;
        case FeedResult::kFresh: {
          ++fresh;
          const auto& s = d.sensor_set();
          ASSERT_EQ(s.tick, d.sync().tick);
          ASSERT_TRUE(std::isfinite(s.psi_rad) && std::fabs(s.psi_rad) <= 3.1416f);
          ASSERT_TRUE(std::isfinite(s.chi_rad) && std::fabs(s.chi_rad) <= 3.1416f);
          ASSERT_TRUE(s.d0_m >= 0 && s.d0_m <= 1600.0f);
          ASSERT_TRUE(s.speed_mps >= 0 && s.speed_mps <= 100.0f);
          for (float r : s.ranges_m) ASSERT_TRUE(r >= 0 && r <= 65.0f);
          break;
        }
        case FeedResult::kStale: ++stale; break;
      }
      if (d.have_sync() && (!any_sync || d.sync().tick != last_sync)) {
        // An accepted SYNC is in sequence, opens an episode, or re-anchors (counted).
        if (any_sync) {
          const std::uint32_t ahead = d.sync().tick - last_sync;
          const bool in_window = ahead >= 1 && ahead <= arcpilot::cfg::kSyncWindow;
          const bool episode = (d.sync().flags & proto::kSyncNewEpisode) != 0;
          ASSERT_TRUE(in_window || episode || d.counters().resyncs != resyncs) << ahead;
        }
        last_sync = d.sync().tick;
        resyncs = d.counters().resyncs;
        any_sync = true;
      }
    }
  }
  const auto& c = d.counters();
  EXPECT_EQ(c.frames, static_cast<std::uint32_t>(kFrames));
  EXPECT_EQ(c.frames, c.accepted + c.rejected());
  EXPECT_EQ(c.accepted, stored + fresh + stale);
  EXPECT_EQ(c.rejected(), rejected);
  EXPECT_EQ(c.syncs_fresh, fresh);
  EXPECT_EQ(c.syncs_stale, stale);
  // The mix exercises every path.
  EXPECT_GT(fresh, 0u);
  EXPECT_GT(c.unknown_id, 0u);
  EXPECT_GT(c.wrong_dlc, 0u);
  EXPECT_GT(c.out_of_range, 0u);
  EXPECT_GT(c.foreign, 0u);
  EXPECT_GT(c.late, 0u);
  EXPECT_GT(c.duplicate, 0u);
  EXPECT_GT(c.out_of_sequence, 0u);
  EXPECT_GT(c.resyncs, 0u);
  EXPECT_GT(c.mixed_sets, 0u);
}

namespace {

// A valid frame of any protocol ID with random fields (a spoofing or corrupting peer).
CanFrame valid_random_frame(arcpilot::tools::Rng& rng) {
  for (;;) {
    const auto& m = proto::kMessages[static_cast<std::size_t>(rng.uniform_int(0, proto::kMessageCount - 1))];
    CanFrame f;
    f.id = m.id;
    f.dlc = m.dlc;
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng.uniform_int(0, 255));
    if (m.id == proto::id::kSync) f.data[7] &= proto::kSyncNewEpisode;
    const proto::MessageDef* def = nullptr;
    if (proto::validate(f, def) == proto::DecodeStatus::kOk) return f;
  }
}

}  // namespace

// Whatever state garbage leaves behind, a SIL that starts sending good ticks
// g, g+1, ... (sensor frames, then SYNC) gets every SYNC from g + kResyncSyncs
// on answered from a fresh set: the documented recovery bound.
TEST(ProtocolDecoderFuzz, GoodTrafficIsFreshWithinTheResyncBoundAfterAnyGarbage) {
  arcpilot::tools::Rng rng(2026);
  constexpr int kTrials = 2000;
  std::uint32_t worst = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    BusDecoder d;
    std::uint32_t good = static_cast<std::uint32_t>(rng.uniform_int(0, 0xFFFFFFF)) * 16u;
    // A clean start, then a burst of garbage that also holds good-looking ticks near the SIL's.
    const int clean = static_cast<int>(rng.uniform_int(0, 3));
    for (int k = 0; k < clean; ++k, ++good) {
      for (const auto& f : arcpilot::test::sensor_frames(arcpilot::test::make_set(good))) (void)d.feed(f);
      (void)d.feed(arcpilot::test::sync_frame(good));
    }
    const int garbage = static_cast<int>(rng.uniform_int(1, 400));
    for (int k = 0; k < garbage; ++k) {
      CanFrame f = valid_random_frame(rng);
      if (rng.uniform() < 0.5) {  // near the good ticks, where it hurts most
        const auto near = static_cast<std::uint32_t>(static_cast<std::int64_t>(good) + rng.uniform_int(-12, 12));
        const auto frames = arcpilot::test::sensor_frames(arcpilot::test::make_set(near));
        f = rng.uniform() < 0.3 ? arcpilot::test::sync_frame(near, rng.uniform() < 0.2 ? proto::kSyncNewEpisode : 0)
                                : frames[static_cast<std::size_t>(rng.uniform_int(0, 4))];
      }
      (void)d.feed(f);
    }
    std::uint32_t first_fresh_run = 0;
    for (std::uint32_t k = 0; k < 3 * arcpilot::cfg::kResyncSyncs; ++k) {
      const std::uint32_t t = good + k;
      for (const auto& f : arcpilot::test::sensor_frames(arcpilot::test::make_set(t))) (void)d.feed(f);
      const FeedResult r = d.feed(arcpilot::test::sync_frame(t));
      if (k >= arcpilot::cfg::kResyncSyncs) {
        ASSERT_EQ(r, FeedResult::kFresh) << "trial " << trial << ", good tick " << k;
        ASSERT_EQ(d.sensor_set().tick, t);
      } else if (r != FeedResult::kFresh) {
        first_fresh_run = k + 1;
      }
    }
    worst = std::max(worst, first_fresh_run);
  }
  // The bound is reached: some garbage costs the full kResyncSyncs ticks.
  EXPECT_EQ(worst, arcpilot::cfg::kResyncSyncs);
}
