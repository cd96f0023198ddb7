// The rule controller (OrbitTracker::approach) and the shield built on its guard
// (OrbitTracker::admits, Controller::set_shield).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/orbit_tracker.hpp"
#include "random_blob.hpp"
#include "random_sensors.hpp"

namespace fw = arcpilot::fw;
namespace cfg = arcpilot::cfg;
namespace arch = arcpilot::arch;

namespace {

constexpr float kPi = static_cast<float>(cfg::kPi);
constexpr float kAmax = kPi / 20;

// The UAV at the origin heading +x, the target at body angle `goal` and distance d0.
fw::SensorSet sensors(float goal, float d0, float range = 50.0f, std::uint32_t tick = 1) {
  fw::SensorSet s;
  s.tick = tick;
  s.psi_rad = 0.0f;
  s.speed_mps = 3.0f;
  s.chi_rad = goal;
  s.d0_m = d0;
  s.ranges_m.fill(range);
  return s;
}

fw::OrbitTracker configured() {
  fw::OrbitTracker t;
  t.configure(fw::FlightParams{});
  return t;
}

fw::TrackCommand approach(fw::OrbitTracker& t, const fw::SensorSet& s) {
  t.observe(s);
  return t.approach(s);
}

TEST(RuleController, NamesParseAndPrint) {
  fw::ControllerKind k = fw::ControllerKind::kPolicy;
  EXPECT_TRUE(fw::parse_controller("rule", k));
  EXPECT_EQ(k, fw::ControllerKind::kRule);
  EXPECT_STREQ(fw::controller_name(k), "rule");
  EXPECT_FALSE(fw::parse_controller("orbit", k));
  EXPECT_EQ(k, fw::ControllerKind::kRule);  // untouched
  EXPECT_STREQ(fw::controller_name(fw::ControllerKind::kPolicy), "policy");
}

// Open ground: it turns toward the target, as far as one tick's turn allows.
TEST(RuleController, OpenGroundSteersAtTheTarget) {
  fw::OrbitTracker t = configured();
  const fw::TrackCommand c = approach(t, sensors(0.05f, 200.0f));
  EXPECT_TRUE(c.safe);
  EXPECT_NEAR(c.a_n, 0.05f / kAmax, 1e-5f);
  fw::OrbitTracker t2 = configured();
  EXPECT_EQ(approach(t2, sensors(0.6f, 200.0f)).a_n, 1.0f);
  fw::OrbitTracker t3 = configured();
  EXPECT_EQ(approach(t3, sensors(-0.6f, 200.0f)).a_n, -1.0f);
}

// A target behind is turned to the short way round.
TEST(RuleController, TargetBehindTurnsTheShortWay) {
  fw::OrbitTracker t = configured();
  EXPECT_EQ(approach(t, sensors(2.9f, 200.0f)).a_n, 1.0f);
  fw::OrbitTracker t2 = configured();
  EXPECT_EQ(approach(t2, sensors(-2.9f, 200.0f)).a_n, -1.0f);
}

// The target's direction is blocked short of cfg::kRuleOpen: it heads for the
// open ray nearest the target's bearing; of two equally near it keeps the side of
// the detour it began.
TEST(RuleController, BlockedTargetTakesTheNearestOpenRayAndKeepsTheDetourSide) {
  // Rays 3, 4, 5 (-22.5, 0, +22.5 degrees) see something 35 m ahead; the rest
  // are clear. The target is dead ahead, 200 m off.
  fw::SensorSet s = sensors(0.0f, 200.0f);
  s.ranges_m[3] = s.ranges_m[4] = s.ranges_m[5] = 35.0f;
  s.ranges_m[6] = 38.0f;  // left of the block: not open either
  fw::OrbitTracker t = configured();
  fw::TrackCommand c = approach(t, s);  // nearest open: ray 2 (-45 degrees), right
  EXPECT_TRUE(c.safe);
  EXPECT_EQ(c.a_n, -1.0f);
  // Next tick ray 6 opens: rays 2 and 6 are equally near the target, and the
  // right-hand detour goes on.
  s.ranges_m[6] = 50.0f;
  s.tick = 2;
  c = approach(t, s);
  EXPECT_TRUE(c.safe);
  EXPECT_EQ(c.a_n, -1.0f);
  // A fresh controller with the same set breaks the tie to the right (ray 2 first),
  // and one whose detour went left keeps left.
  s.ranges_m[2] = 38.0f;
  fw::OrbitTracker left = configured();
  s.tick = 1;
  EXPECT_EQ(approach(left, s).a_n, 1.0f);  // only ray 6 is open
  s.ranges_m[2] = 50.0f;
  s.tick = 2;
  EXPECT_EQ(approach(left, s).a_n, 1.0f);
}

// The target nearer than cfg::kRuleOpen: its own distance is what must be clear.
TEST(RuleController, NearTargetNeedsOnlyItsOwnDistanceClear) {
  fw::SensorSet s = sensors(0.0f, 30.0f);
  s.ranges_m[3] = s.ranges_m[4] = s.ranges_m[5] = 35.0f;  // beyond the target
  fw::OrbitTracker t = configured();
  const fw::TrackCommand c = approach(t, s);
  EXPECT_TRUE(c.safe);
  EXPECT_EQ(c.a_n, 0.0f);
}

// Nothing open: the heading law steers at the longest range; of equal ranges, at
// the detour's side. (The guard refuses any plan into a wall this near, so the
// law is checked alone.)
TEST(RuleController, NothingOpenSteersAtTheLongestRange) {
  fw::SensorSet s = sensors(0.0f, 200.0f, 39.0f);
  s.ranges_m[7] = 39.5f;  // +67.5 degrees
  fw::OrbitTracker t = configured();
  EXPECT_EQ(t.approach_heading(s), kAmax);
  s.ranges_m[7] = 39.0f;
  s.ranges_m[1] = 39.5f;  // -67.5 degrees
  EXPECT_EQ(t.approach_heading(s), -kAmax);
  // All equal: the detour's side, right (from the step before).
  s.ranges_m[1] = 39.0f;
  EXPECT_EQ(t.approach_heading(s), -kAmax);
  // A fresh law with all equal takes the first longest, ray 0 (right), and an
  // open target is steered at again.
  fw::OrbitTracker fresh = configured();
  EXPECT_EQ(fresh.approach_heading(s), -kAmax);
  EXPECT_EQ(fresh.approach_heading(sensors(0.02f, 200.0f)), 0.02f);
}

// Boxed in at 6 m: no plan is clear, and the escape rule flies a full turn.
TEST(RuleController, BoxedInFliesTheEscapeRule) {
  fw::OrbitTracker t = configured();
  const fw::TrackCommand c = approach(t, sensors(0.0f, 200.0f, 6.0f));
  EXPECT_FALSE(c.safe);
  EXPECT_EQ(std::fabs(c.a_n), 1.0f);
}

// A wall 40 m ahead: no immediate full-turn orbit is refused, so a straight tick
// passes; at 12 m ahead across the whole front nothing straight passes.
TEST(RuleController, GuardAdmitsAndRefusesByTheRememberedSurfaces) {
  fw::OrbitTracker t = configured();
  fw::SensorSet s = sensors(0.0f, 200.0f);
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    const float ux = std::cos(static_cast<float>(cfg::ray_angle(i)));
    s.ranges_m[i] = ux > 1e-3f ? std::fmin(50.0f, 40.0f / ux) : 50.0f;
  }
  t.observe(s);
  EXPECT_TRUE(t.admits(s, 0.0f));
  EXPECT_TRUE(t.admits(s, 1.0f));
  EXPECT_TRUE(t.admits(s, 7.0f));  // what flies is clamped to a full turn
  EXPECT_FALSE(t.admits(s, std::numeric_limits<float>::quiet_NaN()));
  EXPECT_FALSE(t.admits(s, std::numeric_limits<float>::infinity()));

