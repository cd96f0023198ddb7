// Target motion: constant speed and heading, specular reflection off walls and
// obstacles.
#pragma once

#include "arcpilot/world/layout.hpp"

namespace arcpilot::world {

struct TargetState {
  Vec2 p;
  double heading = 0;
  double speed = 0;
};

// Advances by speed*dt along the heading, reflecting at every surface met (at most
// kTargetMaxBounces per call); the target never enters an obstacle.
TargetState step_target(const Layout& layout, const TargetState& s, double dt);

}  // namespace arcpilot::world
