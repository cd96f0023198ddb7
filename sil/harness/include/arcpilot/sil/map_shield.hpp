// The reference monitor (docs/SHIELD.md): a shield that reads the layout's true
// geometry and the UAV's true state instead of nine rays. It wraps the pilot's
// FlightComputer and lets a command fly only when an escape plan is clear from the
// state it leads to; otherwise the plan committed last tick flies on.
//
// An escape plan from a state: k ticks of full turn to one side (0 <= k <= turn_max),
// then straight on for j ticks (0 <= j <= straight_max), then the full turn to
// either side for ever (a regular polygon of eq. 14). It is clear
// when every tick's chord keeps d_min1 + margin from every obstacle and wall. A plan
// committed from state s stays clear from the state its first action leads to (the
// same plan, a tick shorter), so once one is held the UAV never collides, whatever
// the pilot asks: the Simplex argument, here with a perfect map.
//
// What it is for: with a perfect map it bounds what any monitor keeping this
// invariant can let through. Its success rate against the unshielded pilot's is the
// cost of the invariant itself; a sensed shield can only lose more. Kinematic model
// only: the plans are eq. 14's. Host only; the firmware has no map.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/sil/dynamics.hpp"
#include "arcpilot/sil/episode.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::sil {

// What the monitor believes about the ground: a clearance it may rely on.
class ShieldMap {
 public:
  virtual ~ShieldMap() = default;
  // A new episode, then each tick's sensor set at the true state.
  virtual void reset() {}
  virtual void observe(const fw::SensorSet&, const world::UavState&) {}
  virtual double lower_bound(world::Vec2 p) const = 0;
  // Whether lower_bound(p) >= need (a map may answer it faster).
  virtual bool clear_by(world::Vec2 p, double need) const { return lower_bound(p) >= need; }
  // True when lower_bound is cheap far out, so an orbit may be cleared by one
  // look-up at its centre; false: each chord of its first lap is checked.
  virtual bool far_lookups() const { return true; }
};

// The truth: a lower bound of world::clearance anywhere in the arena, from exact
// values on a grid less the distance to the nearest node (clearance is 1-Lipschitz).
class ClearanceGrid final : public ShieldMap {
 public:
  ClearanceGrid(const world::Layout& layout, double cell_m);
  double lower_bound(world::Vec2 p) const override;
  // The grid's answer where it is sure; the exact clearance where the bound's slack
  // (up to a cell diagonal) could decide it.
  bool clear_by(world::Vec2 p, double need) const override;

 private:
  const world::Layout& layout_;
  double cell_;
  int n_;  // nodes per side
  std::vector<float> c_;
};

// What the rays have shown this episode: each tick's hits, neighbouring ones closer
// than `join_m` joined into segments, kept within `keep_m` of the UAV. Ground no ray
// has hit counts as free, so this is a model of a sensed shield, not a bound: it can
// be wrong, and then its plans can fail.
class RayEvidence final : public ShieldMap {
 public:
  RayEvidence(double join_m, double keep_m) : join_(join_m), keep_(keep_m) {}
  void reset() override { segs_.clear(); }
  void observe(const fw::SensorSet& s, const world::UavState& u) override;
  double lower_bound(world::Vec2 p) const override;

 private:
  struct Seg {
    world::Vec2 a, b;
  };
  double join_, keep_;
  std::vector<Seg> segs_;
};

// Ground the rays have swept: a 1 m grid of unknown, seen-free and hit cells. Free
// are the cells each ray passed through, the strip between a ray and the same ray a
// tick earlier, and (fan_shrink > 0) the fan between neighbouring rays out to that
// share of the shorter one. lower_bound is the distance to the nearest cell not seen
// free (up to a cap): unknown ground counts as blocked. It assumes obstacles too big
// and too blunt to hide between rays 3 m apart (docs/SHIELD.md).
class SeenGrid final : public ShieldMap {
 public:
  SeenGrid(double size_m, double fan_shrink, double cap_m);
  void reset() override;
  void observe(const fw::SensorSet& s, const world::UavState& u) override;
  double lower_bound(world::Vec2 p) const override;
  bool clear_by(world::Vec2 p, double need) const override;
  bool far_lookups() const override { return false; }

