// How the simulated UAV moves under a lateral-acceleration command, and what its
// range sensors read. Two models: the paper's kinematic eq. 14 (shared with the
// trainer) and a rigid body in the Open Dynamics Engine.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/world/world.hpp"

namespace arcpilot::sil {

enum class DynamicsKind { kKinematic, kOde };
// "kinematic" / "ode"; false for anything else.
bool parse_dynamics(std::string_view name, DynamicsKind& out);
const char* dynamics_name(DynamicsKind);

class Dynamics {
 public:
  virtual ~Dynamics() = default;
  virtual void reset(const world::UavState& start) = 0;
  // One control period under a_lat (m/s^2, + turns left). `path` receives the
  // positions passed through, last one = the new position (for the collision test).
  virtual world::UavState step(double a_lat_mps2, std::vector<world::Vec2>& path) = 0;
  virtual world::UavState state() const = 0;
  virtual double speed() const = 0;
  // The nine range readings at the current state.
  virtual std::array<double, arch::kRays> ranges() = 0;
};

std::unique_ptr<Dynamics> make_dynamics(DynamicsKind, const world::Layout&, const fw::FlightParams&);

}  // namespace arcpilot::sil
