// The paper's eq. 14 behind the Dynamics interface: the command is turned back
// into a heading change by the firmware's own inverse of its limiter mapping,
// then the world model's kinematic step moves the UAV (the trainer's code path).
#pragma once

#include "arcpilot/sil/dynamics.hpp"

namespace arcpilot::sil {

class KinematicDynamics final : public Dynamics {
 public:
  KinematicDynamics(const world::Layout& layout, const fw::FlightParams& params) : layout_(layout), params_(params) {}

  void reset(const world::UavState& start) override { state_ = start; }
  world::UavState step(double a_lat_mps2, std::vector<world::Vec2>& path) override;
  world::UavState state() const override { return state_; }
  double speed() const override { return static_cast<double>(params_.speed_mps); }
  std::array<double, arch::kRays> ranges() override;

 private:
  const world::Layout& layout_;
  fw::FlightParams params_;
  world::UavState state_{};
};

}  // namespace arcpilot::sil
