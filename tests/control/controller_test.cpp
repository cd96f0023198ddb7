#include "arcpilot/fw/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "arcpilot/fw/observation.hpp"
#include "random_blob.hpp"

namespace fw = arcpilot::fw;
using fw::FwState;

namespace {

constexpr float kFullLeft = 0.4722102f;  // 2 * 3 * tan(pi/40), the loiter at defaults

class FakeClock final : public arcpilot::hal::Clock {
 public:
  std::uint64_t now_us() const override { return t_ += 7; }  // each reading 7 us later
 private:
  mutable std::uint64_t t_ = 1000;
};

fw::SensorSet sensors(std::uint32_t tick, float psi = 0.3f) {
  fw::SensorSet s;
  s.tick = tick;
  s.psi_rad = psi;
  s.speed_mps = 3.0f;
  s.chi_rad = -1.1f + 0.05f * static_cast<float>(tick % 7);
  s.d0_m = 200.0f - static_cast<float>(tick);
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) s.ranges_m[i] = 10.0f + 4.0f * static_cast<float>(i);
  return s;
}

// The command the controller should produce: policy on `window`, eq. 18, limits.
float expected_a_lat(fw::Policy& ref, const fw::ObsWindow& window, float previous, const fw::FlightParams& p) {
  fw::Limiter lim(p);
  lim.reset(previous);
  return lim.from_action(ref.act(window)).a_lat_mps2;
}

fw::ObsWindow padded(const fw::SensorSet& s, const fw::FlightParams& p) {
  fw::Observation o{};
  EXPECT_EQ(fw::build_observation(s, p, o), fw::ObsStatus::kOk);
  fw::ObsWindow w{};
  for (auto& row : w) row = o;
  return w;
}

class ControlController : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(ref_->load(blob_), fw::BlobError::kOk); }
  const arcpilot::tools::Bytes blob_ = arcpilot::test::random_f32_blob(11);
  std::unique_ptr<fw::Policy> ref_ = std::make_unique<fw::Policy>();
  std::unique_ptr<fw::Controller> c_ = std::make_unique<fw::Controller>();
};

}  // namespace

TEST_F(ControlController, BeforeInitItIsBoot) {
  EXPECT_EQ(c_->status().state, FwState::kBoot);
  const auto cmd = c_->step(sensors(1));
  EXPECT_EQ(cmd.mode, FwState::kBoot);
  EXPECT_EQ(cmd.a_lat_mps2, 0.0f);
}

TEST_F(ControlController, BadBlobStaysInBootWithItsError) {
  auto bad = blob_;
  bad[300] ^= 0x01;  // one payload bit: CRC
  EXPECT_EQ(c_->init(bad), fw::BlobError::kBadCrc);
  EXPECT_EQ(c_->status().state, FwState::kBoot);
  EXPECT_EQ(c_->status().blob_error, fw::BlobError::kBadCrc);
  EXPECT_EQ(c_->status().blob_crc, 0u);
  EXPECT_EQ(c_->status().faults, fw::kFaultBlob);
  for (std::uint32_t t = 1; t <= 5; ++t) {
    const auto cmd = t % 2 ? c_->step(sensors(t)) : c_->step_stale(t);
    EXPECT_EQ(cmd.mode, FwState::kBoot) << t;
    EXPECT_EQ(cmd.a_lat_mps2, 0.0f) << t;
    EXPECT_EQ(cmd.tick, t);
    EXPECT_EQ(c_->status().faults, fw::kFaultBlob);
  }
  c_->reset_episode();
  EXPECT_EQ(c_->status().state, FwState::kBoot);
  EXPECT_EQ(c_->step(sensors(6)).mode, FwState::kBoot);
  // Truncated flash: a different, specific error.
  EXPECT_EQ(c_->init(std::span<const std::uint8_t>(blob_).first(100)), fw::BlobError::kTooSmall);
  EXPECT_EQ(c_->status().blob_error, fw::BlobError::kTooSmall);
  EXPECT_EQ(c_->status().state, FwState::kBoot);
}

