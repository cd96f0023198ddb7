#include "arcpilot/fw/orbit_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/limiter.hpp"
#include "random_blob.hpp"
#include "random_sensors.hpp"

namespace fw = arcpilot::fw;
namespace cfg = arcpilot::cfg;

namespace {

constexpr double kPi = cfg::kPi;
constexpr double kR = 1.5 / 0.07845909572784494;  // V dt / (2 sin(a_max / 2)) = 19.1190 m

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// Eq. 14 around a target at `t` moving with `tv` (no obstacles), the tracker
// flying every tick; the sensor set is exact.
struct Flight {
  double x, y, psi;
  double tx = 0, ty = 0, tvx = 0, tvy = 0;
  std::uint32_t tick = 1;
  std::array<float, arcpilot::arch::kRays> ranges{};

  Flight(double x0, double y0, double psi0) : x(x0), y(y0), psi(psi0) { ranges.fill(50.0f); }
  fw::SensorSet sensors() const {
    fw::SensorSet s;
    s.tick = tick;
    s.psi_rad = static_cast<float>(psi);
    s.speed_mps = 3.0f;
    s.chi_rad = static_cast<float>(std::atan2(ty - y, tx - x));
    s.d0_m = static_cast<float>(d0());
    s.ranges_m = ranges;
    return s;
  }
  double d0() const { return std::hypot(tx - x, ty - y); }
  void fly(float a_n) {
    psi = wrap(psi + static_cast<double>(a_n) * kPi / 20);
    x += 3.0 * std::cos(psi);
    y += 3.0 * std::sin(psi);
    tx += tvx;
    ty += tvy;
    ++tick;
  }
  // The airframe the SIL's ODE body is: the limiter's a_lat held for the tick, a
  // constant-rate turn of 2 tan(a / 2) along an arc.
  void fly_arc(float a_n) {
    const double turn = 2.0 * std::tan(0.5 * static_cast<double>(a_n) * kPi / 20);
    if (std::fabs(turn) < 1e-12) {
      x += 3.0 * std::cos(psi);
      y += 3.0 * std::sin(psi);
    } else {
      const double r = 3.0 / turn;
      x += r * (std::sin(psi + turn) - std::sin(psi));
      y += r * (std::cos(psi) - std::cos(psi + turn));
    }
    psi = wrap(psi + turn);
    tx += tvx;
    ty += tvy;
    ++tick;
  }
};

// One tick as the controller runs it: observe, then act.
fw::TrackCommand tick(fw::OrbitTracker& t, const fw::SensorSet& s) {
  t.observe(s);
  return t.act(s);
}

fw::OrbitTracker configured() {
  fw::OrbitTracker t;
  t.configure(fw::FlightParams{});
  return t;
}

TEST(OrbitTracker, ModeSwitchEntersAtCaptureAndLeavesOnlyBeyondTheRelease) {
  fw::FlightModeSwitch m;
  EXPECT_EQ(m.update(20.01f), fw::FlightMode::kApproach);
  EXPECT_EQ(m.update(20.0f), fw::FlightMode::kTrack);
  EXPECT_EQ(m.update(59.9f), fw::FlightMode::kTrack);  // hysteresis: still tracking
  EXPECT_EQ(m.update(60.0f), fw::FlightMode::kTrack);
  EXPECT_EQ(m.update(60.1f), fw::FlightMode::kApproach);
  EXPECT_EQ(m.update(30.0f), fw::FlightMode::kApproach);  // back only at capture
  m.update(10.0f);
  m.reset();
  EXPECT_EQ(m.mode(), fw::FlightMode::kApproach);
}

TEST(OrbitTracker, NamesParseAndPrint) {
  fw::TrackerKind k = fw::TrackerKind::kPolicy;
  EXPECT_TRUE(fw::parse_tracker("orbit", k));
  EXPECT_EQ(k, fw::TrackerKind::kOrbit);
  EXPECT_FALSE(fw::parse_tracker("Orbit", k));
  EXPECT_EQ(k, fw::TrackerKind::kOrbit);
  EXPECT_STREQ(fw::tracker_name(fw::TrackerKind::kPolicy), "policy");
  EXPECT_STREQ(fw::flight_mode_name(fw::FlightMode::kTrack), "TRACK");
}

// From capture states all round a static target (d0 = d_min2, heading within 60
// degrees of the target), the tracker settles on the orbit and never leaves d_min2 again.
TEST(OrbitTracker, StaticTargetIsOrbitedWithinCaptureDistanceForGood) {
  for (int k = 0; k < 36; ++k) {
    for (int h = -2; h <= 2; ++h) {
      const double at = 2 * kPi * k / 36;
      Flight f(20 * std::cos(at), 20 * std::sin(at), wrap(at + kPi + h * kPi / 6));
      fw::OrbitTracker t = configured();
      int settled = -1;
      double worst_after = 0;
      for (int i = 0; i < 400; ++i) {
        const fw::TrackCommand c = tick(t, f.sensors());
        ASSERT_TRUE(c.safe);
        f.fly(c.a_n);
        if (settled < 0 && f.d0() <= kR + cfg::kTrackLockError && i > 0 && std::fabs(c.a_n) > 0.999f) {
          settled = i;
        }
        if (i >= 100) worst_after = std::max(worst_after, f.d0());
      }
      EXPECT_GE(settled, 0) << "k " << k << " h " << h;
      EXPECT_LE(settled, 100) << "k " << k << " h " << h;
      // Locked: centred to within the lock error, so every vertex is inside d_min2.
      EXPECT_LE(worst_after, kR + cfg::kTrackLockError + 1e-3) << "k " << k << " h " << h;
    }
  }
}

// The same capture states on the arc airframe: the tracker finds that eq. 14 does
// not explain its own motion, takes the arc model, and orbits on the rho-circle.
TEST(OrbitTracker, ArcAirframeIsRecognisedAndOrbitedWithinCaptureDistance) {
  const double rho = 1.5 / std::tan(kPi / 40);  // 19.06 m: the arc airframe's full turn
  for (int k = 0; k < 36; ++k) {
    for (int h = -2; h <= 2; ++h) {
      const double at = 2 * kPi * k / 36;
      Flight f(20 * std::cos(at), 20 * std::sin(at), wrap(at + kPi + h * kPi / 6));
      fw::OrbitTracker t = configured();
      double worst_after = 0;
      for (int i = 0; i < 400; ++i) {
        const fw::TrackCommand c = tick(t, f.sensors());
        ASSERT_TRUE(c.safe);
        f.fly_arc(c.a_n);
        if (i >= 100) worst_after = std::max(worst_after, f.d0());
      }
      EXPECT_TRUE(t.arc_model()) << "k " << k << " h " << h;
      EXPECT_LE(worst_after, rho + cfg::kTrackLockError + 0.05) << "k " << k << " h " << h;
    }
  }
  // And eq. 14 keeps the kinematic model.
  Flight f(20, 0, kPi / 2);
  fw::OrbitTracker t = configured();
  for (int i = 0; i < 200; ++i) f.fly(tick(t, f.sensors()).a_n);
  EXPECT_FALSE(t.arc_model());
}

// A target at 0.8 m/s, heading 1 rad, seen from (-40, -5) heading 0.3 rad.
Flight target_at_speed_heading_one_rad() {
  Flight f(-40, -5, 0.3);
  f.tvx = 0.8 * std::cos(1.0);
  f.tvy = 0.8 * std::sin(1.0);
  return f;
}

// The target's velocity on the arc airframe: only the arc model's dead reckoning
// explains the own motion, so its estimate is the one flown.
TEST(OrbitTracker, EstimatesTheTargetVelocityOnTheArcAirframe) {
  Flight f = target_at_speed_heading_one_rad();
  fw::OrbitTracker t = configured();
  for (int i = 0; i < 40; ++i) f.fly_arc(tick(t, f.sensors()).a_n);
  EXPECT_TRUE(t.arc_model());
  EXPECT_NEAR(t.target_vx(), f.tvx, 0.02);
  EXPECT_NEAR(t.target_vy(), f.tvy, 0.02);
}

TEST(OrbitTracker, SideFollowsWhereTheTargetIsAtTheFirstStep) {
  Flight left(0, -30, 0.0);  // heading +x, target at the origin: on the left
  fw::OrbitTracker t = configured();
  (void)tick(t, left.sensors());
  EXPECT_EQ(t.side(), 1);
  t.reset();
  EXPECT_EQ(t.side(), 0);
  Flight right(0, 30, 0.0);
  (void)tick(t, right.sensors());
  EXPECT_EQ(t.side(), -1);
}

TEST(OrbitTracker, EstimatesTheTargetVelocityFromSuccessiveBearings) {
  Flight f = target_at_speed_heading_one_rad();
  fw::OrbitTracker t = configured();
  for (int i = 0; i < 30; ++i) f.fly(tick(t, f.sensors()).a_n);
  EXPECT_NEAR(t.target_vx(), f.tvx, 0.02);
  EXPECT_NEAR(t.target_vy(), f.tvy, 0.02);
  // A gap in the ticks restarts the estimate from the next pair, not across the gap.
  f.tick += 5;
  const float vx = t.target_vx();
  (void)tick(t, f.sensors());
  EXPECT_EQ(t.target_vx(), vx);
}

TEST(OrbitTracker, MovingTargetStaysMostlyWithinReach) {
  Flight f(0, -20, 0.0);
  f.tvx = 0.8;
  fw::OrbitTracker t = configured();
  int near = 0;
  for (int i = 0; i < 400; ++i) {
    f.fly(tick(t, f.sensors()).a_n);
    near += f.d0() <= 20.0 ? 1 : 0;
  }
  // Open ground, target at 0.8 m/s: the law keeps 176 of 400 ticks inside d_min2
  // (0.44; docs/CONTROL.md gives the bound). Anything under 0.4 is a regression.
  EXPECT_GE(near, 160);
}

// Walled in (every ray 6 m): no full-turn orbit is clear, so the tracker says so
// and flies its escape rule, a full turn.
TEST(OrbitTracker, NoSafeOrbitWhenBoxedIn) {
  Flight f(0, -19.1, 0.0);
  f.ranges.fill(6.0f);
  fw::OrbitTracker t = configured();
  const fw::TrackCommand c = tick(t, f.sensors());
  EXPECT_FALSE(c.safe);
  EXPECT_EQ(std::fabs(c.a_n), 1.0f);
}

// The escape rule turns fully away from the side whose rays are nearer, and
// towards the wanted turn when both sides weigh the same.
TEST(OrbitTracker, EscapeTurnsAwayFromTheNearerSide) {
  for (const double side : {1.0, -1.0}) {
    Flight f(0, -19.1, 0.0);
    for (std::size_t i = 0; i < f.ranges.size(); ++i) {
      const double beta = cfg::ray_angle(i);  // > 0: left
      f.ranges[i] = beta * side > 0 ? 4.0f : 7.0f;
    }
    fw::OrbitTracker t = configured();
    const fw::TrackCommand c = tick(t, f.sensors());
    ASSERT_FALSE(c.safe);
    EXPECT_EQ(c.a_n, static_cast<float>(-side)) << "nearer side " << side;
  }
  // Symmetric walls: the target (centre 19.1 m to the left) decides, left.
  Flight f(0, -19.1, 0.0);
  f.ranges.fill(6.0f);
  fw::OrbitTracker t = configured();
  EXPECT_EQ(tick(t, f.sensors()).a_n, 1.0f);
}

// A wall ahead at 25 m across the orbit's path: the wanted full turn towards it
// is refused and the command turns the other way or holds off.
TEST(OrbitTracker, TurnsAwayFromAWallAcrossTheOrbit) {
  // Heading +y, wall y = 25 (rays hit it at 25 / cos(beta) where they reach it).
  Flight f(-19.0, 0.0, kPi / 2);
  for (std::size_t i = 0; i < f.ranges.size(); ++i) {
    const double beta = cfg::ray_angle(i);
    const double uy = std::sin(kPi / 2 + beta);
    f.ranges[i] = uy > 1e-6 ? static_cast<float>(std::min(50.0, 25.0 / uy)) : 50.0f;
  }
  fw::OrbitTracker t = configured();
  f.tx = 0;
  f.ty = 0;  // target at 19 m to the right
  const fw::TrackCommand c = tick(t, f.sensors());
  ASSERT_TRUE(c.safe);
  // The orbit to the right (the target's side) tops out near y = 20.6: 4.4 m short of
  // the wall, so the wanted turn towards the target passes.
  EXPECT_LT(c.a_n, 0.0f);
  // The wall at 8 m: every orbit after any action rises about 19 m, so none is clear.
  for (std::size_t i = 0; i < f.ranges.size(); ++i) {
    const double uy = std::sin(kPi / 2 + cfg::ray_angle(i));
    f.ranges[i] = uy > 1e-6 ? static_cast<float>(std::min(50.0, 8.0 / uy)) : 50.0f;
  }
  fw::OrbitTracker t2 = configured();
  EXPECT_FALSE(tick(t2, f.sensors()).safe);
}

// Whatever finite sensor set arrives, the command is finite and within [-1, 1].
TEST(OrbitTracker, CommandIsAlwaysFiniteAndInRange) {
  std::mt19937 rng(7);
  fw::OrbitTracker t = configured();
  for (int i = 0; i < 20000; ++i) {
    const fw::SensorSet s = arcpilot::test::random_sensor_set(rng, i);
    const fw::TrackCommand c = tick(t, s);
    ASSERT_TRUE(std::isfinite(c.a_n));
    ASSERT_GE(c.a_n, -1.0f);
    ASSERT_LE(c.a_n, 1.0f);
    if (i % 97 == 0) t.reset();
  }
}

// In the controller: APPROACH flies the policy; from the first capture TRACK flies
// the orbit tracker (or the policy, if told so); a new episode starts in APPROACH.
TEST(OrbitTracker, ControllerFliesTheTrackerInTrackOnly) {
  const arcpilot::tools::Bytes blob = arcpilot::test::random_f32_blob(11);
  auto c = std::make_unique<fw::Controller>();
  ASSERT_EQ(c->init(blob), fw::BlobError::kOk);
  Flight f(0, -40, 0.0);
  (void)c->step(f.sensors());
  EXPECT_EQ(c->status().flight_mode, fw::FlightMode::kApproach);
  EXPECT_FALSE(c->status().tracker_flew);
  Flight in(0, -19.5, 0.0);
  in.tick = 2;
  const fw::Command cmd = c->step(in.sensors());
  EXPECT_EQ(c->status().flight_mode, fw::FlightMode::kTrack);
  EXPECT_TRUE(c->status().tracker_flew);
  EXPECT_FALSE(c->status().track_escaped);
  // What the tracker would fly from the same state, through the limiter.
  // (The limiter passes it unchanged: a full reversal is within its jerk limit.)
  fw::OrbitTracker ref = configured();
  const float a_n = tick(ref, in.sensors()).a_n;
  EXPECT_NEAR(cmd.a_lat_mps2, fw::lat_acc_from_action(a_n, fw::FlightParams{}), 1e-4f);

  // TRACK does not run the network: the last inference is still APPROACH's.
  const float approach_a_n = c->status().last_action;
  Flight boxed = in;
  boxed.tick = 3;
  boxed.ranges.fill(6.0f);
  (void)c->step(boxed.sensors());
  EXPECT_TRUE(c->status().tracker_flew);
  EXPECT_TRUE(c->status().track_escaped);  // no orbit is clear: the escape rule flies
  EXPECT_EQ(c->status().last_action, approach_a_n);

  c->set_tracker(fw::TrackerKind::kPolicy);
  in.tick = 4;
  (void)c->step(in.sensors());
  EXPECT_EQ(c->status().flight_mode, fw::FlightMode::kTrack);
  EXPECT_FALSE(c->status().tracker_flew);

  c->reset_episode();
  EXPECT_EQ(c->status().flight_mode, fw::FlightMode::kApproach);
}

}  // namespace