  fw::OrbitTracker near = configured();
  fw::SensorSet w = sensors(0.0f, 200.0f, 12.0f);
  near.observe(w);
  EXPECT_FALSE(near.admits(w, 0.0f));
}

// Whatever finite sensor set arrives, the approach command is finite and in [-1, 1].
TEST(RuleController, CommandIsAlwaysFiniteAndInRange) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> command(-25.0f, 25.0f);
  fw::OrbitTracker t = configured();
  for (int i = 0; i < 20000; ++i) {
    const fw::SensorSet s = arcpilot::test::random_sensor_set(rng, i);
    t.observe(s);
    const fw::TrackCommand c = t.approach(s);
    ASSERT_TRUE(std::isfinite(c.a_n));
    ASSERT_GE(c.a_n, -1.0f);
    ASSERT_LE(c.a_n, 1.0f);
    (void)t.admits(s, command(rng));
    if (i % 97 == 0) t.reset();
  }
}

// In the controller: --controller rule flies APPROACH without the network.
TEST(RuleController, ControllerFliesTheRuleInApproach) {
  const arcpilot::tools::Bytes blob = arcpilot::test::random_f32_blob(11);
  auto c = std::make_unique<fw::Controller>();
  ASSERT_EQ(c->init(blob), fw::BlobError::kOk);
  c->set_controller(fw::ControllerKind::kRule);
  EXPECT_EQ(c->controller(), fw::ControllerKind::kRule);
  const fw::Command cmd = c->step(sensors(0.6f, 200.0f));
  EXPECT_EQ(c->status().state, fw::FwState::kActive);
  EXPECT_TRUE(c->status().rule_flew);
  EXPECT_FALSE(c->status().shield_override);
  EXPECT_EQ(c->status().last_action, 0.0f);  // the network did not run
  EXPECT_NEAR(cmd.a_lat_mps2, fw::lat_acc_from_action(1.0f, fw::FlightParams{}), 1e-5f);
  (void)c->step(sensors(0.0f, 200.0f, 6.0f, 2));
  EXPECT_TRUE(c->status().track_escaped);
  EXPECT_EQ(c->status().escapes, 1u);
  c->reset_episode();
  EXPECT_FALSE(c->status().rule_flew);
  EXPECT_EQ(c->status().escapes, 0u);
}

