#include <gtest/gtest.h>

#include <cmath>

#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/kinematics.hpp"
#include "arcpilot/world/scenario.hpp"
#include "arcpilot/world/sensors.hpp"
#include "arcpilot/world/target.hpp"
#include "world_test_util.hpp"

namespace arcpilot::world {
namespace {

constexpr double kPi = cfg::kPi;

TEST(WrapAngle, HalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(wrap_angle(0.3), 0.3);
}

TEST(Kinematics, Eq14ByHand) {
  // psi = 0.3 + 0.1 = 0.4; the move uses the new heading: 3 m along 0.4 rad.
  const UavState s = kinematic_step({100, 100, 0.3}, 0.1);
  EXPECT_DOUBLE_EQ(s.psi, 0.4);
  EXPECT_NEAR(s.x, 100 + 3 * 0.921060994002885, 1e-12);  // cos 0.4
  EXPECT_NEAR(s.y, 100 + 3 * 0.389418342308651, 1e-12);  // sin 0.4
  // Across +pi: pi - 0.05 + 0.1 wraps to -pi + 0.05.
  const UavState w = kinematic_step({10, 10, kPi - 0.05}, 0.1);
  EXPECT_NEAR(w.psi, -kPi + 0.05, 1e-12);
  EXPECT_NEAR(w.x, 10 - 3 * std::cos(0.05), 1e-12);
  EXPECT_NEAR(w.y, 10 - 3 * std::sin(0.05), 1e-12);
  // 40 full-left ticks turn through 2 pi and close the loop.
  UavState c{200, 200, 0};
  for (int i = 0; i < 40; ++i) c = kinematic_step(c, cfg::kActionMax);
  EXPECT_NEAR(c.x, 200, 1e-9);
  EXPECT_NEAR(c.y, 200, 1e-9);
}

TEST(Target, StationaryStays) {
  const Layout l = test::empty_layout();
  const TargetState t = step_target(l, {{100, 100}, 1.0, 0}, 1.0);
  EXPECT_DOUBLE_EQ(t.p.x, 100);
  EXPECT_DOUBLE_EQ(t.p.y, 100);
}

TEST(Target, StraightLine) {
  const Layout l = test::empty_layout();
  const TargetState t = step_target(l, {{100, 100}, kPi / 2, 0.8}, 1.0);
  EXPECT_NEAR(t.p.x, 100, 1e-12);
  EXPECT_NEAR(t.p.y, 100.8, 1e-12);
  EXPECT_NEAR(t.heading, kPi / 2, 1e-12);
}

TEST(Target, ReflectsOffWall) {
  const Layout l = test::empty_layout();
  // Head-on: 1 m to the wall and 1 m back.
  const TargetState a = step_target(l, {{499, 250}, 0, 2}, 1.0);
  EXPECT_NEAR(a.p.x, 499, 1e-5);
  EXPECT_NEAR(a.p.y, 250, 1e-12);
  EXPECT_NEAR(a.heading, kPi, 1e-12);
  // At 45 degrees: hits (500, 251), leaves at 135 degrees, ends at (499, 252).
  const TargetState b = step_target(l, {{499, 250}, kPi / 4, 2 * std::sqrt(2.0)}, 1.0);
  EXPECT_NEAR(b.p.x, 499, 1e-5);
  EXPECT_NEAR(b.p.y, 252, 1e-5);
  EXPECT_NEAR(b.heading, 3 * kPi / 4, 1e-12);
  // Into a corner: both components flip.
  const TargetState c = step_target(l, {{499, 499}, kPi / 4, 2 * std::sqrt(2.0)}, 1.0);
  EXPECT_NEAR(c.p.x, 499, 1e-5);
  EXPECT_NEAR(c.p.y, 499, 1e-5);
  EXPECT_NEAR(c.heading, -3 * kPi / 4, 1e-9);
}

TEST(Target, ReflectsOffObstacles) {
  Layout l = test::empty_layout();
  l.circles.push_back({{250, 250}, 10});
  // Head-on at x = 240 after 10 m, back 5 m.
  const TargetState a = step_target(l, {{230, 250}, 0, 15}, 1.0);
  EXPECT_NEAR(a.p.x, 235, 1e-5);
  EXPECT_NEAR(a.heading, kPi, 1e-12);
  // Oblique: the normal at the hit point is (-cos 30, sin 30), so heading 0
  // leaves at 120 degrees.
  const TargetState b = step_target(l, {{230, 255}, 0, 12}, 1.0);
  EXPECT_NEAR(b.heading, 2 * kPi / 3, 1e-9);
  const double hit_x = 250 - std::sqrt(75.0);
  const double rest = 12 - (hit_x - 230);
  EXPECT_NEAR(b.p.x, hit_x - 0.5 * rest, 1e-5);
  EXPECT_NEAR(b.p.y, 255 + std::sqrt(0.75) * rest, 1e-5);
  // Off a polygon edge: the slanted face x + y = 460 of a right triangle.
  Layout t = test::empty_layout();
  t.polygons.push_back(test::poly({{200, 200}, {260, 200}, {200, 260}}));
  const TargetState c = step_target(t, {{240, 230}, -kPi / 2, 30}, 1.0);  // hits (240, 220)
  EXPECT_NEAR(c.heading, 0, 1e-9);  // (0,-1) mirrored on normal (1,1)/sqrt2 -> (1, 0)
  EXPECT_NEAR(c.p.x, 260, 1e-5);
  EXPECT_NEAR(c.p.y, 220, 1e-5);
}

TEST(Target, NeverEntersAnObstacleOverLongRuns) {
  for (const char* env : {"env6", "env8"}) {
    const Layout layout = resolve_scenario(env);
    for (double h0 : {0.1, 1.3, 2.9, -2.2}) {
      TargetState s{layout.target.start, h0, 5.0};  // fast, to meet many surfaces
      for (int i = 0; i < 5000; ++i) {
        s = step_target(layout, s, 1.0);
        ASSERT_FALSE(inside_obstacle(layout, s.p)) << env << " tick " << i;
        ASSERT_GT(clearance(layout, s.p) + 1e-9, 0) << env;
        ASSERT_TRUE(s.p.x > 0 && s.p.x < 500 && s.p.y > 0 && s.p.y < 500) << env << " tick " << i;
      }
    }
  }
}

TEST(Sensors, RaysDistanceAndBearing) {
  const Layout l = test::empty_layout();
  const Sensors s = sense(l, {480, 250, 0}, {480, 300});
  EXPECT_NEAR(s.ranges[4], 20, 1e-9);                   // ahead: the wall at x = 500
  EXPECT_NEAR(s.ranges[2], 20 * std::sqrt(2.0), 1e-9);  // -45 degrees
  EXPECT_DOUBLE_EQ(s.ranges[0], cfg::kRayRange);        // -90 degrees: 250 m away
  EXPECT_NEAR(s.ranges[8], cfg::kRayRange, 1e-12);
  EXPECT_NEAR(s.d0, 50, 1e-12);
  EXPECT_NEAR(s.chi, kPi / 2, 1e-12);
  // Bearing straight behind is +pi, never -pi.
  const Sensors b = sense(l, {300, 250, 0}, {200, 250});
  EXPECT_DOUBLE_EQ(b.chi, kPi);
  // Rays turn with the heading: facing +y near the top wall.
  const Sensors u = sense(l, {250, 490, kPi / 2}, {0, 0});
  EXPECT_NEAR(u.ranges[4], 10, 1e-9);
}

}  // namespace
}  // namespace arcpilot::world
