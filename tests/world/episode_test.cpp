#include <gtest/gtest.h>

#include <cmath>

#include "arcpilot/world/episode.hpp"
#include "world_test_util.hpp"

namespace arcpilot::world {
namespace {

constexpr double kPi = cfg::kPi;

TEST(Outcome, CollisionCaptureAndPrecedence) {
  Layout l = test::empty_layout();
  l.circles.push_back({{300, 250}, 10});
  const Vec2 target{250, 250};
  EXPECT_EQ(step_outcome(l, {100, 100}, {103, 100}, target), Outcome::kRunning);
  EXPECT_EQ(step_outcome(l, {229, 250}, {229, 250}, target), Outcome::kRunning);  // d0 = 21
  // Exactly d_min2 captures; exactly d_min1 collides.
  EXPECT_EQ(step_outcome(l, {100, 100}, {270, 250}, target), Outcome::kCapture);
  EXPECT_EQ(step_outcome(l, {285, 250}, {288, 250}, target), Outcome::kCollision);
  EXPECT_EQ(step_outcome(l, {285, 250}, {287.99, 250}, target), Outcome::kRunning);
  // Close to both: collision wins.
  Layout n = test::empty_layout();
  n.circles.push_back({{265, 250}, 3});
  EXPECT_EQ(step_outcome(n, {255, 250}, {260, 250}, target), Outcome::kCollision);
  // Walls.
  EXPECT_EQ(step_outcome(l, {4, 100}, {2, 100}, target), Outcome::kCollision);
  EXPECT_EQ(step_outcome(l, {4, 100}, {2.01, 100}, target), Outcome::kRunning);
  // Timeout only when nothing else happened.
  EXPECT_EQ(step_outcome(l, {100, 100}, {103, 100}, target, 499), Outcome::kRunning);
  EXPECT_EQ(step_outcome(l, {100, 100}, {103, 100}, target, 500), Outcome::kTimeout);
  EXPECT_EQ(step_outcome(l, {100, 100}, {270, 250}, target, 500), Outcome::kCapture);
  EXPECT_EQ(outcome_name(Outcome::kCollision), "collision");
}

Sensors uniform_ranges(double d, double chi) {
  Sensors s;
  s.ranges.fill(d);
  s.chi = chi;
  return s;
}

TEST(Reward, TermsByHand) {
  // Nothing in range, flying at the target, capture, action change 1.
  const RewardTerms a = reward(uniform_ranges(50, 0.7), 0.7, Outcome::kCapture, 0.5, -0.5);
  EXPECT_NEAR(a.los, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(a.obstacle, 0);
  EXPECT_DOUBLE_EQ(a.terminal, 100);
  EXPECT_NEAR(a.action, -0.01, 1e-15);
  EXPECT_NEAR(a.total, kPi / 2 + 100 - 0.01, 1e-12);

  // All rays at 10 m: w = 1/10 - 1/50 = 0.08 each; the sines cancel, the cosines
  // sum to 1 + 2 (cos pi/8 + cos pi/4 + cos 3pi/8).
  const double sum_cos = 1 + 2 * (0.9238795325112867 + 0.7071067811865476 + 0.3826834323650898);
  const RewardTerms b = reward(uniform_ranges(10, 0), 3 * kPi / 4, Outcome::kCollision, 0.2, 0.2);
  EXPECT_NEAR(b.obstacle, -0.1 * std::pow(0.08 * sum_cos, 2), 1e-12);
  EXPECT_NEAR(b.los, kPi / 2 - 3 * kPi / 4, 1e-12);
  EXPECT_DOUBLE_EQ(b.terminal, -100);
  EXPECT_DOUBLE_EQ(b.action, 0);

  // One ray (i = 4, ahead) below d_min1 counts as d_min1: w = 1/2 - 1/50 = 0.48.
  Sensors c = uniform_ranges(50, 0);
  c.ranges[4] = 1.0;
  const RewardTerms rc = reward(c, 0, Outcome::kRunning, 0, 0);
  EXPECT_NEAR(rc.obstacle, -0.1 * 0.48 * 0.48, 1e-12);
  EXPECT_DOUBLE_EQ(rc.terminal, 0);
  // A single ray at -90 degrees (i = 0): all of w in the sine sum.
  Sensors d = uniform_ranges(50, 0);
  d.ranges[0] = 25;
  EXPECT_NEAR(reward(d, 0, Outcome::kTimeout, 0, 0).obstacle, -0.1 * 0.02 * 0.02, 1e-15);

  // LOS uses the wrapped difference: chi = 3, psi = -3 -> 6 - 2 pi.
  const RewardTerms e = reward(uniform_ranges(50, 3), -3, Outcome::kRunning, 0, 0);
  EXPECT_NEAR(e.los, kPi / 2 - (2 * kPi - 6), 1e-12);
}

}  // namespace
}  // namespace arcpilot::world