// The shield: the policy flies while its command is admitted; a refused one is
// replaced by the rule controller's, which then keeps flying for
// cfg::kShieldHold admitted steps before the policy has it back.
TEST(RuleController, ShieldOverridesARefusedCommandAndHoldsBeforeHandingBack) {
  const arcpilot::tools::Bytes blob = arcpilot::test::random_f32_blob(11);
  auto c = std::make_unique<fw::Controller>();
  ASSERT_EQ(c->init(blob), fw::BlobError::kOk);
  c->set_shield(true);
  EXPECT_TRUE(c->shield());
  std::uint32_t tick = 1;
  (void)c->step(sensors(0.0f, 200.0f, 50.0f, tick++));
  EXPECT_FALSE(c->status().shield_override);
  EXPECT_FALSE(c->status().rule_flew);
  EXPECT_NE(c->status().last_action, 0.0f);  // the policy ran and flew
  // Boxed in: nothing is admitted, the rule controller (its escape rule) flies.
  (void)c->step(sensors(0.0f, 200.0f, 6.0f, tick++));
  EXPECT_TRUE(c->status().shield_override);
  EXPECT_TRUE(c->status().rule_flew);
  EXPECT_EQ(c->status().overrides, 1u);
  // Open again after a gap in ticks (so the box is forgotten): still the rule's.
  tick += 5;
  for (std::uint32_t k = 0; k < cfg::kShieldHold; ++k) {
    (void)c->step(sensors(0.0f, 200.0f, 50.0f, tick++));
    EXPECT_TRUE(c->status().shield_override) << k;
  }
  EXPECT_EQ(c->status().overrides, 1u + cfg::kShieldHold);
  (void)c->step(sensors(0.0f, 200.0f, 50.0f, tick++));
  EXPECT_FALSE(c->status().shield_override);
  EXPECT_EQ(c->status().overrides, 1u + cfg::kShieldHold);
  c->reset_episode();
  EXPECT_EQ(c->status().overrides, 0u);
}