TEST_F(ControlController, GoodBlobArmsAndFirstSetGoesActive) {
  ASSERT_EQ(c_->init(blob_), fw::BlobError::kOk);
  EXPECT_EQ(c_->status().state, FwState::kStandby);
  EXPECT_EQ(c_->status().blob_crc, ref_->info().crc32);
  EXPECT_EQ(c_->status().faults, 0);
  // STANDBY holds without data.
  EXPECT_EQ(c_->step_stale(1).mode, FwState::kStandby);
  const auto s = sensors(2);
  const auto cmd = c_->step(s);
  EXPECT_EQ(cmd.mode, FwState::kActive);
  EXPECT_EQ(cmd.tick, 2u);
  // The window is o_0 repeated, and the command is the policy's through eq. 18.
  const auto w = padded(s, fw::FlightParams{});
  EXPECT_EQ(c_->history().window(), w);
  EXPECT_FLOAT_EQ(cmd.a_lat_mps2, expected_a_lat(*ref_, w, 0.0f, fw::FlightParams{}));
  EXPECT_EQ(c_->status().state, FwState::kActive);
  EXPECT_EQ(c_->status().tick, 2u);
}

TEST_F(ControlController, StepsFollowTheHistory) {
  ASSERT_EQ(c_->init(blob_), fw::BlobError::kOk);
  fw::ObsWindow w{};
  float prev = 0.0f;
  for (std::uint32_t t = 0; t < 8; ++t) {
    const auto s = sensors(t, 0.1f * static_cast<float>(t));
    fw::Observation o{};
    ASSERT_EQ(fw::build_observation(s, fw::FlightParams{}, o), fw::ObsStatus::kOk);
    if (t == 0) {
      for (auto& row : w) row = o;
    } else {
      for (std::size_t i = 0; i + 1 < w.size(); ++i) w[i] = w[i + 1];
      w.back() = o;
    }
    const auto cmd = c_->step(s);
    ASSERT_EQ(cmd.mode, FwState::kActive);
    const float want = expected_a_lat(*ref_, w, prev, fw::FlightParams{});
    EXPECT_FLOAT_EQ(cmd.a_lat_mps2, want) << t;
    prev = cmd.a_lat_mps2;
  }
}

TEST_F(ControlController, StaleForExactlyThreeTicksThenLoiterThenRecover) {
  ASSERT_EQ(c_->init(blob_), fw::BlobError::kOk);
  c_->step(sensors(1));
  const float held = c_->step(sensors(2)).a_lat_mps2;
  // Ticks 3 and 4 stale: still ACTIVE, holding the last command.
  for (std::uint32_t t = 3; t <= 4; ++t) {
    const auto cmd = c_->step_stale(t);
    EXPECT_EQ(cmd.mode, FwState::kActive) << t;
    EXPECT_EQ(cmd.a_lat_mps2, held) << t;
    EXPECT_EQ(c_->status().faults & fw::kFaultStale, 0) << t;
    EXPECT_EQ(c_->status().stale_ticks, t - 2);
  }
  // The third stale tick: FAILSAFE, loiter, kFaultStale.
  auto cmd = c_->step_stale(5);
  EXPECT_EQ(cmd.mode, FwState::kFailsafe);
  EXPECT_NEAR(cmd.a_lat_mps2, kFullLeft, 2e-6f);  // |held| < 0.5: inside the jerk limit
  EXPECT_TRUE(c_->status().faults & fw::kFaultStale);
  EXPECT_TRUE(c_->status().faults_latched & fw::kFaultStale);
  cmd = c_->step_stale(6);
  EXPECT_EQ(cmd.mode, FwState::kFailsafe);
  EXPECT_NEAR(cmd.a_lat_mps2, kFullLeft, 2e-6f);  // a constant-rate turn
  // Fresh data: ACTIVE again, with a new history padded from the new o_0.
  const auto s = sensors(7, -2.5f);
  cmd = c_->step(s);
  EXPECT_EQ(cmd.mode, FwState::kActive);
  const auto w = padded(s, fw::FlightParams{});
  EXPECT_EQ(c_->history().window(), w);
  EXPECT_FLOAT_EQ(cmd.a_lat_mps2, expected_a_lat(*ref_, w, kFullLeft, fw::FlightParams{}));
  EXPECT_EQ(c_->status().faults & fw::kFaultStale, 0);
  EXPECT_TRUE(c_->status().faults_latched & fw::kFaultStale);  // latched until re-arm
  EXPECT_EQ(c_->status().stale_ticks, 0u);
}

