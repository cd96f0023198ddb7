#include "arcpilot/sil/kinematic_dynamics.hpp"

#include "arcpilot/fw/limiter.hpp"

namespace arcpilot::sil {

world::UavState KinematicDynamics::step(double a_lat_mps2, std::vector<world::Vec2>& path) {
  const double a = fw::heading_change_from_lat_acc(static_cast<float>(a_lat_mps2), params_);
  state_ = world::kinematic_step(state_, a);
  path.clear();
  path.push_back({state_.x, state_.y});
  return state_;
}

std::array<double, arch::kRays> KinematicDynamics::ranges() {
  std::array<double, arch::kRays> out{};
  for (std::size_t i = 0; i < arch::kRays; ++i) {
    out[i] = world::cast_ray(layout_, {state_.x, state_.y}, state_.psi + cfg::ray_angle(i),
                             static_cast<double>(params_.ray_range_m));
  }
  return out;
}

}  // namespace arcpilot::sil
