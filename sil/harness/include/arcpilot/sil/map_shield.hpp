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

#include <cstdint>
#include <vector>

#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/sil/dynamics.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::sil {

// A lower bound of world::clearance anywhere in the arena: exact values on a grid,
// less the distance to the nearest node (clearance is 1-Lipschitz).
class ClearanceGrid {
 public:
  ClearanceGrid(const world::Layout& layout, double cell_m);
  double lower_bound(world::Vec2 p) const;

 private:
  double cell_;
  int n_;  // nodes per side
  std::vector<float> c_;
};

struct MapShieldOptions {
  std::uint32_t turn_max = 20;      // ticks of full turn the plan may start with
  std::uint32_t straight_max = 20;  // ticks of straight flight before the escape turn
  double margin_m = 0.5;            // kept over d_min1 along every chord
  double grid_cell_m = 0.5;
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
  // The episode's start had no clear plan: outside the model, nothing protected it.
  bool start_unprotected() const { return start_unprotected_; }

  // For tests: the first clear plan (fewest turn ticks, then shortest straight,
  // then `prefer`'s side) from s.
  EscapePlan find_plan(const world::UavState& s, int prefer) const;
  bool chord_clear(world::Vec2 a, world::Vec2 b) const;

 private:
  float command_for(double heading_change) const;
  bool orbit_clear(const world::UavState& s, int side) const;
  // Straight-then-orbit plans from s.
  EscapePlan find_straight_plan(world::UavState s, int prefer) const;

  FlightComputer& pilot_;
  const Dynamics& dyn_;
  MapShieldOptions opt_;
  ClearanceGrid grid_;
  fw::FlightParams fp_{};
  double full_turn_ = 0;  // heading change of a full-turn command as the bus delivers it
  float full_lat_ = 0;    // that command
  double need_ = 0;       // d_min1 + margin
  EscapePlan plan_{};     // committed: from the state being flown from
  std::uint32_t overrides_ = 0;
  bool start_unprotected_ = false;
};

}  // namespace arcpilot::sil
