// The paper's kinematic model (eq. 14), shared by trainer and SIL.
#pragma once

#include "arcpilot/world/layout.hpp"

namespace arcpilot::world {

struct UavState {
  double x = 0;
  double y = 0;
  double psi = 0;  // heading, world frame, (-pi, pi]
};

// Maps to (-pi, pi].
double wrap_angle(double a);

// psi <- wrap(psi + a); x += V dt cos psi; y += V dt sin psi (new heading).
// heading_change is a = a_n * a_max; it is not clipped here.
UavState kinematic_step(const UavState& s, double heading_change);

}  // namespace arcpilot::world
