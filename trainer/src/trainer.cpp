#include "arcpilot/trainer/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "arcpilot/fw/limiter.hpp"
#include "arcpilot/fw/observation.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/trainer/sensor_path.hpp"
#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/start.hpp"
#include "arcpilot/world/target.hpp"

namespace arcpilot::trainer {

std::uint32_t EpisodeLog::steps() const {
  std::uint32_t n = 0;
  for (const auto& u : uavs) n += u.steps;
  return n;
}
double EpisodeLog::reward() const {
  double s = 0;
  for (const auto& u : uavs) s += u.reward;
  return uavs.empty() ? 0 : s / static_cast<double>(uavs.size());
}
double EpisodeLog::average_reward() const {
  double s = 0;
  for (const auto& u : uavs) s += u.reward;
  const auto n = steps();
  return n == 0 ? 0 : s / n;
}
std::uint32_t EpisodeLog::count(world::Outcome o) const {
  return static_cast<std::uint32_t>(
      std::count_if(uavs.begin(), uavs.end(), [o](const UavEpisode& u) { return u.outcome == o; }));
}
std::uint32_t EpisodeLog::captured() const {
  return static_cast<std::uint32_t>(
      std::count_if(uavs.begin(), uavs.end(), [](const UavEpisode& u) { return u.captured; }));
}
std::uint32_t EpisodeLog::near_ticks() const {
  std::uint32_t n = 0;
  for (const auto& u : uavs) n += u.near_ticks;
  return n;
}

StayRule stay_rule(const Hyperparams& hp, std::uint32_t episode) {
  StayRule s;
  const auto from = static_cast<std::uint32_t>(std::max(0, hp.track_from));
  const auto every = static_cast<std::uint32_t>(std::max(1, hp.track_every));
  s.tracking = hp.mode == sil::EvalMode::kTracking && episode >= from && (episode - from) % every == 0;
  s.reward = hp.stay_reward;
  s.tangent = hp.stay_tangent;
  s.crash = hp.crash_reward;
  s.action = hp.action_weight;
  return s;
}

TickEnd tick_end(const StayRule& rule, world::Outcome out, const world::RewardTerms& r, double bearing_off_rad) {
  TickEnd e;
  e.near = out == world::Outcome::kCapture;
  e.done = out == world::Outcome::kCollision || (e.near && !rule.tracking);
  e.reward = r.total;
  if (rule.tracking && e.near) {
    const double s = std::sin(bearing_off_rad);
    e.reward += (rule.tangent ? rule.reward * s * s : rule.reward) - r.terminal;
  }
  if (rule.tracking && out == world::Outcome::kCollision) e.reward += rule.crash - r.terminal;
  if (rule.tracking) e.reward += r.action * (rule.action / world::kAlpha - 1);  // exact 0 at alpha
  return e;
}

world::UavState near_start(const world::Layout& layout, world::Vec2 target, std::uint64_t seed) {
  world::Layout near = layout;
  world::StartRule& r = near.start_rule;
  r.min_target_distance = 0;
  r.region_min = {std::max(0.0, target.x - world::kDMin2), std::max(0.0, target.y - world::kDMin2)};
  r.region_max = {std::min(layout.size, target.x + world::kDMin2), std::min(layout.size, target.y + world::kDMin2)};
  tools::Rng rng(seed);
  for (int attempt = 0; attempt < 64; ++attempt) {
    try {
      const world::UavState s = world::sample_start(near, rng);
      if (std::hypot(s.x - target.x, s.y - target.y) <= world::kDMin2) return s;
    } catch (const tools::Error&) {
      break;  // no clear start that close: the target sits among obstacles
    }
  }
  return world::episode_start(layout, seed, 0, 0);
}

namespace {

// Independent streams per purpose, all from the one training seed.
tools::Rng stream(std::uint64_t seed, std::uint64_t purpose) { return tools::Rng(world::mix_seed(seed, purpose)); }

struct Uav {
  world::UavState s;
  fw::History hist;
  fw::Limiter limiter;
  double a_prev = 0;
  bool running = true;
};

fw::Observation observe(const world::Layout& layout, const world::UavState& u, world::Vec2 target, std::uint32_t tick,
                        const fw::FlightParams& p, world::Sensors& sensed) {
  sensed = world::sense(layout, u, target);
  fw::Observation o{};
  const fw::ObsStatus st = fw::build_observation(sensor_set_on_bus(sensed, u, tick), p, o);
  // Not input: the world model and the firmware disagree, a bug in one of them.
  if (st != fw::ObsStatus::kOk)
    throw std::logic_error(std::string("world model sensed what the firmware refuses: ") + fw::obs_status_message(st));
  return o;
}

}  // namespace

Trainer::Trainer(const Hyperparams& hp, std::uint64_t seed)
    : hp_(hp),
      seed_(seed),
      init_rng_(stream(seed, 1)),
      agent_(hp.algo, hp, init_rng_),
      replay_(static_cast<std::size_t>(hp.replay)),
      sample_rng_(stream(seed, 2)),
      noise_rng_(stream(seed, 3)),
      layout_rng_(stream(seed, 4)),
      calib_rng_(stream(seed, 5)) {
  batch_.resize(static_cast<Eigen::Index>(arch::kObsDim), agent_.steps(), hp.batch);
}

void Trainer::record_calibration(const fw::ObsWindow& w) {
  // Reservoir sampling: a uniform sample over the whole run.
  const auto cap = static_cast<std::size_t>(hp_.calibration_windows);
  ++calib_seen_;
  if (calib_.size() < cap) {
    calib_.push_back(w);
    return;
  }
  const auto k = static_cast<std::uint64_t>(calib_rng_.uniform_int(0, static_cast<std::int64_t>(calib_seen_) - 1));
  if (k < cap) calib_[k] = w;
}

EpisodeLog Trainer::run_episode(const std::atomic<bool>* stop) {
  EpisodeLog log;
  log.episode = episodes_;
  const fw::FlightParams fp{};
  tools::Rng ep_rng = layout_rng_.fork();
  const world::Layout layout = world::random_training_layout(ep_rng);
  log.family = layout.name;
  world::TargetState target = world::episode_target(layout, ep_rng.next_u64(), 0);
  const std::uint64_t start_seed = ep_rng.next_u64();

  const StayRule stay = stay_rule(hp_, episodes_);
  const auto M = static_cast<std::size_t>(std::max(1, hp_.uavs));
  std::vector<Uav> uavs(M);
  std::vector<fw::ObsWindow> windows(M);
  log.uavs.resize(M);
  world::Sensors sensed;
  const auto near_n = static_cast<std::size_t>(stay.tracking ? std::max(0, hp_.near_starts) : 0);
  for (std::size_t k = 0; k < M; ++k) {
    uavs[k].s = k < near_n ? near_start(layout, target.p, world::mix_seed(start_seed, k))
                           : world::episode_start(layout, start_seed, 0, static_cast<std::uint32_t>(k));
    uavs[k].limiter = fw::Limiter(fp);
    uavs[k].hist.push(observe(layout, uavs[k].s, target.p, 0, fp, sensed));
  }
  const std::uint64_t updates_before = updates_;
  const auto max_ticks = static_cast<std::uint32_t>(hp_.max_ticks);
  std::uint32_t tick = 0;
  while (tick < max_ticks) {
    if (stop != nullptr && stop->load()) {
      log.interrupted = true;
      break;
    }
    for (std::size_t k = 0; k < M; ++k) windows[k] = uavs[k].hist.window();
    windows_to_matrix(windows.data(), static_cast<Eigen::Index>(M), agent_.steps(), act_x_);
    const Mat<float>& a = agent_.act(act_x_, act_w_);
    const world::TargetState target_next = world::step_target(layout, target, cfg::kDt);
    bool any = false;
    for (std::size_t k = 0; k < M; ++k) {
      Uav& u = uavs[k];
      if (!u.running) continue;
      const double noisy =
          static_cast<double>(a(0, static_cast<Eigen::Index>(k))) + hp_.noise_sigma * noise_rng_.normal();
      const float a_n = static_cast<float>(std::clamp(noisy, -1.0, 1.0));
      const float a_lat = command_on_bus(u.limiter.from_action(a_n).a_lat_mps2);
      const world::UavState prev = u.s;
      u.s = world::kinematic_step(prev, heading_change_for_command(a_lat, fp));
      const world::Outcome out = world::step_outcome(layout, {prev.x, prev.y}, {u.s.x, u.s.y}, target_next.p);
      const fw::Observation o = observe(layout, u.s, target_next.p, tick + 1, fp, sensed);
      const TickEnd end = tick_end(stay, out, world::reward(sensed, u.s.psi, out, static_cast<double>(a_n), u.a_prev),
                                   sensed.chi - u.s.psi);
      u.a_prev = static_cast<double>(a_n);
      u.hist.push(o);
      replay_.add(windows[k], a_n, static_cast<float>(end.reward), u.hist.window(), end.done);
      if (k == 0 && tick % 4 == 0) record_calibration(windows[k]);
      UavEpisode& ue = log.uavs[k];
      ++ue.steps;
      ue.reward += end.reward;
      ue.captured = ue.captured || end.near;
      ue.near_ticks += end.near ? 1 : 0;
      ++env_steps_;
      if (end.done) {
        u.running = false;
        ue.outcome = out;
      } else {
        any = true;
      }
    }
    target = target_next;
    ++tick;
    if (replay_.size() >= static_cast<std::size_t>(hp_.batch)) {
      const auto u0 = std::chrono::steady_clock::now();
      for (int i = 0; i < hp_.updates_per_tick; ++i) {
        replay_.sample(sample_rng_, agent_.steps(), batch_);
        agent_.update(batch_, w_, tw_);
        ++updates_;
      }
      update_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - u0).count();
    }
    if (!any) break;
  }
  for (auto& ue : log.uavs) {
    if (ue.outcome == world::Outcome::kRunning && !log.interrupted) ue.outcome = world::Outcome::kTimeout;
  }
  log.ticks = tick;
  log.updates = updates_ - updates_before;
  if (!log.interrupted) ++episodes_;
  return log;
}

}  // namespace arcpilot::trainer