// The guard's parameters come from the blob (FlightParams, format v2). A
// corridor 30 m wide whose walls the rays see to 36 m ahead: no orbit fits
// beside them, so only the plan of 20 straight ticks passes. The default
// look-ahead (20) admits straight on; a look-ahead of 15 does not. Clearances of
// 50 m refuse even the open ground of a wall 40 m ahead.
TEST(RuleController, GuardParametersComeFromTheFlightParams) {
  fw::SensorSet s = sensors(0.0f, 200.0f);
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    const float b = static_cast<float>(cfg::ray_angle(i));
    const bool side = std::fabs(b) > 0.3f;  // +-22.5 degrees and beyond
    s.ranges_m[i] = side ? std::fmin(50.0f, 15.0f / std::fabs(std::sin(b))) : 50.0f;
  }
  fw::OrbitTracker t = configured();
  t.observe(s);
  EXPECT_TRUE(t.admits(s, 0.0f));
  fw::FlightParams p;
  p.shield_lookahead_ticks = 15;
  fw::OrbitTracker shortsighted;
  shortsighted.configure(p);
  shortsighted.observe(s);
  EXPECT_FALSE(shortsighted.admits(s, 0.0f));

  fw::SensorSet w = sensors(0.0f, 200.0f);
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    const float ux = std::cos(static_cast<float>(cfg::ray_angle(i)));
    w.ranges_m[i] = ux > 1e-3f ? std::fmin(50.0f, 40.0f / ux) : 50.0f;
  }
  fw::FlightParams wide;
  wide.shield_chord_clear_m = 50.0f;
  wide.shield_orbit_clear_m = 50.0f;
  fw::OrbitTracker careful;
  careful.configure(wide);
  careful.observe(w);
  EXPECT_FALSE(careful.admits(w, 0.0f));
  fw::OrbitTracker usual = configured();
  usual.observe(w);
  EXPECT_TRUE(usual.admits(w, 0.0f));
}

// The hold after an override comes from the blob too: 3 steps, or none.
TEST(RuleController, ShieldHoldComesFromTheBlob) {
  for (const std::uint16_t hold : {std::uint16_t{3}, std::uint16_t{0}}) {
    SCOPED_TRACE("hold " + std::to_string(hold));
    fw::FlightParams p;
    p.shield_hold_steps = hold;
    const arcpilot::tools::Bytes blob = arcpilot::test::random_f32_blob(11, p);
    auto c = std::make_unique<fw::Controller>();
    ASSERT_EQ(c->init(blob), fw::BlobError::kOk);
    EXPECT_EQ(c->params().shield_hold_steps, hold);
    c->set_shield(true);
    std::uint32_t tick = 1;
    (void)c->step(sensors(0.0f, 200.0f, 6.0f, tick++));  // boxed in: overridden
    EXPECT_TRUE(c->status().shield_override);
    tick += 5;
    for (std::uint32_t k = 0; k < hold; ++k) {
      (void)c->step(sensors(0.0f, 200.0f, 50.0f, tick++));
      EXPECT_TRUE(c->status().shield_override) << k;
    }
    (void)c->step(sensors(0.0f, 200.0f, 50.0f, tick++));
    EXPECT_FALSE(c->status().shield_override);
    EXPECT_EQ(c->status().overrides, 1u + hold);
  }
}

// Every reason the shield gives, each from the guard's own refusal: a NaN
// command, a wall across the tick's own move, no escape orbit after it; and the
// hold. They are counted by reason since the arm.
class NanCandidates final : public fw::CandidateSource {
 public:
  float candidate(const fw::SensorSet&, float a_n) override {
    return nan_ ? std::numeric_limits<float>::quiet_NaN() : a_n;
  }
  bool nan_ = false;
};

