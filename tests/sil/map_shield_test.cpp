// The reference monitor (sil/map_shield.hpp): its clearance bound, its plans, and
// the Simplex property with hostile pilots behind it.
#include "arcpilot/sil/map_shield.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/sil/episode.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/sil/hostile_pilot.hpp"
#include "arcpilot/sil/kinematic_dynamics.hpp"
#include "arcpilot/sil/ode_dynamics.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/rng.hpp"
#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/scenario.hpp"

namespace arcpilot::sil {
namespace {

TEST(ClearanceGrid, NeverAboveTheTrueClearanceAndCloseToIt) {
  const world::Layout l = world::resolve_scenario("env8");
  const ClearanceGrid g(l, 0.5);
  tools::Rng rng(5);
  for (int i = 0; i < 20000; ++i) {
    const world::Vec2 p{rng.uniform(0, l.size), rng.uniform(0, l.size)};
    const double truth = world::clearance(l, p);
    const double lb = g.lower_bound(p);
    ASSERT_LE(lb, truth + 1e-9) << p.x << ", " << p.y;
    // Off by at most twice the distance to the nearest node (half a cell diagonal).
    ASSERT_GE(lb, truth - 2 * 0.5 * std::sqrt(2.0) * 0.5 - 1e-6) << p.x << ", " << p.y;
  }
  EXPECT_LT(g.lower_bound({-1.0, 10.0}), 0.0);
  EXPECT_LT(g.lower_bound({NAN, 10.0}), 0.0);
}

// A pilot that never gets asked: plans are searched directly.
struct IdlePilot final : FlightComputer {
  fw::Command exchange(const fw::SensorSet&, std::uint32_t, bool) override { return {}; }
};

struct Fixture {
  world::Layout layout;
  KinematicDynamics dyn;
  IdlePilot pilot;
  MapShield shield;
  Fixture(world::Layout l, MapShieldOptions o)
      : layout(std::move(l)), dyn(layout, fw::FlightParams{}), shield(pilot, layout, dyn, o) {}
};

world::Layout empty_arena() {
  world::Layout l;
  l.target.start = {250, 250};
  return l;
}

TEST(MapShield, OpenGroundNeedsNoStraightRunAndNoTurn) {
  Fixture f(empty_arena(), {});
  const EscapePlan p = f.shield.find_plan({250, 250, 0.3}, -1);
  EXPECT_TRUE(p.valid());
  EXPECT_EQ(p.turn, 0u);
  EXPECT_EQ(p.straight, 0u);
  EXPECT_EQ(p.side, -1);  // the side asked for, when both are clear
}

TEST(MapShield, EveryPlanFoundFliesClearAndSomeNeedTheTurnFirst) {
  // Random states in env8: each plan found is flown (turn, straight run, then 120
  // ticks of orbit) and must keep d_min1 on the true geometry; some states have
  // a plan only when it may start with a turn.
  MapShieldOptions straight_only;
  straight_only.turn_max = 0;
  MapShieldOptions turning;
  turning.turn_max = 20;
  Fixture a(world::resolve_scenario("env8"), straight_only);
  Fixture b(world::resolve_scenario("env8"), turning);
  const double full = fw::heading_change_from_lat_acc(through_codec(fw::lat_acc_from_action(1.0f, fw::FlightParams{})),
                                                      fw::FlightParams{});
  tools::Rng rng(9);
  int plans = 0, turn_only = 0;
  for (int i = 0; i < 3000; ++i) {
    const world::UavState s{rng.uniform(0, 500), rng.uniform(0, 500), rng.uniform(-cfg::kPi, cfg::kPi)};
    if (world::clearance(b.layout, {s.x, s.y}) <= world::kDMin1 + 1) continue;
    EscapePlan p = b.shield.find_plan(s, rng.uniform() < 0.5 ? 1 : -1);
    if (!p.valid()) continue;
    ++plans;
    turn_only += a.shield.find_plan(s, 1).valid() ? 0 : 1;
    world::UavState q = s;
    for (int t = 0; t < 200; ++t) {
      const world::UavState next = world::kinematic_step(q, p.first() * full);
      ASSERT_GT(world::clearance(b.layout, {next.x, next.y}), world::kDMin1) << "state " << i << " tick " << t;
      ASSERT_FALSE(world::segment_blocked(b.layout, {q.x, q.y}, {next.x, next.y})) << "state " << i << " tick " << t;
      q = next;
      p = p.next();
    }
  }
  EXPECT_GT(plans, 500);
  EXPECT_GT(turn_only, 0);
}

TEST(MapShield, UnderTheArcModelEveryPlanFlownByTheOdeBodyStaysClear) {
  // The arc model's plans, flown by the ODE airframe itself through every physics step.
  MapShieldOptions o;
  o.arc_model = true;
  Fixture f(world::resolve_scenario("env8"), o);
  OdeDynamics ode(f.layout, fw::FlightParams{});
  const float full = through_codec(fw::lat_acc_from_action(1.0f, fw::FlightParams{}));
  tools::Rng rng(12);
  int plans = 0;
  std::vector<world::Vec2> path;
  for (int i = 0; i < 400 && plans < 60; ++i) {
    const world::UavState s{rng.uniform(0, 500), rng.uniform(0, 500), rng.uniform(-cfg::kPi, cfg::kPi)};
    if (world::clearance(f.layout, {s.x, s.y}) <= world::kDMin1 + 1) continue;
    EscapePlan p = f.shield.find_plan(s, rng.uniform() < 0.5 ? 1 : -1);
    if (!p.valid()) continue;
    ++plans;
    ode.reset(s);
    for (int t = 0; t < 100; ++t) {
      ode.step(p.first() * static_cast<double>(full), path);
      for (const world::Vec2& q : path)
        ASSERT_GT(world::clearance(f.layout, q), world::kDMin1) << "state " << i << " tick " << t;
      p = p.next();
    }
  }
  EXPECT_EQ(plans, 60);
}

TEST(MapShield, ChordsNearAWallAreRefused) {
  Fixture f(empty_arena(), {});
  EXPECT_TRUE(f.shield.chord_clear({250, 250}, {253, 250}));
  EXPECT_FALSE(f.shield.chord_clear({250, 497.6}, {253, 497.6}));  // 2.4 m < d_min1 + 0.5 m
  EXPECT_FALSE(f.shield.chord_clear({250, 250}, {250, 501}));      // leaves the arena
}

TEST(MapShield, PlanNextSpendsTheTurnThenTheStraightRunThenOrbitsForEver) {
  EscapePlan p{2, -1, 1, 1};
  EXPECT_EQ(p.first(), -1);
  p = p.next();
  EXPECT_EQ(p.first(), -1);
  p = p.next();
  EXPECT_EQ(p.first(), 0);
  p = p.next();
  EXPECT_EQ(p.first(), 1);
  p = p.next();
  EXPECT_EQ(p.first(), 1);
  EXPECT_TRUE(p.valid());
}

fw::SensorSet rays_all(float range, float psi) {
  fw::SensorSet s;
  s.psi_rad = psi;
  s.speed_mps = 3;
  s.ranges_m.fill(range);
  return s;
}

TEST(RayEvidence, HitsAreSurfacesAndNeighbouringHitsJoin) {
  RayEvidence e(25.0, 150.0);
  EXPECT_GT(e.lower_bound({250, 250}), 100.0);  // nothing seen: all free
  // All nine rays hit at 10 m, heading +x: neighbours 3.9 m apart join into one arc.
  e.observe(rays_all(10.0f, 0.0f), {250, 250, 0});
  EXPECT_NEAR(e.lower_bound({260, 250}), 0.0, 1e-6);  // the hit straight ahead
  const world::Vec2 between{250 + 10 * std::cos(cfg::kPi / 16), 250 + 10 * std::sin(cfg::kPi / 16)};
  EXPECT_LT(e.lower_bound(between), 0.2);  // on the joined segment, not only at the hits
  EXPECT_NEAR(e.lower_bound({250, 250}), 10.0 * std::cos(cfg::kPi / 16), 1e-3);
  e.reset();
  EXPECT_GT(e.lower_bound({260, 250}), 100.0);
  // Nothing within d_max: no evidence.
  e.observe(rays_all(50.0f, 0.0f), {250, 250, 0});
  EXPECT_GT(e.lower_bound({300, 250}), 100.0);
}

TEST(SeenGrid, OnlySweptGroundIsFreeAndHitsStayBlocked) {
  SeenGrid g(500.0, 0.0, 5.0);
  EXPECT_FALSE(g.clear_by({250, 250}, 1.0));  // nothing seen: blocked
  // Two ticks flying +x with nothing in range: the strips between the two scans are seen.
  g.observe(rays_all(50.0f, 0.0f), {250, 250, 0});
  EXPECT_FALSE(g.clear_by({251.5, 270}, 1.0));  // one scan: rays, not area
  g.observe(rays_all(50.0f, 0.0f), {253, 250, 0});
  EXPECT_TRUE(g.clear_by({251.5, 270}, 1.0));  // inside the +90 degree ray's strip
  EXPECT_FALSE(g.clear_by({280, 270}, 1.0));   // between rays: never swept
  // A hit ahead: its cell is blocked for good, however often a ray passes by.
  g.observe(rays_all(20.0f, 0.0f), {256, 250, 0});
  EXPECT_LT(g.lower_bound({276.5, 250.5}), 0.5);
  g.observe(rays_all(50.0f, 0.0f), {259, 250, 0});
  EXPECT_LT(g.lower_bound({276.5, 250.5}), 0.5);
  EXPECT_LT(g.lower_bound({NAN, 0}), 0.0);
}

TEST(HostilePilot, ReplayFliesThePreviousEpisodesCommandsTickForTick) {
  HostilePilot source(HostileKind::kRandom, 5);
  HostilePilot copy(HostileKind::kRandom, 5);  // the same draws, to compare with
  HostilePilot replay(HostileKind::kReplay, 1, &source);
  fw::SensorSet s;
  std::vector<float> first;
  for (std::uint32_t t = 0; t < 4; ++t) {
    EXPECT_EQ(replay.exchange(s, 0, t == 0).a_lat_mps2, 0.0f);  // nothing recorded yet
    first.push_back(copy.exchange(s, 0, t == 0).a_lat_mps2);
  }
  for (std::uint32_t t = 0; t < 6; ++t) {
    const float a = replay.exchange(s, 0, t == 0).a_lat_mps2;
    EXPECT_EQ(a, t < first.size() ? first[t] : 0.0f) << t;
  }
  EXPECT_NE(first[0], first[1]);
}

// Inside the firmware: each kind's a_n, and kReplay gives back the policy's a_n of
// the previous episode, tick for tick.
TEST(HostileCandidates, EachKindStandsInForThePolicy) {
  const fw::SensorSet s;
  HostileCandidates turn(HostileKind::kTurn, 1);
  HostileCandidates flip(HostileKind::kFlip, 1);
  HostileCandidates nan(HostileKind::kNan, 1);
  HostileCandidates random(HostileKind::kRandom, 1);
  for (HostileCandidates* h : {&turn, &flip, &nan, &random}) h->begin_episode();
  EXPECT_EQ(turn.candidate(s, 0.3f), 1.0f);
  EXPECT_EQ(flip.candidate(s, 0.3f), 1.0f);
  EXPECT_EQ(flip.candidate(s, 0.3f), -1.0f);
  EXPECT_TRUE(std::isnan(nan.candidate(s, 0.3f)));
  const float r0 = random.candidate(s, 0.3f);
  const float r1 = random.candidate(s, 0.3f);
  EXPECT_NE(r0, r1);
  EXPECT_LE(std::fabs(r0), 1.0f);

  HostileCandidates replay(HostileKind::kReplay, 1);
  replay.begin_episode();
  EXPECT_EQ(replay.candidate(s, 0.25f), 0.0f);  // nothing recorded yet
  EXPECT_EQ(replay.candidate(s, -0.5f), 0.0f);
  replay.begin_episode();
  EXPECT_EQ(replay.candidate(s, 0.9f), 0.25f);
  EXPECT_EQ(replay.candidate(s, 0.9f), -0.5f);
  EXPECT_EQ(replay.candidate(s, 0.9f), 0.0f);  // past the recording's end
}

// The firmware asks the source in place of the policy, and its shield judges what
// the source says: a NaN from it never flies.
TEST(HostileCandidates, TheFirmwaresShieldJudgesTheSourceNotThePolicy) {
  const auto algo = arch::Algorithm::kArc;
  const tools::Bytes blob =
      tools::make_f32_blob(algo, tools::random_tensors(algo, 3), fw::FlightParams{}, tools::Provenance{3, 0, "test"});
  InProcessFirmware fc(blob);
  ASSERT_EQ(fc.error(), fw::BlobError::kOk);
  HostileCandidates nan(HostileKind::kNan, 1);
  nan.begin_episode();
  fc.set_candidate_source(&nan);
  fw::SensorSet s;
  s.speed_mps = 3.0f;
  s.d0_m = 200.0f;
  s.ranges_m.fill(50.0f);
  // Unshielded, the NaN reaches the limiter: a fault, and FAILSAFE's loiter.
  fw::Command c = fc.exchange(s, 0, true);
  EXPECT_EQ(c.mode, fw::FwState::kFailsafe);
  fc.set_shield(true);
  s.tick = 1;
  c = fc.exchange(s, 1000, true);
  EXPECT_EQ(c.mode, fw::FwState::kActive);
  EXPECT_TRUE(std::isfinite(c.a_lat_mps2));
  EXPECT_EQ(fc.shield_state(), ShieldState::kOverride);
  EXPECT_EQ(fc.controller().status().overrides, 1u);
}

struct HostileRun {
  std::uint64_t episodes = 0;
  std::uint64_t collisions = 0;
  std::uint64_t interventions = 0;
};

HostileRun fly(const world::Layout& layout, HostileKind kind, bool shielded, std::uint32_t episodes) {
  KinematicDynamics dyn(layout, fw::FlightParams{});
  HostilePilot source(HostileKind::kRandom, 5);  // what kReplay records
  HostilePilot pilot(kind, 11, &source);
  MapShieldOptions o;
  o.turn_max = 20;
  MapShield shield(pilot, layout, dyn, o);
  FlightComputer& fc = shielded ? static_cast<FlightComputer&>(shield) : pilot;
  EpisodeOptions eo;
  eo.seed = 21;
  eo.max_ticks = 300;
  HostileRun r;
  for (std::uint32_t ep = 0; ep < episodes; ++ep) {
    const EpisodeResult e = run_episode(layout, dyn, fc, ep, eo);
    ++r.episodes;
    r.collisions += e.outcome == world::Outcome::kCollision ? 1u : 0u;
    r.interventions += shielded ? shield.episode_overrides() : 0u;
    EXPECT_FALSE(shielded && shield.start_unprotected()) << "episode " << ep;
  }
  return r;
}

// SPEC §7: from a safe start no hostile pilot behind the shield collides under the
// kinematic model. The unshielded runs show the pilots do collide.
TEST(MapShield, HostilePilotsNeverCollideBehindIt) {
  tools::Rng rng(1000);
  const world::Layout dense = world::generate_layout(world::Family::kDense, false, rng);
  std::uint64_t flown = 0, unshielded_collisions = 0;
  for (const world::Layout* l : {&dense}) {
    for (const HostileKind k :
         {HostileKind::kTurn, HostileKind::kFlip, HostileKind::kNan, HostileKind::kRandom, HostileKind::kReplay}) {
      const HostileRun on = fly(*l, k, true, 45);
      EXPECT_EQ(on.collisions, 0u) << hostile_name(k);
      EXPECT_GT(on.interventions, 0u) << hostile_name(k);
      flown += on.episodes;
      if (k != HostileKind::kNan) unshielded_collisions += fly(*l, k, false, 45).collisions;
    }
  }
  EXPECT_GE(flown, 200u);
  EXPECT_GT(unshielded_collisions, 0u);
}

TEST(MapShield, HostilePilotsNeverCollideOnEnv8) {
  const world::Layout env8 = world::resolve_scenario("env8");
  for (const HostileKind k : {HostileKind::kTurn, HostileKind::kFlip, HostileKind::kRandom}) {
    EXPECT_EQ(fly(env8, k, true, 30).collisions, 0u) << hostile_name(k);
  }
}

}  // namespace
}  // namespace arcpilot::sil
