#include <gtest/gtest.h>

#include <algorithm>

#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/scenario.hpp"
#include "arcpilot/world/start.hpp"
#include "world_test_util.hpp"

namespace arcpilot::world {
namespace {

using test::rect;

struct Counts {
  std::size_t lo, hi;
};
Counts counts(Family f) {
  switch (f) {
    case Family::kNone: return {0, 0};
    case Family::kSimple: return {1, 2};
    case Family::kComplex: return {10, 15};
    case Family::kSparse: return {8, 12};
    case Family::kDense: return {25, 35};
  }
  return {0, 0};
}

TEST(Generator, EveryFamilyKeepsItsPromises) {
  for (Family f : kAllFamilies) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(family_name(f)) + " seed " + std::to_string(seed));
      Rng rng(seed);
      const Layout l = generate_layout(f, seed % 2 == 0, rng);
      EXPECT_GE(l.obstacle_count(), counts(f).lo);
      EXPECT_LE(l.obstacle_count(), counts(f).hi);
      EXPECT_GE(obstacle_distance(l, l.target.start), kTargetKeepOut);
      EXPECT_TRUE(target_reachable(l));
      if (f == Family::kSparse || f == Family::kDense) {
        EXPECT_EQ(l.target.start, (Vec2{250, 250}));
      }
      const double cov = coverage(l);
      if (f == Family::kSparse) {
        EXPECT_GE(cov, 0.06);
        EXPECT_LE(cov, 0.10);
      }
      if (f == Family::kDense) {
        EXPECT_GE(cov, 0.20);
        EXPECT_LE(cov, 0.25);
      }
      EXPECT_EQ(l.target.speed > 0, seed % 2 == 0);
      if (l.target.speed > 0) {
        EXPECT_DOUBLE_EQ(l.target.speed, kTargetSpeed);
        EXPECT_TRUE(l.target.random_heading);
      }
      if (f == Family::kSimple) {
        // Obstacles sit between the start box and the target.
        const StartRule& r = l.start_rule;
        const Vec2 box{(r.region_min.x + r.region_max.x) / 2, (r.region_min.y + r.region_max.y) / 2};
        const double span = norm(l.target.start - box);
        for (const Circle& c : l.circles) {
          EXPECT_LT(norm(c.c - box), span);
          EXPECT_LT(norm(c.c - l.target.start), span);
        }
      }
      // A generated layout is a valid scenario file and reads back the same.
      const std::string text = scenario_to_toml(l);
      EXPECT_EQ(scenario_to_toml(load_scenario_text(text, "generated")), text);
      (void)episode_start(l, seed, 0);  // starts exist
    }
  }
}

TEST(Generator, SameSeedSameLayout) {
  for (Family f : kAllFamilies) {
    Rng a(77), b(77), c(78);
    const std::string la = scenario_to_toml(generate_layout(f, true, a));
    EXPECT_EQ(la, scenario_to_toml(generate_layout(f, true, b)));
    EXPECT_NE(la, scenario_to_toml(generate_layout(f, true, c)));
  }
  Rng x(5), y(5);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(scenario_to_toml(random_training_layout(x)), scenario_to_toml(random_training_layout(y)));
}

TEST(Generator, RandomTrainingLayoutsCoverEveryFamily) {
  Rng rng(9);
  int moving = 0;
  std::size_t max_obstacles = 0, min_obstacles = 1000;
  for (int i = 0; i < 40; ++i) {
    const Layout l = random_training_layout(rng);
    moving += l.target.speed > 0;
    max_obstacles = std::max(max_obstacles, l.obstacle_count());
    min_obstacles = std::min(min_obstacles, l.obstacle_count());
  }
  EXPECT_GT(moving, 5);
  EXPECT_LT(moving, 35);
  EXPECT_EQ(min_obstacles, 0u);
  EXPECT_GE(max_obstacles, 25u);
  EXPECT_EQ(parse_family("dense"), Family::kDense);
  EXPECT_FALSE(parse_family("jungle").has_value());
}

TEST(Reachability, WalledInTargetIsNot) {
  Layout l = test::empty_layout();
  // A closed box around the target.
  l.polygons = {rect(200, 200, 300, 205), rect(200, 295, 300, 300), rect(200, 200, 205, 300), rect(295, 200, 300, 300)};
  EXPECT_FALSE(target_reachable(l));
  // A 10 m door opens it.
  l.polygons[1] = rect(200, 295, 245, 300);
  l.polygons.push_back(rect(255, 295, 300, 300));
  EXPECT_TRUE(target_reachable(l));
  // A 3 m slit is too narrow (cell centres there have clearance < 3 m).
  l.polygons.back() = rect(248, 295, 300, 300);
  EXPECT_FALSE(target_reachable(l));
}

TEST(Reachability, EnclosedStartPocketFails) {
  Layout l = test::empty_layout();
  // A closed box far from the target, large enough to hold start-eligible cells.
  l.polygons = {rect(20, 20, 120, 25), rect(20, 115, 120, 120), rect(20, 20, 25, 120), rect(115, 20, 120, 120)};
  EXPECT_FALSE(target_reachable(l));
  Layout open = test::empty_layout();
  EXPECT_TRUE(target_reachable(open));
}

}  // namespace
}  // namespace arcpilot::world
