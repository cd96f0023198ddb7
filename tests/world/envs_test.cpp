#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/scenario.hpp"
#include "arcpilot/world/start.hpp"

namespace arcpilot::world {
namespace {

Layout env(const std::string& name) { return resolve_scenario(name); }

TEST(Envs, AllEightShipped) {
  const auto names = shipped_scenarios();
  for (int i = 1; i <= 8; ++i) {
    EXPECT_NE(std::find(names.begin(), names.end(), "env" + std::to_string(i)), names.end()) << i;
  }
}

TEST(Envs, SpecTable) {
  for (int i = 1; i <= 8; ++i) {
    const std::string name = "env" + std::to_string(i);
    SCOPED_TRACE(name);
    const Layout l = env(name);
    EXPECT_EQ(l.name, name);
    const std::size_t n = l.obstacle_count();
    const bool moving = i >= 4 && i <= 6;
    EXPECT_DOUBLE_EQ(l.target.speed, moving ? 0.8 : 0.0);
    switch (i) {
      case 1:
      case 4: EXPECT_EQ(n, 0u); break;
      case 2:
      case 5:
        EXPECT_GE(n, 1u);
        EXPECT_LE(n, 2u);
        break;
      case 3:
      case 6:
        EXPECT_GE(n, 10u);
        EXPECT_LE(n, 15u);
        EXPECT_FALSE(l.circles.empty());
        EXPECT_FALSE(l.polygons.empty());
        break;
      case 7:
        EXPECT_GE(n, 8u);
        EXPECT_LE(n, 12u);
        break;
      case 8:
        EXPECT_GE(n, 25u);
        EXPECT_LE(n, 35u);
        break;
    }
    if (i >= 7) {
      EXPECT_EQ(l.target.start, (Vec2{250, 250}));
    }
  }
}

TEST(Envs, CoverageOfEnv7AndEnv8) {
  const double c7 = coverage(env("env7"));
  EXPECT_GE(c7, 0.06);
  EXPECT_LE(c7, 0.10);
  const double c8 = coverage(env("env8"));
  EXPECT_GE(c8, 0.18);
  EXPECT_LE(c8, 0.27);
}

// Distance between two obstacles, from boundary samples of each to the other.
double gap(const Layout& l, std::size_t a, std::size_t b) {
  const auto samples = [&](std::size_t k) {
    std::vector<Vec2> pts;
    if (k < l.circles.size()) {
      const Circle& c = l.circles[k];
      for (int s = 0; s < 256; ++s) {
        const double t = 2 * cfg::kPi * s / 256;
        pts.push_back(c.c + c.r * Vec2{std::cos(t), std::sin(t)});
      }
    } else {
      const Polygon& p = l.polygons[k - l.circles.size()];
      for (std::size_t i = 0; i < p.v.size(); ++i) {
        for (int s = 0; s < 64; ++s) pts.push_back(p.v[i] + (s / 64.0) * (p.v[(i + 1) % p.v.size()] - p.v[i]));
      }
    }
    return pts;
  };
  const auto dist_to = [&](Vec2 p, std::size_t k) {
    if (k < l.circles.size()) return std::max(0.0, norm(p - l.circles[k].c) - l.circles[k].r);
    return polygon_distance(l.polygons[k - l.circles.size()], p);
  };
  double best = 1e9;
  for (Vec2 p : samples(a)) best = std::min(best, dist_to(p, b));
  for (Vec2 p : samples(b)) best = std::min(best, dist_to(p, a));
  return best;
}

TEST(Envs, Env8HasNarrowPassages) {
  // Passable (wider than 2 d_min1) but narrower than one turn diameter.
  const Layout l = env("env8");
  int narrow = 0;
  for (std::size_t a = 0; a < l.obstacle_count(); ++a) {
    for (std::size_t b = a + 1; b < l.obstacle_count(); ++b) {
      const double g = gap(l, a, b);
      if (g > 2 * kDMin1 && g < 2 * turn_radius()) ++narrow;
    }
  }
  EXPECT_GE(narrow, 10);
}

TEST(Envs, TargetReachableAndStartsExist) {
  for (const std::string& name : shipped_scenarios()) {
    SCOPED_TRACE(name);
    const Layout l = env(name);
    EXPECT_TRUE(target_reachable(l));
    EXPECT_FALSE(inside_obstacle(l, l.target.start));
    for (std::uint64_t ep = 0; ep < 20; ++ep) EXPECT_TRUE(start_allowed(l, episode_start(l, l.seed, ep)));
  }
}

TEST(Envs, MovingTargetsStayFree) {
  for (const char* name : {"env4", "env5", "env6"}) {
    const Layout l = env(name);
    TargetState t = episode_target(l, l.seed, 0);
    for (int k = 0; k < 500; ++k) {
      t = step_target(l, t, cfg::kDt);
      ASSERT_FALSE(inside_obstacle(l, t.p)) << name;
    }
  }
}

}  // namespace
}  // namespace arcpilot::world
