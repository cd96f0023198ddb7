#include <gtest/gtest.h>

#include <cmath>

#include "arcpilot/world/episode.hpp"
#include "arcpilot/world/geometry.hpp"
#include "world_test_util.hpp"

namespace arcpilot::world {
namespace {

using test::empty_layout;
using test::rect;
constexpr double kPi = cfg::kPi;

TEST(RayCast, WallsAtKnownDistances) {
  const Layout l = empty_layout();
  EXPECT_DOUBLE_EQ(cast_ray(l, {100, 250}, 0, 1000), 400);
  EXPECT_NEAR(cast_ray(l, {100, 250}, kPi, 1000), 100, 1e-9);
  EXPECT_NEAR(cast_ray(l, {100, 250}, kPi / 2, 1000), 250, 1e-9);
  EXPECT_NEAR(cast_ray(l, {250, 250}, kPi / 4, 1000), 250 * std::sqrt(2.0), 1e-9);
  EXPECT_DOUBLE_EQ(cast_ray(l, {100, 250}, 0, 50), 50);    // nothing within range
  EXPECT_NEAR(cast_ray(l, {480, 250}, 0, 50), 20, 1e-12);  // wall within range
  EXPECT_DOUBLE_EQ(cast_ray(l, {0, 250}, 0, 50), 0);       // on the wall
  EXPECT_DOUBLE_EQ(cast_ray(l, {-1, 250}, 0, 50), 0);      // outside the arena
}

TEST(RayCast, Circle) {
  Layout l = empty_layout();
  l.circles.push_back({{200, 250}, 20});
  EXPECT_NEAR(cast_ray(l, {100, 250}, 0, 1000), 80, 1e-9);
  EXPECT_DOUBLE_EQ(cast_ray(l, {100, 250}, 0, 50), 50);
  // Off-centre hit: chord at height 12 -> entry at 200 - sqrt(400 - 144) = 184.
  EXPECT_NEAR(cast_ray(l, {100, 262}, 0, 1000), 84, 1e-9);
  EXPECT_DOUBLE_EQ(cast_ray(l, {200, 250}, 1.0, 50), 0);  // from inside
  EXPECT_DOUBLE_EQ(cast_ray(l, {220, 250}, 0, 50), 0);    // on the boundary
}

TEST(RayCast, GrazingCircleTouches) {
  Layout l = empty_layout();
  l.circles.push_back({{150, 110}, 10});  // tangent to y = 100 at x = 150
  EXPECT_DOUBLE_EQ(cast_ray(l, {100, 100}, 0, 100), 50);
  l.circles[0].r = 9.999;  // just misses
  EXPECT_DOUBLE_EQ(cast_ray(l, {100, 100}, 0, 100), 100);
}

TEST(RayCast, Polygon) {
  Layout l = empty_layout();
  l.polygons.push_back(rect(200, 240, 220, 260));
  EXPECT_NEAR(cast_ray(l, {100, 250}, 0, 1000), 100, 1e-9);
  EXPECT_NEAR(cast_ray(l, {300, 250}, kPi, 1000), 80, 1e-9);
  EXPECT_DOUBLE_EQ(cast_ray(l, {210, 250}, 0.3, 50), 0);  // from inside
  // Slanted edge x + y = 460 of a right triangle, ray along (-1, -1): 70 sqrt 2.
  Layout t = empty_layout();
  t.polygons.push_back(test::poly({{200, 200}, {260, 200}, {200, 260}}));
  EXPECT_NEAR(cast_ray(t, {300, 300}, -3 * kPi / 4, 1000), 70 * std::sqrt(2.0), 1e-9);
}

TEST(RayCast, GrazingPolygonEdgeAndVertex) {
  Layout l = empty_layout();
  l.polygons.push_back(rect(200, 200, 220, 220));
  // Along the top edge y = 220: touches at its first vertex.
  EXPECT_DOUBLE_EQ(cast_ray(l, {100, 220}, 0, 1000), 100);
  // Through the corner (200, 200) only, along (1, -1).
  const double k = std::sqrt(0.5);
  const RayHit h = cast_ray_hit(l, {100, 300}, {k, -k}, 1000);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, 100 * std::sqrt(2.0), 1e-9);
  // A hair to the left of the corner misses.
  EXPECT_FALSE(cast_ray_hit(l, {99.999, 300}, {k, -k}, 150).hit);
}

TEST(RayCast, NearestOfSeveral) {
  Layout l = empty_layout();
  l.circles.push_back({{300, 250}, 10});
  l.polygons.push_back(rect(150, 200, 160, 300));
  EXPECT_NEAR(cast_ray(l, {100, 250}, 0, 1000), 50, 1e-9);
  EXPECT_NEAR(cast_ray(l, {200, 250}, 0, 1000), 90, 1e-9);
}

TEST(Clearance, WallsCirclesPolygons) {
  Layout l = empty_layout();
  EXPECT_DOUBLE_EQ(clearance(l, {100, 100}), 100);
  EXPECT_DOUBLE_EQ(clearance(l, {3, 250}), 3);
  EXPECT_DOUBLE_EQ(clearance(l, {0, 250}), 0);
  EXPECT_DOUBLE_EQ(clearance(l, {600, 250}), 0);
  l.circles.push_back({{200, 250}, 20});
  l.polygons.push_back(rect(300, 300, 320, 320));
  EXPECT_NEAR(clearance(l, {150, 250}), 30, 1e-12);
  EXPECT_DOUBLE_EQ(clearance(l, {205, 250}), 0);                   // inside the circle
  EXPECT_NEAR(clearance(l, {330, 330}), std::sqrt(200.0), 1e-12);  // nearest is a corner
  EXPECT_NEAR(clearance(l, {310, 290}), 10, 1e-12);                // nearest is an edge
  EXPECT_DOUBLE_EQ(clearance(l, {310, 310}), 0);                   // inside the polygon
}

TEST(Segment, ThinObstacleCrossedWithinOneTick) {
  Layout l = empty_layout();
  l.polygons.push_back(rect(200, 100, 200.2, 400));  // a 20 cm wall
  // One 3 m tick from one side to the other.
  EXPECT_TRUE(segment_blocked(l, {198.5, 250}, {201.5, 250}));
  EXPECT_EQ(step_outcome(l, {198.5, 250}, {201.5, 250}, {10, 10}), Outcome::kCollision);
  // The segment test alone catches a crossing whose end points are both clear.
  ASSERT_GT(clearance(l, {195, 250}), kDMin1);
  ASSERT_GT(clearance(l, {205, 250}), kDMin1);
  EXPECT_TRUE(segment_blocked(l, {195, 250}, {205, 250}));
  EXPECT_FALSE(segment_blocked(l, {195, 250}, {195, 260}));
}

TEST(Segment, CirclesTouchingAndWalls) {
  Layout l = empty_layout();
  l.circles.push_back({{250, 260}, 10});
  EXPECT_TRUE(segment_blocked(l, {240, 250}, {260, 250}));  // tangent touches
  EXPECT_FALSE(segment_blocked(l, {240, 249.99}, {260, 249.99}));
  EXPECT_TRUE(segment_blocked(l, {250, 255}, {250, 256}));  // inside
  EXPECT_TRUE(segment_blocked(l, {1, 100}, {-1, 100}));     // leaves the arena
  EXPECT_TRUE(segment_blocked(l, {499, 100}, {500, 100}));  // touches the wall
  EXPECT_FALSE(segment_blocked(l, {100, 100}, {103, 100}));
}

TEST(Coverage, CircleSquaresAndOverlapCountedOnce) {
  Layout l = empty_layout();
  l.circles.push_back({{250, 250}, 50});
  EXPECT_NEAR(coverage(l), kPi * 2500 / 250000, 2e-4);
  Layout s = empty_layout();
  s.polygons.push_back(rect(100, 100, 200, 200));
  EXPECT_DOUBLE_EQ(coverage(s), 0.04);
  s.polygons.push_back(rect(100, 100, 200, 200));  // the same square again
  EXPECT_DOUBLE_EQ(coverage(s), 0.04);
  s.polygons.push_back(rect(150, 100, 250, 200));  // half overlapping
  EXPECT_DOUBLE_EQ(coverage(s), 0.06);
}

TEST(Polygon, NormaliseChecksAndOrientsCcw) {
  Polygon cw{{{0, 0}, {0, 10}, {10, 10}, {10, 0}}};
  EXPECT_EQ(normalise_polygon(cw), "");
  EXPECT_GT(polygon_area(cw), 0);
  Polygon bow{{{0, 0}, {10, 10}, {10, 0}, {0, 10}}};
  EXPECT_NE(normalise_polygon(bow).find("self-intersecting"), std::string::npos);
  Polygon dent{{{0, 0}, {10, 0}, {5, 2}, {10, 10}, {0, 10}}};
  EXPECT_NE(normalise_polygon(dent).find("non-convex"), std::string::npos);
  Polygon line{{{0, 0}, {5, 0}, {10, 0}, {5, 5}}};
  EXPECT_NE(normalise_polygon(line).find("collinear"), std::string::npos);
  Polygon two{{{0, 0}, {1, 1}}};
  EXPECT_NE(normalise_polygon(two).find("2 vertices"), std::string::npos);
}

}  // namespace
}  // namespace arcpilot::world
