#include <gtest/gtest.h>

#include <cmath>

#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/scenario.hpp"
#include "arcpilot/world/start.hpp"
#include "world_test_util.hpp"

namespace arcpilot::world {
namespace {

// rho = 0.5 V dt cot(a_max / 2) with V = 3, dt = 1, a_max = pi / 20.
constexpr double kRho = 19.0593;

Layout env(const char* name) { return resolve_scenario(name); }

TEST(Start, TurnRadiusMatchesEq17) { EXPECT_NEAR(turn_radius(), kRho, 1e-4); }

// SPEC's rule, re-derived here from its words rather than from start_allowed.
void expect_rule(const Layout& l, const UavState& s) {
  const Vec2 p{s.x, s.y};
  EXPECT_GE(clearance(l, p), 10.0);
  EXPECT_GE(norm(p - l.target.start), 100.0);
  const Vec2 left{-std::sin(s.psi), std::cos(s.psi)};
  const double need = kRho + 2.0 + 1.0;
  EXPECT_TRUE(clearance(l, p + kRho * left) >= need - 1e-3 || clearance(l, p - kRho * left) >= need - 1e-3);
  EXPECT_GT(s.psi, -cfg::kPi);
  EXPECT_LE(s.psi, cfg::kPi);
}

TEST(Start, RuleHoldsOnAThousandDraws) {
  for (const char* name : {"env8", "env3"}) {
    const Layout l = env(name);
    for (std::uint64_t ep = 0; ep < 1000; ++ep) expect_rule(l, episode_start(l, 11, ep, 0));
  }
}

TEST(Start, FullTurnFromAStartKeepsAGuaranteedClearance) {
  // The discrete loop (eq. 14 at +-a_max) has its vertices on a circle of radius
  // R = 0.5 V dt / sin(a_max / 2) whose centre is 0.5 V dt from the rule's centre,
  // so every vertex keeps clearance >= rho + 3 - R - 1.5 (about 1.44 m) and never
  // leaves the arena.
  const double R = 1.5 / std::sin(cfg::kActionMax / 2);
  const double guaranteed = kRho + 3.0 - R - 1.5;
  const Layout l = env("env8");
  for (std::uint64_t ep = 0; ep < 200; ++ep) {
    const UavState s0 = episode_start(l, 5, ep);
    const Vec2 left{-std::sin(s0.psi), std::cos(s0.psi)};
    const Vec2 p0{s0.x, s0.y};
    const double dir = clearance(l, p0 + turn_radius() * left) >= turn_radius() + 3.0 ? 1.0 : -1.0;
    UavState s = s0;
    for (int k = 0; k < 40; ++k) {
      s = kinematic_step(s, dir * cfg::kActionMax);
      ASSERT_GE(clearance(l, {s.x, s.y}), guaranteed) << "episode " << ep << " tick " << k;
    }
  }
}

TEST(Start, RegionIsHonoured) {
  Layout l = test::empty_layout();
  l.start_rule.region_min = {20, 300};
  l.start_rule.region_max = {150, 480};
  for (std::uint64_t ep = 0; ep < 300; ++ep) {
    const UavState s = episode_start(l, 1, ep);
    EXPECT_GE(s.x, 20);
    EXPECT_LE(s.x, 150);
    EXPECT_GE(s.y, 300);
    EXPECT_LE(s.y, 480);
  }
}

TEST(Start, SameSeedSameStarts) {
  const Layout l = env("env7");
  for (std::uint64_t ep = 0; ep < 50; ++ep) {
    const UavState a = episode_start(l, 3, ep, 2);
    const UavState b = episode_start(l, 3, ep, 2);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.psi, b.psi);
  }
  const UavState base = episode_start(l, 3, 7, 0);
  const UavState other_uav = episode_start(l, 3, 7, 1);
  const UavState other_ep = episode_start(l, 3, 8, 0);
  const UavState other_seed = episode_start(l, 4, 7, 0);
  EXPECT_NE(base.x, other_uav.x);
  EXPECT_NE(base.x, other_ep.x);
  EXPECT_NE(base.x, other_seed.x);
  // sample_start is the same draw from the same generator state.
  Rng r1(99), r2(99);
  EXPECT_EQ(sample_start(l, r1).x, sample_start(l, r2).x);
}

TEST(Start, EpisodeTargetHeading) {
  Layout l = test::empty_layout();
  l.target.speed = kTargetSpeed;
  l.target.heading = 1.25;
  EXPECT_DOUBLE_EQ(episode_target(l, 1, 0).heading, 1.25);
  EXPECT_DOUBLE_EQ(episode_target(l, 1, 0).speed, kTargetSpeed);
  l.target.random_heading = true;
  const double h0 = episode_target(l, 1, 0).heading;
  EXPECT_EQ(h0, episode_target(l, 1, 0).heading);
  EXPECT_NE(h0, episode_target(l, 1, 1).heading);
  EXPECT_GT(h0, -cfg::kPi);
  EXPECT_LE(h0, cfg::kPi);
  EXPECT_EQ(episode_target(l, 1, 0).p, l.target.start);
}

TEST(Start, ImpossibleRuleFailsClearly) {
  Layout l = test::empty_layout();
  l.name = "walled";
  l.start_rule.min_target_distance = 1000;  // farther than the arena allows
  Rng rng(1);
  try {
    (void)sample_start(l, rng);
    FAIL() << "expected an error";
  } catch (const tools::Error& e) {
    EXPECT_NE(std::string(e.what()).find("layout 'walled': no start state"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace arcpilot::world
