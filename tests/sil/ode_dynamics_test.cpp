#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/sil/kinematic_dynamics.hpp"
#include "arcpilot/sil/ode_dynamics.hpp"
#include "arcpilot/world/world.hpp"

namespace arcpilot::sil {
namespace {

using world::Vec2;

world::Layout load(const std::string& name) { return world::resolve_scenario(name); }

// ODE's ray geoms must read what the world model's analytic casts read, to within
// half of the CAN range field's 1 mm resolution (the firmware cannot tell them
// apart). ODE's trimesh collider works in float32, and a grazing ray stretches
// its rounding along the ray, so the difference is not at double precision.
constexpr double kRayTolerance = 0.5e-3;

TEST(OdeDynamics, RaysMatchAnalyticCastsOnShippedLayouts) {
  fw::FlightParams params;
  for (const char* name : {"env3", "env6", "env7", "env8"}) {
    const world::Layout layout = load(name);
    OdeDynamics ode(layout, params);
    tools::Rng rng(7);
    int hits = 0;
    for (int k = 0; k < 400; ++k) {
      const world::UavState s = world::sample_start(layout, rng);
      for (std::size_t i = 0; i < arch::kRays; ++i) {
        const double ang = s.psi + cfg::ray_angle(i);
        const double a = world::cast_ray(layout, {s.x, s.y}, ang, cfg::kRayRange);
        const double o = ode.cast_ray({s.x, s.y}, ang, cfg::kRayRange);
        ASSERT_NEAR(o, a, kRayTolerance) << name << " start " << k << " ray " << i << " at (" << s.x << ", " << s.y
                                         << ")";
        hits += a < cfg::kRayRange;
      }
    }
    EXPECT_GT(hits, 50) << name << ": the comparison must include real hits";
  }
}

TEST(OdeDynamics, StraightFlightHoldsSpeedAndHeading) {
  world::Layout empty;
  fw::FlightParams params;
  OdeDynamics ode(empty, params);
  ode.reset({100, 100, 0.3});
  std::vector<Vec2> path;
  for (int t = 0; t < 10; ++t) ode.step(0.0, path);
  const auto s = ode.state();
  EXPECT_NEAR(s.psi, 0.3, 1e-9);
  EXPECT_NEAR(ode.speed(), cfg::kSpeed, 1e-9);
  EXPECT_NEAR(s.x, 100 + 30 * std::cos(0.3), 1e-6);
  EXPECT_NEAR(s.y, 100 + 30 * std::sin(0.3), 1e-6);
  EXPECT_EQ(path.size(), 50u);  // 20 ms physics steps in a 1 s tick
}

// A NaN command is a lost airframe (a non-finite state, judged a collision), and ODE
// never sees it: the body flies on after the next reset.
TEST(OdeDynamics, NonFiniteCommandIsLostFlightNotAnOdeAbort) {
  world::Layout empty;
  OdeDynamics ode(empty, fw::FlightParams{});
  ode.reset({100, 100, 0.0});
  std::vector<Vec2> path;
  const auto lost = ode.step(std::numeric_limits<double>::quiet_NaN(), path);
  EXPECT_FALSE(std::isfinite(lost.x));
  ASSERT_EQ(path.size(), 1u);
  EXPECT_FALSE(std::isfinite(path[0].x));
  ode.reset({100, 100, 0.0});
  const auto s = ode.step(0.0, path);
  EXPECT_NEAR(s.x, 103.0, 1e-6);
}

// A full-rate turn: ODE and eq. 14 agree on the heading change per tick to first
// order (a_lat dt / V vs 2 atan(a_lat dt / 2V)), and the circle's radius is V^2/a_lat.
TEST(OdeDynamics, TurnMatchesLateralAcceleration) {
  world::Layout empty;
  fw::FlightParams params;
  OdeDynamics ode(empty, params);
  const double a_lat = 0.4;
  ode.reset({250, 250, 0});
  std::vector<Vec2> path;
  ode.step(a_lat, path);
  const double kin = fw::heading_change_from_lat_acc(static_cast<float>(a_lat), params);
  EXPECT_NEAR(ode.state().psi, a_lat * 1.0 / 3.0, 2e-3);
  EXPECT_NEAR(ode.state().psi, kin, 2e-3);
  EXPECT_NEAR(ode.speed(), 3.0, 1e-2);
  // After a quarter turn the UAV sits at the circle of radius V^2/a_lat.
  const double r = 9.0 / a_lat;
  for (int t = 1; t < 100; ++t) ode.step(a_lat, path);
  const auto s = ode.state();
  const Vec2 centre{250, 250 + r};
  EXPECT_NEAR(world::norm(Vec2{s.x, s.y} - centre), r, 0.05 * r);
}

TEST(OdeDynamics, SameInputsSameTrajectory) {
  const world::Layout layout = load("env8");
  fw::FlightParams params;
  auto run = [&] {
    OdeDynamics ode(layout, params);
    ode.reset({60, 60, 0.7});
    std::vector<Vec2> path;
    std::vector<double> out;
    for (int t = 0; t < 50; ++t) {
      const world::UavState s = ode.step(0.3 * std::sin(t * 0.2), path);
      out.push_back(s.x);
      out.push_back(s.y);
      out.push_back(s.psi);
    }
    return out;
  };
  EXPECT_EQ(run(), run());
}

TEST(KinematicDynamics, IsEquationFourteenThroughTheFirmwareInverse) {
  world::Layout empty;
  fw::FlightParams params;
  KinematicDynamics kin(empty, params);
  kin.reset({10, 20, 0.5});
  std::vector<Vec2> path;
  const double a_lat = fw::lat_acc_from_action(1.0f, params);
  const auto s = kin.step(a_lat, path);
  const double a = cfg::kActionMax;
  EXPECT_NEAR(s.psi, 0.5 + a, 1e-6);
  EXPECT_NEAR(s.x, 10 + 3 * std::cos(0.5 + a), 1e-5);
  EXPECT_NEAR(s.y, 20 + 3 * std::sin(0.5 + a), 1e-5);
  ASSERT_EQ(path.size(), 1u);
}

}  // namespace
}  // namespace arcpilot::sil
