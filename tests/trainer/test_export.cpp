// Export -> fw::Policy::load -> act equals the trainer's own forward pass, and
// a short training run is deterministic.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "arcpilot/fw/policy.hpp"
#include "arcpilot/sil/summary.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/trainer/evaluate.hpp"
#include "arcpilot/trainer/export.hpp"
#include "arcpilot/trainer/replay.hpp"
#include "arcpilot/trainer/trainer.hpp"
#include "arcpilot/world/scenario.hpp"
#include "arcpilot/world/start.hpp"

namespace at = arcpilot::trainer;
namespace fw = arcpilot::fw;
using arcpilot::tools::Rng;

namespace {

fw::ObsWindow random_window(Rng& rng) {
  fw::ObsWindow w{};
  for (auto& o : w)
    for (auto& v : o) v = static_cast<float>(rng.uniform());
  return w;
}

}  // namespace

class TrainerExport : public ::testing::TestWithParam<arcpilot::arch::Algorithm> {};

TEST_P(TrainerExport, FirmwarePolicyMatchesTrainerForward) {
  Rng rng(21);
  const auto hp = *at::make_preset("paper", GetParam());
  at::Agent<float> ag(GetParam(), hp, rng);
  // Perturb biases away from zero so that every tensor matters.
  for (auto& v : ag.params()) v += static_cast<float>(rng.uniform(-0.05, 0.05));
  const std::vector<std::uint8_t> blob = at::export_f32_blob(ag, {7, 3, "test"});
  auto policy = std::make_unique<fw::Policy>();
  ASSERT_EQ(policy->load(blob), fw::BlobError::kOk);
  EXPECT_EQ(policy->info().seed, 7u);
  EXPECT_EQ(policy->info().episodes, 3u);
  at::Workspace<float> w;
  at::Mat<float> x;
  for (int i = 0; i < 50; ++i) {
    const fw::ObsWindow win = random_window(rng);
    at::windows_to_matrix(&win, 1, ag.steps(), x);
    const float mine = ag.act(x, w)(0, 0);
    EXPECT_NEAR(policy->act(win), mine, 1e-5f);
  }
}

INSTANTIATE_TEST_SUITE_P(Algos, TrainerExport,
                         ::testing::Values(arcpilot::arch::Algorithm::kArc, arcpilot::arch::Algorithm::kDdpg),
                         [](const ::testing::TestParamInfo<arcpilot::arch::Algorithm>& pi) {
                           return std::string(arcpilot::arch::algorithm_name(pi.param));
                         });

