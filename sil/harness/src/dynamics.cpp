#include "arcpilot/sil/dynamics.hpp"

#include "arcpilot/sil/kinematic_dynamics.hpp"
#include "arcpilot/sil/ode_dynamics.hpp"

namespace arcpilot::sil {

bool parse_dynamics(std::string_view name, DynamicsKind& out) {
  if (name == "kinematic") {
    out = DynamicsKind::kKinematic;
    return true;
  }
  if (name == "ode") {
    out = DynamicsKind::kOde;
    return true;
  }
  return false;
}

const char* dynamics_name(DynamicsKind k) { return k == DynamicsKind::kOde ? "ode" : "kinematic"; }

std::unique_ptr<Dynamics> make_dynamics(DynamicsKind kind, const world::Layout& layout,
                                        const fw::FlightParams& params) {
  if (kind == DynamicsKind::kOde) return std::make_unique<OdeDynamics>(layout, params);
  return std::make_unique<KinematicDynamics>(layout, params);
}

}  // namespace arcpilot::sil
