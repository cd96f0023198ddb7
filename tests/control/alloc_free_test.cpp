// The control loop is allocation-free: after init, 10^5 control steps
// through the bus decoder, the controller and the command/status encoders, with
// every path taken (fresh, stale, FAILSAFE, sensor fault, re-arm, bad frames),
// and the global allocation hook armed only around the loop.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <memory>

#include "alloc_hook.hpp"
#include "arcpilot/fw/bus_decoder.hpp"
#include "arcpilot/fw/can_codec.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/tools/rng.hpp"
#include "random_blob.hpp"

namespace fw = arcpilot::fw;
namespace proto = arcpilot::fw::proto;
using arcpilot::hal::CanFrame;

namespace {

constexpr std::uint32_t kSteps = 100000;

struct Visits {
  std::array<std::uint32_t, 4> state{};
  std::uint32_t fresh = 0, stale = 0, sensor_faults = 0, rearms = 0, rejected = 0;
};

// SIL side of one tick: the sensor frames (unless dropped) and SYNC.
std::size_t sil_frames(std::uint32_t tick, const fw::SensorSet& s, bool drop_sensors, bool new_episode,
                       std::array<CanFrame, 8>& out) {
  std::size_t n = 0;
  const auto t16 = proto::tick16(tick);
  if (!drop_sensors) {
    (void)proto::encode(proto::NavMsg{t16, s.psi_rad, s.speed_mps}, out[n++]);
    (void)proto::encode(proto::TargetMsg{t16, s.chi_rad, s.d0_m}, out[n++]);
    for (std::uint8_t g = 0; g < 3; ++g) {
      proto::RangesMsg r{g, t16, {}};
      for (std::size_t i = 0; i < 3; ++i) r.d_m[i] = s.ranges_m[g * 3u + i];
      (void)proto::encode(r, out[n++]);
    }
  }
  (void)proto::encode(proto::SyncMsg{tick, tick * 1000u, new_episode ? proto::kSyncNewEpisode : std::uint8_t{0}},
                      out[n++]);
  return n;
}

void run_loop(fw::Controller& c, fw::BusDecoder& dec, Visits& v) {
  arcpilot::tools::Rng rng(2024);
  std::array<CanFrame, 8> frames{};
  float psi = 0.0f;
  for (std::uint32_t tick = 1; tick <= kSteps; ++tick) {
    fw::SensorSet s;
    psi = fw::wrap_angle(psi + 0.01f);
    s.psi_rad = psi;
    s.speed_mps = 3.0f;
    s.chi_rad = static_cast<float>(rng.uniform(-3.1, 3.1));
    s.d0_m = static_cast<float>(rng.uniform(0.0, 700.0));
    for (auto& d : s.ranges_m) d = static_cast<float>(rng.uniform(0.0, 50.0));
    const bool new_episode = tick % 1000 == 1;
    const std::uint32_t phase = tick % 50;
    const bool drop = phase >= 20 && phase < 24;  // 4 stale ticks in a row: FAILSAFE
    const std::size_t n = sil_frames(tick, s, drop || phase == 30, new_episode, frames);
    if (phase == 40) frames[0].dlc = 7;  // a malformed frame: rejected and noted

    fw::Command cmd{};
    const std::uint32_t rejected_before = dec.counters().rejected();
    for (std::size_t i = 0; i < n; ++i) {
      const fw::FeedResult r = dec.feed(frames[i]);
      if (r != fw::FeedResult::kFresh && r != fw::FeedResult::kStale) continue;
      if (dec.counters().rejected() != rejected_before) {
        c.note_faults(fw::kFaultBusDecode);
        ++v.rejected;
      }
      if ((dec.sync().flags & proto::kSyncNewEpisode) != 0) {
        c.reset_episode();
        ++v.rearms;
      }
      if (r == fw::FeedResult::kFresh) {
        fw::SensorSet in = dec.sensor_set();
        if (phase == 45) {  // a sensor fault the bus cannot carry: straight in
          in.ranges_m[2] = -1.0f;
          ++v.sensor_faults;
        }
        cmd = c.step(in);
        ++v.fresh;
      } else {
        cmd = c.step_stale(dec.sync().tick);
        ++v.stale;
      }
    }
    CanFrame tx{};
    (void)proto::encode(proto::CommandMsg{cmd.tick, cmd.a_lat_mps2, cmd.mode}, tx);
    const fw::Status& st = c.status();
    (void)proto::encode(proto::StatusMsg{st.tick, st.state, static_cast<std::uint8_t>(st.blob_error), st.faults}, tx);
    ++v.state[static_cast<std::size_t>(st.state)];
  }
}

}  // namespace

TEST(ControlAllocHook, SeesAllocations) {
  arcpilot::test::arm_alloc_hook();
  auto* volatile p = new int(3);
  delete p;
  void* volatile m = std::malloc(16);
  std::free(m);
  EXPECT_GE(arcpilot::test::disarm_alloc_hook(), 2u);
}

class ControlAllocFree : public ::testing::TestWithParam<fw::NumberType> {};

TEST_P(ControlAllocFree, HundredThousandControlStepsAllocateNothing) {
  const auto blob = arcpilot::tools::make_random_blob(3, GetParam(), arcpilot::arch::Algorithm::kArc);
  auto c = std::make_unique<fw::Controller>();
  auto dec = std::make_unique<fw::BusDecoder>();
  ASSERT_EQ(c->init(blob), fw::BlobError::kOk);
  Visits v;

  arcpilot::test::arm_alloc_hook();
  run_loop(*c, *dec, v);
  const std::size_t allocations = arcpilot::test::disarm_alloc_hook();

  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(v.fresh + v.stale, kSteps);
  // Every path was taken.
  EXPECT_GT(v.state[static_cast<std::size_t>(fw::FwState::kStandby)] +
                v.state[static_cast<std::size_t>(fw::FwState::kActive)],
            0u);
  EXPECT_GT(v.state[static_cast<std::size_t>(fw::FwState::kActive)], kSteps / 2);
  EXPECT_GT(v.state[static_cast<std::size_t>(fw::FwState::kFailsafe)], 0u);
  EXPECT_GT(v.stale, 0u);
  EXPECT_GT(v.sensor_faults, 0u);
  EXPECT_EQ(v.rearms, kSteps / 1000);
  EXPECT_GT(v.rejected, 0u);
}

INSTANTIATE_TEST_SUITE_P(NumberTypes, ControlAllocFree, ::testing::Values(fw::NumberType::kF32, fw::NumberType::kFixed),
                         [](const auto& p) { return p.param == fw::NumberType::kF32 ? "f32" : "fixed"; });