TEST(TrainerDeterminism, SameSeedGivesByteIdenticalBlob) {
  auto hp = *at::make_preset("paper", arcpilot::arch::Algorithm::kArc);
  hp.max_ticks = 60;
  auto run = [&](std::uint64_t seed) {
    at::Trainer t(hp, seed);
    for (int i = 0; i < 2; ++i) t.run_episode();
    EXPECT_GT(t.updates(), 0u);
    return at::export_f32_blob(t.agent(), {seed, t.episodes_done(), "det"});
  };
  const auto a = run(5);
  const auto b = run(5);
  const auto c = run(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// Tracking training (SPEC §3 `tracking`): a capture neither ends the flight nor
// stops the bootstrap, and earns the stay reward in place of the capture term.
TEST(TrainerTickEnd, OnlyACollisionEndsATrackingFlight) {
  using arcpilot::world::Outcome;
  arcpilot::world::RewardTerms r;
  r.los = 0.5;
  r.action = -0.25;
  const auto with_terminal = [&](double k) {
    arcpilot::world::RewardTerms t = r;
    t.terminal = k;
    t.total = t.los + t.action + k;
    return t;
  };
  struct Case {
    Outcome out;
    double terminal;
    bool done_capture, done_tracking, near;
    double reward_tracking;
  };
  const Case cases[] = {
      {Outcome::kRunning, 0, false, false, false, 0.25},
      {Outcome::kCapture, 100, true, false, true, 7.25},
      {Outcome::kCollision, -100, true, true, false, -99.75},
  };
  for (const Case& c : cases) {
    const auto terms = with_terminal(c.terminal);
    const at::TickEnd a = at::tick_end({false, 7, false}, c.out, terms, 0.3);
    const at::TickEnd b = at::tick_end({true, 7, false}, c.out, terms, 0.3);
    const auto name = arcpilot::world::outcome_name(c.out);
    EXPECT_EQ(a.done, c.done_capture) << name;
    EXPECT_EQ(b.done, c.done_tracking) << name;
    EXPECT_EQ(a.near, c.near) << name;
    EXPECT_EQ(b.near, c.near) << name;
    EXPECT_DOUBLE_EQ(a.reward, terms.total) << name;
    EXPECT_DOUBLE_EQ(b.reward, c.reward_tracking) << name;
  }
  // The default stay reward is the capture term itself: SPEC §2's reward unchanged.
  const auto hp = *at::make_preset("paper", arcpilot::arch::Algorithm::kArc);
  const auto captured = with_terminal(arcpilot::world::kTerminalK);
  EXPECT_DOUBLE_EQ(at::tick_end(at::stay_rule(hp, 0), Outcome::kCapture, captured, 0.3).reward, captured.total);
  // Tangent: nothing for flying at the target or away, the whole stay reward across.
  const at::StayRule tangent{true, 8, true};
  EXPECT_NEAR(at::tick_end(tangent, Outcome::kCapture, captured, 0).reward, 0.25, 1e-12);
  EXPECT_NEAR(at::tick_end(tangent, Outcome::kCapture, captured, -3.14159265358979).reward, 0.25, 1e-9);
  EXPECT_NEAR(at::tick_end(tangent, Outcome::kCapture, captured, 1.57079632679490).reward, 8.25, 1e-12);
  EXPECT_NEAR(at::tick_end(tangent, Outcome::kCapture, captured, -0.5235987755983).reward, 0.25 + 2, 1e-12);
  EXPECT_DOUBLE_EQ(at::tick_end(tangent, Outcome::kRunning, with_terminal(0), 1.0).reward, 0.25);
  // The crash reward replaces -k in tracking episodes only.
  const auto crashed = with_terminal(-arcpilot::world::kTerminalK);
  const at::StayRule harsh{true, 8, true, -400};
  EXPECT_DOUBLE_EQ(at::tick_end(harsh, Outcome::kCollision, crashed, 0).reward, -399.75);
  EXPECT_TRUE(at::tick_end(harsh, Outcome::kCollision, crashed, 0).done);
  EXPECT_DOUBLE_EQ(at::tick_end({false, 8, true, -400}, Outcome::kCollision, crashed, 0).reward, crashed.total);
  // The action weight rescales the action term (r.action = alpha * 25 here).
  const at::StayRule smooth{true, 8, false, -100, -0.5};
  EXPECT_NEAR(at::tick_end(smooth, Outcome::kRunning, with_terminal(0), 0).reward, 0.5 - 12.5, 1e-12);
  EXPECT_DOUBLE_EQ(at::tick_end({false, 8, false, -100, -0.5}, Outcome::kRunning, with_terminal(0), 0).reward, 0.25);
}

TEST(TrainerTickEnd, TheCaptureCurriculumTracksFromItsEpisodeOn) {
  auto hp = *at::make_preset("paper", arcpilot::arch::Algorithm::kArc);
  EXPECT_FALSE(at::stay_rule(hp, 0).tracking);
  hp.mode = arcpilot::sil::EvalMode::kTracking;
  EXPECT_TRUE(at::stay_rule(hp, 0).tracking);
  hp.track_from = 300;
  EXPECT_FALSE(at::stay_rule(hp, 299).tracking);
  EXPECT_TRUE(at::stay_rule(hp, 300).tracking);
  hp.mode = arcpilot::sil::EvalMode::kCapture;
  EXPECT_FALSE(at::stay_rule(hp, 300).tracking);
}

TEST(TrainerTracking, NearStartsAreWithinCaptureDistanceAndClear) {
  const auto layout = arcpilot::world::resolve_scenario("env3");
  const arcpilot::world::Vec2 t = layout.target.start;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const auto s = at::near_start(layout, t, seed);
    EXPECT_LE(std::hypot(s.x - t.x, s.y - t.y), arcpilot::world::kDMin2) << seed;
    arcpilot::world::Layout any_distance = layout;
    any_distance.start_rule.min_target_distance = 0;
    EXPECT_TRUE(arcpilot::world::start_allowed(any_distance, s)) << seed;
  }
}

// In tracking mode no UAV's flight ends at a capture, and the log says which captured.
TEST(TrainerTracking, FlightsEndOnlyByCollisionOrTheTickLimit) {
  auto hp = *at::make_preset("paper", arcpilot::arch::Algorithm::kArc);
  hp.mode = arcpilot::sil::EvalMode::kTracking;
  hp.max_ticks = 120;
  at::Trainer t(hp, 3);
  for (int i = 0; i < 3; ++i) {
    const at::EpisodeLog log = t.run_episode();
    std::uint32_t near = 0;
    for (const auto& u : log.uavs) {
      EXPECT_TRUE(u.outcome == arcpilot::world::Outcome::kCollision || u.outcome == arcpilot::world::Outcome::kTimeout)
          << arcpilot::world::outcome_name(u.outcome);
      EXPECT_LE(u.near_ticks, u.steps);
      EXPECT_EQ(u.captured, u.near_ticks > 0);
      if (u.outcome == arcpilot::world::Outcome::kTimeout) {
        EXPECT_EQ(u.steps, log.ticks);
      }
      near += u.near_ticks;
    }
    EXPECT_EQ(log.near_ticks(), near);
  }
}

TEST(TrainerReplay, SamplesStoredTransitions) {
  at::Replay r(3);
  Rng rng(1);
  fw::ObsWindow w{}, n{};
  for (int k = 0; k < 5; ++k) {
    for (std::size_t t = 0; t < w.size(); ++t) w[t].fill(static_cast<float>(k * 10 + static_cast<int>(t)));
    n = w;
    n[4].fill(static_cast<float>(k * 10 + 5));
    r.add(w, static_cast<float>(k), static_cast<float>(-k), n, k % 2 == 0);
  }
  EXPECT_EQ(r.size(), 3u);  // capacity: transitions 2, 3, 4 remain
  at::Batch<float> b;
  b.resize(12, 5, 16);
  r.sample(rng, 5, b);
  for (Eigen::Index j = 0; j < 16; ++j) {
    const float k = b.a(0, j);
    EXPECT_GE(k, 2.0f);
    EXPECT_EQ(b.r(0, j), -k);
    EXPECT_EQ(b.done(0, j), static_cast<int>(k) % 2 == 0 ? 1.0f : 0.0f);
    EXPECT_EQ(b.x(0, 4 * 16 + j), k * 10 + 4);  // newest observation of the window
    EXPECT_EQ(b.xn(0, 4 * 16 + j), k * 10 + 5);
    EXPECT_EQ(b.x(3, 0 * 16 + j), k * 10 + 0);  // oldest
  }
  at::Batch<float> d;
  d.resize(12, 1, 4);
  r.sample(rng, 1, d);  // DDPG: the newest observation only
  for (Eigen::Index j = 0; j < 4; ++j) EXPECT_EQ(d.x(0, j), d.a(0, j) * 10 + 4);
}

TEST(TrainerStats, WilsonIntervalKnownValues) {
  // 918 of 1000: the interval is asymmetric around 0.918.
  const auto [lo, hi] = arcpilot::sil::wilson_interval(918, 1000);
  EXPECT_NEAR(lo, 0.89935, 1e-4);
  EXPECT_NEAR(hi, 0.93345, 1e-4);
  const auto [z0, z1] = arcpilot::sil::wilson_interval(0, 10);
  EXPECT_EQ(z0, 0.0);
  EXPECT_NEAR(z1, 0.27753, 1e-4);
  EXPECT_EQ(arcpilot::sil::wilson_interval(0, 0), (std::pair<double, double>{0.0, 1.0}));
}

TEST(TrainerEval, CountsAddUpAndRepeat) {
  Rng rng(4);
  const auto hp = *at::make_preset("paper", arcpilot::arch::Algorithm::kArc);
  at::Agent<float> ag(arcpilot::arch::Algorithm::kArc, hp, rng);
  const std::vector<std::uint8_t> blob = at::export_f32_blob(ag, {1, 0, "eval"});
  const arcpilot::world::Layout layout = arcpilot::world::resolve_scenario("env2");
  at::EvalOptions opt;
  opt.episodes = 20;
  opt.seed = 3;
  std::ostringstream csv;
  opt.trajectories = &csv;
  opt.trajectory_episodes = 2;
  const arcpilot::sil::Summary a = at::evaluate(blob, layout, opt).summary;
  EXPECT_EQ(a.episodes, 20u);
  EXPECT_EQ(a.successes + a.collisions + a.timeouts, 20u);
  EXPECT_GT(a.ticks, 20u);
  // Rows carry the header's column count.
  std::istringstream rows(csv.str());
  std::string line;
  std::size_t n = 0;
  const std::string header = arcpilot::sil::trajectory_header();
  const auto cols = std::count(header.begin(), header.end(), ',');
  while (std::getline(rows, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), cols);
    ++n;
  }
  EXPECT_GT(n, 1u);
  opt.trajectories = nullptr;
  const arcpilot::sil::Summary b = at::evaluate(blob, layout, opt).summary;
  EXPECT_EQ(a.successes, b.successes);
  EXPECT_EQ(a.ticks, b.ticks);
  std::vector<std::uint8_t> bad = blob;
  bad[bad.size() / 2] ^= 1;  // CRC no longer matches
  EXPECT_THAT([&] { (void)at::evaluate(bad, layout, opt); },
              testing::ThrowsMessage<arcpilot::tools::Error>(testing::HasSubstr("blob rejected")));
}