TEST_F(ControlController, SensorFaultGoesFailsafeAndRecovers) {
  ASSERT_EQ(c_->init(blob_), fw::BlobError::kOk);
  c_->step(sensors(1));
  auto bad = sensors(2);
  bad.ranges_m[3] = std::numeric_limits<float>::quiet_NaN();
  auto cmd = c_->step(bad);
  EXPECT_EQ(cmd.mode, FwState::kFailsafe);
  EXPECT_TRUE(c_->status().faults & fw::kFaultSensorRange);
  EXPECT_TRUE(std::isfinite(cmd.a_lat_mps2));
  EXPECT_GT(cmd.a_lat_mps2, 0.0f);       // turning left
  EXPECT_EQ(c_->history().count(), 1u);  // the bad set never entered the history
  bad.tick = 3;
  bad.ranges_m[3] = -4.0f;  // out of range: also a sensor fault
  EXPECT_EQ(c_->step(bad).mode, FwState::kFailsafe);
  const auto s = sensors(4);
  cmd = c_->step(s);
  EXPECT_EQ(cmd.mode, FwState::kActive);
  EXPECT_EQ(c_->history().window(), padded(s, fw::FlightParams{}));
}

TEST_F(ControlController, NonFinitePolicyOutputIsAFault) {
  // A NaN in the output bias makes a_n NaN on every window.
  const auto nan_blob =
      arcpilot::test::random_f32_blob(5, fw::FlightParams{}, static_cast<int>(arcpilot::arch::Tensor::kDense3B));
  ASSERT_EQ(c_->init(nan_blob), fw::BlobError::kOk);
  const auto cmd = c_->step(sensors(1));
  EXPECT_TRUE(std::isnan(c_->status().last_action));
  EXPECT_TRUE(c_->status().faults & fw::kFaultNonFinite);
  EXPECT_EQ(cmd.mode, FwState::kFailsafe);
  EXPECT_NEAR(cmd.a_lat_mps2, kFullLeft, 2e-6f);  // from 0, inside the jerk limit
}

TEST_F(ControlController, LoiterRespectsTheBlobJerkLimit) {
  fw::FlightParams p;
  p.lat_jerk_limit_mps2 = 0.2f;
  const auto b = arcpilot::test::random_f32_blob(11, p);
  ASSERT_EQ(c_->init(b), fw::BlobError::kOk);
  EXPECT_EQ(c_->params().lat_jerk_limit_mps2, 0.2f);
  float prev = c_->step(sensors(1)).a_lat_mps2;
  ASSERT_LE(std::fabs(prev), 0.2f);
  c_->step_stale(2);
  c_->step_stale(3);
  // From the third stale tick on: a ramp of 0.2 per tick toward the loiter, then constant.
  for (std::uint32_t t = 4; t <= 10; ++t) {
    const auto cmd = c_->step_stale(t);
    ASSERT_EQ(cmd.mode, FwState::kFailsafe);
    const float want = prev + 0.2f < kFullLeft ? prev + 0.2f : kFullLeft;
    EXPECT_NEAR(cmd.a_lat_mps2, want, 2e-6f) << t;
    EXPECT_EQ((c_->status().faults & fw::kFaultLimiter) != 0, want != kFullLeft) << t;
    prev = cmd.a_lat_mps2;
  }
  EXPECT_NEAR(prev, kFullLeft, 2e-6f);
}

TEST_F(ControlController, ResetEpisodeRearms) {
  ASSERT_EQ(c_->init(blob_), fw::BlobError::kOk);
  c_->step(sensors(1));
  for (std::uint32_t t = 2; t <= 4; ++t) c_->step_stale(t);
  ASSERT_EQ(c_->status().state, FwState::kFailsafe);
  c_->reset_episode();
  EXPECT_EQ(c_->status().state, FwState::kStandby);
  EXPECT_EQ(c_->status().faults_latched, 0);
  EXPECT_TRUE(c_->history().empty());
  const auto s = sensors(10);
  const auto cmd = c_->step(s);
  EXPECT_EQ(cmd.mode, FwState::kActive);
  // Jerk reference back at 0: the first command is the policy's unramped.
  EXPECT_FLOAT_EQ(cmd.a_lat_mps2, expected_a_lat(*ref_, padded(s, fw::FlightParams{}), 0.0f, fw::FlightParams{}));
}