TEST(RuleController, ShieldSaysWhyItOverrode) {
  fw::OrbitTracker t = configured();
  const fw::SensorSet open = sensors(0.0f, 200.0f, 50.0f);
  t.observe(open);
  EXPECT_EQ(t.refusal(open, 0.2f), fw::Refusal::kNone);
  EXPECT_EQ(t.refusal(open, std::numeric_limits<float>::quiet_NaN()), fw::Refusal::kNonFinite);
  fw::OrbitTracker wall = configured();
  const fw::SensorSet close = sensors(0.0f, 200.0f, 6.0f);  // 6 m round: the tick's 3 m move comes within 5 m
  wall.observe(close);
  EXPECT_EQ(wall.refusal(close, 0.0f), fw::Refusal::kChord);
  fw::OrbitTracker ring = configured();
  const fw::SensorSet round = sensors(0.0f, 200.0f, 12.0f);  // 12 m round: the move is clear, no orbit is
  ring.observe(round);
  EXPECT_EQ(ring.refusal(round, 0.0f), fw::Refusal::kNoEscape);

  const arcpilot::tools::Bytes blob = arcpilot::test::random_f32_blob(11);
  auto c = std::make_unique<fw::Controller>();
  ASSERT_EQ(c->init(blob), fw::BlobError::kOk);
  NanCandidates nan;
  c->set_candidate_source(&nan);
  c->set_shield(true);
  std::uint32_t tick = 1;
  const auto step = [&](float range, std::uint32_t gap = 1) {
    tick += gap;
    (void)c->step(sensors(0.0f, 200.0f, range, tick));
    return c->status();
  };
  fw::Status st = step(50.0f);
  EXPECT_TRUE(st.shield_judged);
  EXPECT_FALSE(st.shield_override);
  EXPECT_EQ(st.shield_reason, fw::ShieldReason::kNone);
  nan.nan_ = true;
  st = step(50.0f);
  EXPECT_EQ(st.shield_reason, fw::ShieldReason::kNonFinite);
  EXPECT_TRUE(std::isfinite(st.last_action));  // the network's own output; the NaN was the candidate's
  nan.nan_ = false;
  st = step(6.0f, 5);
  EXPECT_EQ(st.shield_reason, fw::ShieldReason::kChord);
  st = step(12.0f, 5);
  EXPECT_EQ(st.shield_reason, fw::ShieldReason::kNoEscape);
  EXPECT_EQ(st.shield_hold, c->params().shield_hold_steps);
  st = step(50.0f, 5);
  EXPECT_EQ(st.shield_reason, fw::ShieldReason::kHold);
  EXPECT_EQ(st.shield_hold, c->params().shield_hold_steps - 1u);
  EXPECT_EQ(st.overrides, 4u);
  EXPECT_EQ(st.overrides_by_reason, (std::array<std::uint32_t, fw::kShieldReasonCount>{0, 1, 1, 1, 1}));
  // A stale tick holds the command, and the shield gives no verdict on it.
  (void)c->step_stale(++tick);
  EXPECT_FALSE(c->status().shield_judged);
  EXPECT_EQ(c->status().shield_reason, fw::ShieldReason::kNone);
  EXPECT_EQ(c->status().overrides, 4u);
  EXPECT_STREQ(fw::shield_reason_name(fw::ShieldReason::kNoEscape), "no_escape");
  // Not judging: TRACK, and the shield off.
  st = step(50.0f, 5);
  (void)c->step(sensors(0.0f, 10.0f, 50.0f, ++tick));
  EXPECT_EQ(c->status().flight_mode, fw::FlightMode::kTrack);
  EXPECT_FALSE(c->status().shield_judged);
  EXPECT_EQ(c->status().shield_reason, fw::ShieldReason::kNone);
  c->reset_episode();
  EXPECT_EQ(c->status().overrides_by_reason, (std::array<std::uint32_t, fw::kShieldReasonCount>{}));
  c->set_shield(false);
  (void)c->step(sensors(0.0f, 200.0f, 12.0f, ++tick));
  EXPECT_FALSE(c->status().shield_judged);
  EXPECT_FALSE(c->status().shield_override);
}

}  // namespace
