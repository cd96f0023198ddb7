#include "arcpilot/sil/ode_dynamics.hpp"

#include <cmath>
#include <limits>
#include <mutex>

namespace arcpilot::sil {
namespace {

void init_ode_once() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
}

}  // namespace

struct OdeDynamics::MeshData {
  std::vector<dReal> vertices;  // x, y, z per vertex
  std::vector<dTriIndex> triangles;
  dTriMeshDataID data = nullptr;
  ~MeshData() {
    if (data) dGeomTriMeshDataDestroy(data);
  }
};

OdeDynamics::OdeDynamics(const world::Layout& layout, const fw::FlightParams& params, OdeParams ode)
    : params_(params), ode_(ode) {
  init_ode_once();
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, 0);
  space_ = dSimpleSpaceCreate(nullptr);

  body_ = dBodyCreate(world_);
  dMass m;
  dMassSetSphereTotal(&m, ode_.mass_kg, 0.5);
  dBodySetMass(body_, &m);
  plane_ = dJointCreatePlane2D(world_, nullptr);
  dJointAttach(plane_, body_, nullptr);

  const double h = ode_.obstacle_height_m;
  for (const auto& c : layout.circles) {
    dGeomID g = dCreateCylinder(space_, c.r, h);  // axis along z
    dGeomSetPosition(g, c.c.x, c.c.y, 0);
    geoms_.push_back(g);
  }
  for (const auto& p : layout.polygons) add_polygon(p);
  // Walls: four thick boxes just outside the arena.
  const double s = layout.size, t = 50;
  const struct {
    double x, y, lx, ly;
  } walls[] = {{-t / 2, s / 2, t, s + 2 * t},
               {s + t / 2, s / 2, t, s + 2 * t},
               {s / 2, -t / 2, s + 2 * t, t},
               {s / 2, s + t / 2, s + 2 * t, t}};
  for (const auto& w : walls) {
    dGeomID g = dCreateBox(space_, w.lx, w.ly, h);
    dGeomSetPosition(g, w.x, w.y, 0);
    geoms_.push_back(g);
  }
  ray_ = dCreateRay(nullptr, params_.ray_range_m);
  dGeomRaySetClosestHit(ray_, 1);
}

OdeDynamics::~OdeDynamics() {
  dGeomDestroy(ray_);
  for (dGeomID g : geoms_) dGeomDestroy(g);
  dSpaceDestroy(space_);
  dWorldDestroy(world_);  // destroys the body and the joint
}

void OdeDynamics::add_polygon(const world::Polygon& poly) {
  // A prism over the (CCW) polygon as a triangle mesh: ODE's ray-trimesh test is
  // exact, while its ray-convex test misreports hits on 0.16. It computes in
  // float32, so the vertices are local to the centroid to keep them small.
  auto d = std::make_unique<MeshData>();
  const std::size_t n = poly.v.size();
  const double hh = ode_.obstacle_height_m / 2;
  world::Vec2 c{0, 0};
  for (const auto& v : poly.v) c = c + (1.0 / static_cast<double>(n)) * v;
  for (const auto& pv : poly.v) {
    const world::Vec2 v = pv - c;
    d->vertices.insert(d->vertices.end(), {v.x, v.y, -hh, v.x, v.y, hh});
  }
  auto tri = [&](std::size_t i0, std::size_t i1, std::size_t i2) {
    d->triangles.insert(d->triangles.end(),
                        {static_cast<dTriIndex>(i0), static_cast<dTriIndex>(i1), static_cast<dTriIndex>(i2)});
  };
  for (std::size_t i = 0; i < n; ++i) {  // sides, wound outward
    const std::size_t j = (i + 1) % n;
    tri(2 * i, 2 * j, 2 * j + 1);
    tri(2 * i, 2 * j + 1, 2 * i + 1);
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {  // top and bottom fans
    tri(1, 2 * i + 1, 2 * (i + 1) + 1);
    tri(0, 2 * (i + 1), 2 * i);
  }
  d->data = dGeomTriMeshDataCreate();
  dGeomTriMeshDataBuildDouble(d->data, d->vertices.data(), 3 * sizeof(dReal), static_cast<int>(2 * n),
                              d->triangles.data(), static_cast<int>(d->triangles.size()), 3 * sizeof(dTriIndex));
  dGeomID g = dCreateTriMesh(space_, d->data, nullptr, nullptr, nullptr);
  dGeomSetPosition(g, c.x, c.y, 0);
  geoms_.push_back(g);
  meshes_.push_back(std::move(d));
}

void OdeDynamics::reset(const world::UavState& start) {
  const double v = params_.speed_mps;
  dBodySetPosition(body_, start.x, start.y, 0);
  dBodySetLinearVel(body_, v * std::cos(start.psi), v * std::sin(start.psi), 0);
  dBodySetAngularVel(body_, 0, 0, 0);
  dBodySetForce(body_, 0, 0, 0);
  psi_ = start.psi;
}

world::UavState OdeDynamics::step(double a_lat_mps2, std::vector<world::Vec2>& path) {
  path.clear();
  if (!std::isfinite(a_lat_mps2)) {
    // No command is no flight: judged lost, as the kinematic model's NaN state is
    // (a collision), and never handed to ODE, which aborts on a NaN force.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    path.push_back({nan, nan});
    return {nan, nan, nan};
  }
  const double dt = params_.dt_s;
  const auto steps = static_cast<int>(std::lround(dt / ode_.physics_step_s));
  const double m = ode_.mass_kg, v_hold = params_.speed_mps;
  for (int i = 0; i < steps; ++i) {
    const dReal* v = dBodyGetLinearVel(body_);
    const double s = std::hypot(v[0], v[1]);
    const double ux = s > 1e-9 ? v[0] / s : std::cos(psi_);
    const double uy = s > 1e-9 ? v[1] / s : std::sin(psi_);
    const double along = m * ode_.speed_hold_gain * (v_hold - s);
    const double across = m * a_lat_mps2;  // + to the left of the velocity
    dBodyAddForce(body_, along * ux - across * uy, along * uy + across * ux, 0);
    dWorldStep(world_, ode_.physics_step_s);
    const dReal* p = dBodyGetPosition(body_);
    path.push_back({p[0], p[1]});
  }
  psi_ = state().psi;
  return state();
}

world::UavState OdeDynamics::state() const {
  const dReal* p = dBodyGetPosition(body_);
  const dReal* v = dBodyGetLinearVel(body_);
  const double s = std::hypot(v[0], v[1]);
  return {p[0], p[1], s > 1e-9 ? std::atan2(v[1], v[0]) : psi_};
}

double OdeDynamics::speed() const {
  const dReal* v = dBodyGetLinearVel(body_);
  return std::hypot(v[0], v[1]);
}

double OdeDynamics::cast_ray(world::Vec2 origin, double angle, double range) {
  dGeomRaySetLength(ray_, range);
  dGeomRaySet(ray_, origin.x, origin.y, 0, std::cos(angle), std::sin(angle), 0);
  double best = range;
  for (dGeomID g : geoms_) {
    dContactGeom c;
    if (dCollide(ray_, g, 1, &c, sizeof(dContactGeom)) > 0 && c.depth < best) best = c.depth;
  }
  return best;
}

std::array<double, arch::kRays> OdeDynamics::ranges() {
  const world::UavState s = state();
  std::array<double, arch::kRays> out{};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    out[i] = cast_ray({s.x, s.y}, s.psi + cfg::ray_angle(i), params_.ray_range_m);
  }
  return out;
}

}  // namespace arcpilot::sil
