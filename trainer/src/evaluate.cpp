#include "arcpilot/trainer/evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "arcpilot/fw/controller.hpp"
#include "arcpilot/trainer/sensor_path.hpp"
#include "arcpilot/world/episode.hpp"
#include "arcpilot/world/start.hpp"
#include "arcpilot/world/target.hpp"

namespace arcpilot::trainer {

std::string trajectory_header() {
  std::string h = "episode,uav,tick,x,y,psi,target_x,target_y,chi,d0";
  for (int i = 1; i <= 9; ++i) h += ",d" + std::to_string(i);
  h += ",a_n,a_lat,reward,r_los,r_obstacle,r_terminal,r_action,outcome";
  return h;
}

EvalSummary evaluate(std::span<const std::uint8_t> blob, const world::Layout& layout, const EvalOptions& opt) {
  // The controller is large (scratch for both number types): keep it off the stack.
  auto ctrl = std::make_unique<fw::Controller>();
  const fw::BlobError e = ctrl->init(blob);
  if (e != fw::BlobError::kOk) throw std::runtime_error(std::string("blob rejected: ") + fw::blob_error_message(e));
  const fw::FlightParams fp = ctrl->params();

  EvalSummary sum;
  double first_capture_sum = 0, near_ticks = 0, after_ticks = 0, d0_sum = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint32_t ep = 0; ep < opt.episodes; ++ep) {
    ctrl->reset_episode();
    world::UavState uav = world::episode_start(layout, opt.seed, ep, 0);
    world::TargetState target = world::episode_target(layout, opt.seed, ep);
    world::Outcome end = world::Outcome::kTimeout;
    double a_prev = 0;
    std::int64_t first_capture = -1;
    const bool log = opt.trajectories != nullptr && ep < opt.trajectory_episodes;
    for (std::uint32_t tick = 0; tick < opt.max_ticks; ++tick) {
      const world::Sensors s = world::sense(layout, uav, target.p);
      const fw::Command cmd = ctrl->step(sensor_set_on_bus(s, uav, tick));
      const float a_lat = command_on_bus(cmd.a_lat_mps2);
      const double a_n = static_cast<double>(ctrl->status().last_action);
      const world::UavState prev = uav;
      uav = world::kinematic_step(prev, heading_change_for_command(a_lat, fp));
      target = world::step_target(layout, target, cfg::kDt);
      world::Outcome out = world::step_outcome(layout, {prev.x, prev.y}, {uav.x, uav.y}, target.p, tick + 1,
                                               opt.max_ticks);
      const bool tracking = opt.mode == EvalMode::kTracking;
      if (tracking && out == world::Outcome::kCapture) out = tick + 1 >= opt.max_ticks ? world::Outcome::kTimeout
                                                                                     : world::Outcome::kRunning;
      const world::Sensors after = world::sense(layout, uav, target.p);
      const bool captured_now = after.d0 <= world::kDMin2;
      if (captured_now && first_capture < 0) first_capture = tick + 1;
      if (first_capture >= 0 && tick + 1 > static_cast<std::uint32_t>(first_capture)) {
        after_ticks += 1;
        near_ticks += captured_now ? 1 : 0;
        d0_sum += after.d0;
        sum.max_d0_after_capture = std::max(sum.max_d0_after_capture, after.d0);
      }
      const world::Outcome terminal = (out == world::Outcome::kTimeout) ? world::Outcome::kRunning : out;
      const world::RewardTerms r = world::reward(after, uav.psi, terminal, a_n, a_prev);
      a_prev = a_n;
      ++sum.ticks;
      if (log) {
        auto& o = *opt.trajectories;
        o << ep << ",0," << tick + 1 << ',' << uav.x << ',' << uav.y << ',' << uav.psi << ',' << target.p.x << ','
          << target.p.y << ',' << after.chi << ',' << after.d0;
        for (const double d : after.ranges) o << ',' << d;
        o << ',' << a_n << ',' << a_lat << ',' << r.total << ',' << r.los << ',' << r.obstacle << ',' << r.terminal
          << ',' << r.action << ',' << world::outcome_name(out) << '\n';
      }
      if (out != world::Outcome::kRunning) {
        end = out;
        break;
      }
    }
    ++sum.episodes;
    if (first_capture >= 0) {
      ++sum.captured_once;
      first_capture_sum += static_cast<double>(first_capture);
    }
    // Tracking: success is a first capture in an episode without collision.
    if (opt.mode == EvalMode::kTracking && end != world::Outcome::kCollision && first_capture >= 0) ++sum.successes;
    switch (end) {
      case world::Outcome::kCapture: ++sum.successes; break;
      case world::Outcome::kCollision: ++sum.collisions; break;
      default: ++sum.timeouts; break;
    }
  }
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sum.captured_once > 0) sum.mean_first_capture_tick = first_capture_sum / sum.captured_once;
  if (after_ticks > 0) {
    sum.tracking_ratio = near_ticks / after_ticks;
    sum.mean_d0_after_capture = d0_sum / after_ticks;
  }
  return sum;
}

}  // namespace arcpilot::trainer
