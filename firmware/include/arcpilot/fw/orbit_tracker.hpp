// Standoff tracking after capture (docs/CONTROL.md, "Tracking"): the flight mode
// (APPROACH until the first capture, then TRACK, with hysteresis on d0) and the
// rule-based orbit tracker that can fly TRACK instead of the policy.
//
// The orbit law. A full turn of eq. 14 flies a regular polygon whose edges are
// tangent to a circle of radius rho = (V dt / 2) cot(a_max / 2) (the apothem) and
// whose vertices lie at R = V dt / (2 sin(a_max / 2)) < d_min2. So the tracker
// steers each tick's move along the tangent to the rho-circle around where the
// target will be at the end of the tick, on a fixed side:
//
//     psi_d = chi' - side * asin(min(1, rho / d')),   a = clamp(wrap(psi_d - psi))
//
// where (chi', d') is the predicted target seen from the UAV. Once on the polygon
// the law commands the full turn (asin(rho / R) = pi/2 - a_max / 2). Within
// cfg::kTrackLockError of R it locks instead: it picks the action whose full-turn
// orbit is centred on the target, so a static target is orbited at R for good. The target's motion is estimated from
// successive (chi, d0) and the dead-reckoned UAV move: no world position is used.
//
// The airframe's turn. Eq. 14 turns at the tick and then flies straight (the
// kinematic model); a real airframe, and the SIL's ODE body, turns all through the
// tick on an arc of curvature a_lat / V^2, so its full turn is the circle of radius
// rho, centred half a step further on than the polygon's. The tracker keeps a target
// velocity estimate under each model (its own move dead-reckoned either way) and
// flies the one whose innovations are smaller (cfg::kTrackModelForget): then both
// the estimate and the lock are right for the airframe it is on.
//
// Obstacles: the orbit law knows none, so each command must keep the tick's chord
// and a full-turn escape orbit after it clear of the latest surfaces seen (ray
// hits, neighbouring ones joined into segments; arch::kTrackHits of them,
// dead-reckoned); else the nearest fixed action
// (arch::kTrackCandidates) that does; else a full turn away from the side the
// ranges weigh nearer (eq. 20's weights). So the network never runs in TRACK.
// This is a guard for the tracker's own geometry, not the runtime-assurance
// monitor (SPEC §7).
//
// The rule controller (SPEC §7's rule-based pilot, flying alone with
// `--controller rule`) is this tracker flying APPROACH too: approach() steers to
// the open sector nearest the target's bearing (VFH-like: a ray direction is open
// when its range reaches cfg::kRuleOpen, or the target if nearer) under the same
// guard, and act() orbits after capture. The surfaces it remembers on the way in
// stay remembered in TRACK.
//
// No heap; every loop is bounded by arch::kTrackHits, arch::kTrackCandidates or arch::kRays.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/fw/named.hpp"
#include "arcpilot/fw/types.hpp"

namespace arcpilot::fw {

enum class FlightMode : std::uint8_t { kApproach = 0, kTrack = 1 };
// Who flies TRACK: the policy, or the orbit law below.
enum class TrackerKind : std::uint8_t { kPolicy = 0, kOrbit = 1 };

inline constexpr Named<TrackerKind> kTrackerNames[] = {{TrackerKind::kPolicy, "policy"},
                                                       {TrackerKind::kOrbit, "orbit"}};
constexpr const char* tracker_name(TrackerKind k) { return name_of(kTrackerNames, k); }
// False (and `out` untouched) for anything but "policy" or "orbit".
constexpr bool parse_tracker(std::string_view name, TrackerKind& out) { return parse_named(kTrackerNames, name, out); }

const char* flight_mode_name(FlightMode m);

// APPROACH -> TRACK at d0 <= cfg::kCaptureRadius; TRACK -> APPROACH only beyond
// cfg::kTrackRelease (the target is lost, and the policy is the one trained to
// close in again).
class FlightModeSwitch {
 public:
  void reset() { mode_ = FlightMode::kApproach; }
  FlightMode update(float d0_m);
  FlightMode mode() const { return mode_; }

 private:
  FlightMode mode_ = FlightMode::kApproach;
};

// Why the guard refuses a command (kNone: it admits it). kChord: the tick's own
// move comes within the chord clearance of a remembered surface; kNoEscape: no
// escape orbit is clear after it, at once or after a straight run. Both may
// hold; the reason is the one the guard finds first.
enum class Refusal : std::uint8_t { kNone = 0, kNonFinite = 1, kChord = 2, kNoEscape = 3 };

// safe = false: no action keeps an escape orbit clear of the remembered surfaces,
// and a_n is the escape rule's full turn.
struct TrackCommand {
  float a_n = 0;
  bool safe = false;
};

class OrbitTracker {
 public:
  struct Vec {
    float x = 0;  // relative to the UAV, world axes, m
    float y = 0;
  };

