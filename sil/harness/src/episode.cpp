#include "arcpilot/sil/episode.hpp"

#include <algorithm>
#include <cmath>

#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/fw/named.hpp"
#include "arcpilot/world/world_config.hpp"

namespace arcpilot::sil {

namespace {
constexpr fw::Named<EvalMode> kModeNames[] = {{EvalMode::kCapture, "capture"}, {EvalMode::kTracking, "tracking"}};
static_assert(cfg::kCaptureRadius == world::kDMin2, "the firmware's TRACK entry is SPEC's capture distance");
}  // namespace

bool parse_mode(std::string_view name, EvalMode& out) { return fw::parse_named(kModeNames, name, out); }
const char* mode_name(EvalMode m) { return fw::name_of(kModeNames, m); }

std::string trajectory_header() {
  std::string h = "episode,uav,tick,x,y,psi,target_x,target_y,chi,d0";
  for (std::size_t i = 1; i <= arch::kRays; ++i) h += ",d" + std::to_string(i);
  h += ",a_n,a_lat,reward,r_los,r_obstacle,r_terminal,r_action,outcome,shield";
  return h;
}

namespace {

world::Sensors measure(Dynamics& dyn, const world::UavState& u, world::Vec2 target) {
  world::Sensors s;
  s.ranges = dyn.ranges();
  const world::Vec2 rel = target - world::Vec2{u.x, u.y};
  s.d0 = world::norm(rel);
  s.chi = world::wrap_angle(std::atan2(rel.y, rel.x));
  return s;
}

fw::SensorSet to_sensor_set(const world::Sensors& s, const world::UavState& u, double speed, std::uint32_t tick) {
  fw::SensorSet out;
  out.tick = tick;
  out.psi_rad = static_cast<float>(u.psi);
  out.speed_mps = static_cast<float>(speed);
  out.chi_rad = static_cast<float>(s.chi);
  out.d0_m = static_cast<float>(s.d0);
  for (std::size_t i = 0; i < arch::kRays; ++i) out.ranges_m[i] = static_cast<float>(s.ranges[i]);
  return out;
}

// Collision along the whole path of the tick (ODE gives the physics sub-steps),
// capture at its end.
world::Outcome tick_outcome(const world::Layout& layout, world::Vec2 prev, const std::vector<world::Vec2>& path,
                            world::Vec2 target) {
  world::Vec2 a = prev;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (world::clearance(layout, path[i]) <= world::kDMin1 || world::segment_blocked(layout, a, path[i])) {
      return world::Outcome::kCollision;
    }
    a = path[i];
  }
  return world::step_outcome(layout, a, path.back(), target);
}

}  // namespace

EpisodeResult run_episode(const world::Layout& layout, Dynamics& dyn, FlightComputer& fc, std::uint64_t episode,
                          const EpisodeOptions& opt, std::ostream* traj) {
  const fw::FlightParams fp;  // the world applies commands with SPEC's airframe values
  EpisodeResult res;
  res.episode = episode;
  world::UavState uav = world::episode_start(layout, opt.seed, episode, 0);
  world::TargetState target = world::episode_target(layout, opt.seed, episode);
  dyn.reset(uav);
  std::vector<world::Vec2> path;
  double a_prev = 0;
  if (traj != nullptr) traj->precision(10);  // sub-micrometre: logs are data, not a summary
  res.outcome = world::Outcome::kTimeout;
  for (std::uint32_t tick = 0; tick < opt.max_ticks; ++tick) {
    const world::Sensors s = measure(dyn, uav, target.p);
    const auto sim_ms = static_cast<std::uint32_t>(tick * 1000.0 * static_cast<double>(fp.dt_s));
    const fw::Command cmd = fc.exchange(to_sensor_set(s, uav, dyn.speed(), tick), sim_ms, tick == 0);
    const world::UavState prev = uav;
    uav = dyn.step(cmd.a_lat_mps2, path);
    target = world::step_target(layout, target, static_cast<double>(fp.dt_s));

    world::Outcome out = tick_outcome(layout, {prev.x, prev.y}, path, target.p);
    if (out == world::Outcome::kRunning && tick + 1 >= opt.max_ticks) out = world::Outcome::kTimeout;
    const bool tracking = opt.mode == EvalMode::kTracking;
    if (tracking && out == world::Outcome::kCapture) {
      out = tick + 1 >= opt.max_ticks ? world::Outcome::kTimeout : world::Outcome::kRunning;
    }

    const world::Sensors after = measure(dyn, uav, target.p);
    const bool near = after.d0 <= world::kDMin2;
    if (near && res.first_capture_tick < 0) {
      res.first_capture_tick = tick + 1;
    } else if (res.first_capture_tick >= 0) {
      ++res.ticks_after_capture;
      res.near_ticks_after_capture += near ? 1u : 0u;
      res.d0_sum_after_capture += after.d0;
      res.d0_max_after_capture = std::max(res.d0_max_after_capture, after.d0);
    }
    // The action as the airframe applied it, in the network's units.
    const double a_n = static_cast<double>(fw::heading_change_from_lat_acc(cmd.a_lat_mps2, fp)) /
                       static_cast<double>(fp.action_max_rad);
    const world::Outcome terminal = out == world::Outcome::kTimeout ? world::Outcome::kRunning : out;
    const world::RewardTerms r = world::reward(after, uav.psi, terminal, a_n, a_prev);
    a_prev = a_n;
    res.total_reward += r.total;
    res.steps = tick + 1;
    if (traj != nullptr) {
      auto& o = *traj;
      o << episode << ",0," << tick + 1 << ',' << uav.x << ',' << uav.y << ',' << uav.psi << ',' << target.p.x << ','
        << target.p.y << ',' << after.chi << ',' << after.d0;
      for (const double d : after.ranges) o << ',' << d;
      o << ',' << a_n << ',' << cmd.a_lat_mps2 << ',' << r.total << ',' << r.los << ',' << r.obstacle << ','
        << r.terminal << ',' << r.action << ',' << world::outcome_name(out) << ','
        << shield_state_name(fc.shield_state()) << '\n';
    }
    if (out != world::Outcome::kRunning) {
      res.outcome = out;
      break;
    }
  }
  if (opt.mode == EvalMode::kTracking) {
    res.success = res.outcome != world::Outcome::kCollision && res.first_capture_tick >= 0;
  } else {
    res.success = res.outcome == world::Outcome::kCapture;
  }
  return res;
}

}  // namespace arcpilot::sil