 private:
  enum : std::uint8_t { kUnknown = 0, kFree = 1, kHit = 2 };
  void mark(world::Vec2 p, std::uint8_t v);
  // Distance from p to the nearest cell not seen free, capped at `radius`; it stops
  // early once below `enough`. -1 for a non-finite p.
  double nearest_unfree(world::Vec2 p, double radius, double enough) const;
  void fill(world::Vec2 a, world::Vec2 b, world::Vec2 c, world::Vec2 d);  // the quad a-b-c-d, as free
  int n_;
  double fan_, cap_;
  std::vector<std::uint8_t> cell_;
  bool have_prev_ = false;
  world::Vec2 prev_p_{};
  std::array<double, arch::kRays> prev_d_{};
  std::array<world::Vec2, arch::kRays> prev_dir_{};
};

enum class ShieldMapKind { kTruth, kRays, kSeen };
inline const char* shield_map_name(ShieldMapKind k) {
  return k == ShieldMapKind::kTruth ? "map" : (k == ShieldMapKind::kRays ? "rays" : "seen");
}

struct MapShieldOptions {
  ShieldMapKind map = ShieldMapKind::kTruth;
  double join_m = 25.0;             // rays: neighbouring hits closer than this are one surface
  double keep_m = 150.0;            // rays: evidence farther than this is dropped
  double fan_shrink = 0.0;          // seen: share of the shorter neighbouring ray taken as a free fan
  std::uint32_t turn_max = 20;      // ticks of full turn the plan may start with
  std::uint32_t straight_max = 20;  // ticks of straight flight before the escape turn
  double margin_m = 0.5;            // kept over d_min1 along every chord
  double grid_cell_m = 0.5;
  // Recovery: the action nearest the pilot's (of a_n = -1, -0.75, ..., 1) that keeps
  // a plan, before the committed plan's own next action.
  bool nearest = true;
  // Predict the airframe as an arc per tick (the ODE body, a real aircraft) rather
  // than eq. 14's turn-then-move.
  bool arc_model = false;
};

struct EscapePlan {
  std::uint32_t turn = 0;  // ticks of full turn first, to turn_side
  int turn_side = 0;
  std::uint32_t straight = 0;
  int side = 0;  // of the final orbit: +1 left, -1 right; 0: no plan
  bool valid() const { return side != 0; }
  // Heading-change sign of its first action (0: straight), and the plan after it.
  int first() const { return turn > 0 ? turn_side : (straight > 0 ? 0 : side); }
  EscapePlan next() const;
};

class MapShield final : public FlightComputer {
 public:
  // `dyn` is the airframe the episode loop steps: its state() is the state the
  // command is judged from. The layout and dyn must outlive the shield.
  MapShield(FlightComputer& pilot, const world::Layout& layout, const Dynamics& dyn, const MapShieldOptions& opt);

  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) override;
  std::uint64_t missed_deadlines() const override { return pilot_.missed_deadlines(); }

  // Ticks the recovery flew in the current episode.
  std::uint32_t episode_overrides() const { return overrides_; }
  ShieldState shield_state() const override {
    return overrides_ > overrides_before_ ? ShieldState::kOverride : ShieldState::kPass;
  }
  // The episode's start had no clear plan: outside the model, nothing protected it.
  bool start_unprotected() const { return start_unprotected_; }
  // A plan is held for the state the last command flies to.
  bool holding() const { return plan_.valid(); }
  // The episode just flown, as the shield saw it: overrides, and whether it went unprotected.
  void annotate(EpisodeResult& r) const {
    r.interventions = overrides_;
    r.unprotected_start = start_unprotected_;
    r.ended_unprotected = !holding();
  }

  // For tests: the first clear plan (fewest turn ticks, then shortest straight,
  // then `prefer`'s side) from s.
  EscapePlan find_plan(const world::UavState& s, int prefer) const;
  bool chord_clear(world::Vec2 a, world::Vec2 b) const;

 private:
  float command_for(double heading_change) const;
  bool orbit_clear(const world::UavState& s, int side) const;
  world::UavState advance(const world::UavState& s, double a) const;
  // Straight-then-orbit plans from s.
  EscapePlan find_straight_plan(world::UavState s, int prefer) const;

  FlightComputer& pilot_;
  const Dynamics& dyn_;
  MapShieldOptions opt_;
  std::unique_ptr<ShieldMap> map_;
  fw::FlightParams fp_{};
  double full_turn_ = 0;  // heading change of a full-turn command as the bus delivers it
  float full_lat_ = 0;    // that command
  double need_ = 0;       // d_min1 + margin
  double sagitta_ = 0;    // of a full-turn arc over its chord
  EscapePlan plan_{};     // committed: from the state being flown from
  std::uint32_t overrides_ = 0;
  std::uint32_t overrides_before_ = 0;  // overrides_ as the latest exchange began
  bool start_unprotected_ = false;
};

}  // namespace arcpilot::sil