TEST_F(ControlController, NotedBusFaultsAreReportedOnceWithoutStateChange) {
  ASSERT_EQ(c_->init(blob_), fw::BlobError::kOk);
  c_->step(sensors(1));
  c_->note_faults(fw::kFaultBusDecode);
  EXPECT_EQ(c_->step(sensors(2)).mode, FwState::kActive);
  EXPECT_TRUE(c_->status().faults & fw::kFaultBusDecode);
  c_->step(sensors(3));
  EXPECT_FALSE(c_->status().faults & fw::kFaultBusDecode);
  EXPECT_TRUE(c_->status().faults_latched & fw::kFaultBusDecode);
}

TEST_F(ControlController, InferenceTimeComesFromTheClock) {
  FakeClock clock;
  auto timed = std::make_unique<fw::Controller>(&clock);
  ASSERT_EQ(timed->init(blob_), fw::BlobError::kOk);
  timed->step(sensors(1));
  EXPECT_EQ(timed->status().inference_us, 7u);  // two readings, 7 us apart
  EXPECT_EQ(c_->status().inference_us, 0u);     // no clock: 0
  EXPECT_EQ(timed->status().steps, 1u);
}

TEST_F(ControlController, DdpgAndFixedBlobsFlyTheSameWay) {
  for (const auto& blob :
       {arcpilot::test::random_f32_blob(8, fw::FlightParams{}, -1, arcpilot::arch::Algorithm::kDdpg),
        arcpilot::tools::make_random_blob(8, fw::NumberType::kFixed, arcpilot::arch::Algorithm::kArc)}) {
    auto ref = std::make_unique<fw::Policy>();
    ASSERT_EQ(ref->load(blob), fw::BlobError::kOk);
    ASSERT_EQ(c_->init(blob), fw::BlobError::kOk);
    const auto s = sensors(3);
    const auto cmd = c_->step(s);
    EXPECT_EQ(cmd.mode, FwState::kActive);
    EXPECT_FLOAT_EQ(cmd.a_lat_mps2, expected_a_lat(*ref, padded(s, fw::FlightParams{}), 0.0f, fw::FlightParams{}));
  }
}

TEST_F(ControlController, SyncTimeoutTurnsActiveToLoiterAndFreshDataRecovers) {
  // BOOT: nothing to fly.
  auto cmd = c_->sync_timeout();
  EXPECT_EQ(cmd.mode, FwState::kBoot);
  EXPECT_EQ(cmd.a_lat_mps2, 0.0f);
  ASSERT_EQ(c_->init(blob_), fw::BlobError::kOk);
  // STANDBY: not flying the policy yet; the fault is reported, the state kept.
  cmd = c_->sync_timeout();
  EXPECT_EQ(cmd.mode, FwState::kStandby);
  EXPECT_EQ(cmd.a_lat_mps2, 0.0f);
  EXPECT_TRUE(c_->status().faults & fw::kFaultSyncTimeout);
  c_->reset_episode();
  c_->step(sensors(1));
  cmd = c_->sync_timeout();
  EXPECT_EQ(cmd.mode, FwState::kFailsafe);
  EXPECT_EQ(cmd.tick, 1u);
  EXPECT_NEAR(cmd.a_lat_mps2, kFullLeft, 2e-6f);
  EXPECT_TRUE(c_->status().faults & fw::kFaultSyncTimeout);
  EXPECT_TRUE(c_->status().faults_latched & fw::kFaultSyncTimeout);
  cmd = c_->step(sensors(2));
  EXPECT_EQ(cmd.mode, FwState::kActive);
  EXPECT_EQ(c_->status().faults & fw::kFaultSyncTimeout, 0);
  EXPECT_EQ(c_->history().window(), padded(sensors(2), fw::FlightParams{}));  // a new history
}