  void configure(const FlightParams& p);
  // A new orbit: nothing remembered, no target motion known, no side chosen.
  void reset();
  // Each fresh sensor set of the orbit (finite inputs; the controller checks them
  // first): the surfaces seen and the target's motion.
  void observe(const SensorSet& s);
  // a_n in [-1, 1] for the set last observed.
  TrackCommand act(const SensorSet& s);
  // The rule controller's APPROACH: a_n in [-1, 1] toward the target, guarded alike.
  TrackCommand approach(const SensorSet& s);
  // approach()'s heading law alone, before the guard (rad, within +-a_max); it
  // updates the detour side as approach() does.
  float approach_heading(const SensorSet& s);
  // The firmware shield's monitor (controller.hpp): whether the policy's a_n for
  // the set last observed keeps the guard's plans (approach()'s, the longer ones
  // included) clear of the remembered surfaces, and if not, why. A non-finite a_n
  // never passes.
  Refusal refusal(const SensorSet& s, float a_n);
  bool admits(const SensorSet& s, float a_n) { return refusal(s, a_n) == Refusal::kNone; }
  // A new orbit after an approach flown by approach(): the side is chosen again,
  // the surfaces and the target's motion stay known.
  void begin_orbit() { side_ = 0; }

  // +1: the target is kept on the left (counter-clockwise), -1: right; 0 before the first act().
  int side() const { return side_; }
  float target_vx() const { return vx_[model_]; }
  float target_vy() const { return vy_[model_]; }
  // True once the arc model explains the own motion better than eq. 14.
  bool arc_model() const { return model_ == kArc; }

 private:
  struct Seg {
    Vec a;
    Vec b;  // == a: a lone hit
  };
  // `move`: the own move since the previous set, under the model flown.
  void remember_hits(const SensorSet& s, bool continuous, Vec move);
  void push(const Seg& g);
  // hits_ indices within reach this tick.
  static_assert(arch::kTrackHits < 256);
  struct Near {
    std::array<std::uint8_t, arch::kTrackHits> i{};
    std::size_t n = 0;
  };
  // The surfaces that last failed the chord, the left and the right orbit
  // (kTrackHits: none yet).
  using Killers = std::array<std::uint8_t, 3>;
  // Whether heading change a keeps the tick's chord and one full-turn orbit after
  // it their clearances from every remembered surface (stops at the first miss).
  // The tick after heading change a from psi, under the model flown: its end, the
  // new heading's unit vector u and normal n, and the point the two full-turn
  // orbit centres sit rho either side of (along n).
  struct Tick {
    Vec end;
    Vec u;
    Vec n;
    Vec base;
  };
  Tick tick_after(float psi, float a) const;
  // `rule`: the rule controller's clearances, else the tracker's. kChord: the
  // tick's own move is blocked (so is every plan after it); kOrbit: no orbit
  // (found first: the move may be blocked too).
  enum class Check : std::uint8_t { kClear, kChord, kOrbit };
  Check passes(float psi, float a, const Near& near, Killers& kill, bool rule) const;
  // The rule controller's longer plans: after the tick, cfg::kRuleStraightTicks
  // straight ticks and then the orbit, each against the surfaces in `near`.
  bool passes_later(float psi, float a, const Near& near) const;
  float annulus_clearance(Vec c, const Seg& g) const;
  float desired(float psi, float px, float py) const;
  // want if it passes, else the nearest fixed action that does, else the escape rule.
  // `rule`: the rule controller's approach: its clearances, and passes_later() admits too.
  TrackCommand guarded(const SensorSet& s, float want, bool rule);
  // The surfaces within reach of passes() (near) and of passes_later() (far, when `later`).
  void within_reach(bool later, Near& near, Near& far) const;
  // The arc model's lock: the action whose full-turn circle after this tick is
  // centred nearest (px, py); false when none is within cfg::kTrackLockError.
  bool arc_lock(float psi, float px, float py, float& a) const;
  // a_n when no action passes: a rule, so that TRACK never needs the network.
  float escape(const SensorSet& s, float want) const;

  FlightParams p_{};
  float step_m_ = 0;        // V dt
  float apothem_m_ = 0;     // rho
  float circum_m_ = 0;      // R
  float reach2_ = 0;        // squared distance beyond which a surface passes every check of passes()
  float later_reach2_ = 0;  // ... and of passes_later()
  int side_ = 0;
  int detour_ = 0;  // approach(): the side of the latest detour, +1 left, -1 right, 0 none
  bool have_prev_ = false;
  std::uint32_t prev_tick_ = 0;
  float prev_rx_ = 0;  // target relative to the UAV at the previous tick, m
  float prev_ry_ = 0;
  float prev_psi_ = 0;
  static constexpr std::size_t kKinematic = 0;
  static constexpr std::size_t kArc = 1;
  std::size_t model_ = kKinematic;
  std::array<float, 2> vx_{};  // estimated target velocity under each model, m/s
  std::array<float, 2> vy_{};
  std::array<float, 2> err_{};                   // forgetful mean squared innovation of each estimate
  std::array<Seg, arch::kTrackHits> hits_{};     // surfaces seen, within cfg::kTrackKeep
  std::array<float, arch::kTrackHits> near2_{};  // hits_[i]'s squared distance from here, this tick
  std::size_t hits_n_ = 0;
};

}  // namespace arcpilot::fw
