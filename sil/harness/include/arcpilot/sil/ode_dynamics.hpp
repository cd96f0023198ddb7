// The UAV as a rigid body in the Open Dynamics Engine: held to the plane by a
// Plane2D joint, a speed-hold force along its velocity and the commanded lateral
// force m*a_lat across it, 20 ms physics steps (dWorldStep, deterministic).
// Obstacles and walls are ODE geoms and the nine range sensors ODE rays.
#pragma once

#include <ode/ode.h>

#include <array>
#include <memory>
#include <vector>

#include "arcpilot/sil/dynamics.hpp"

namespace arcpilot::sil {

struct OdeParams {
  double mass_kg = 1.0;
  double physics_step_s = 0.02;   // SPEC §5
  double speed_hold_gain = 2.0;   // 1/s: force m*k*(V - |v|) along the velocity
  double obstacle_height_m = 20;  // prisms and cylinders span z in [-h/2, h/2]
};

class OdeDynamics final : public Dynamics {
 public:
  OdeDynamics(const world::Layout& layout, const fw::FlightParams& params, OdeParams ode = {});
  ~OdeDynamics() override;
  OdeDynamics(const OdeDynamics&) = delete;
  OdeDynamics& operator=(const OdeDynamics&) = delete;

  void reset(const world::UavState& start) override;
  world::UavState step(double a_lat_mps2, std::vector<world::Vec2>& path) override;
  world::UavState state() const override;
  double speed() const override;
  std::array<double, arch::kRays> ranges() override;

  // One ray from `origin` along world angle `angle`, against the ODE geoms only.
  double cast_ray(world::Vec2 origin, double angle, double range);

 private:
  struct MeshData;  // ODE keeps pointers to a mesh's vertices and triangles
  void add_polygon(const world::Polygon& poly);

  fw::FlightParams params_;
  OdeParams ode_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dBodyID body_ = nullptr;
  dJointID plane_ = nullptr;
  dGeomID ray_ = nullptr;
  std::vector<dGeomID> geoms_;
  std::vector<std::unique_ptr<MeshData>> meshes_;
  double psi_ = 0;  // heading of the velocity, kept when the speed is ~0
};

}  // namespace arcpilot::sil
