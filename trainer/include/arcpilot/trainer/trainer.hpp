// Training episodes (SPEC §3): M UAVs with different starts fly one procedural
// layout under the same noisy policy and feed one replay memory; one update per
// environment tick once the memory holds a batch. In tracking mode a capture
// does not stop a UAV (Hyperparams::mode).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "arcpilot/fw/history.hpp"
#include "arcpilot/trainer/agent.hpp"
#include "arcpilot/trainer/hparams.hpp"
#include "arcpilot/trainer/replay.hpp"
#include "arcpilot/world/episode.hpp"

namespace arcpilot::trainer {

struct UavEpisode {
  std::uint32_t steps = 0;
  double reward = 0;
  world::Outcome outcome = world::Outcome::kRunning;  // tracking: collision or timeout
  bool captured = false;                              // some tick ended within d_min2
  std::uint32_t near_ticks = 0;                       // ticks that ended within d_min2
};

struct EpisodeLog {
  std::uint32_t episode = 0;  // 0-based
  std::uint32_t ticks = 0;    // until every UAV stopped or the tick limit
  std::string family;         // layout family of the episode
  std::vector<UavEpisode> uavs;
  std::uint64_t updates = 0;      // during this episode
  bool interrupted = false;       // stopped by request before its end
  std::uint32_t steps() const;    // all UAVs
  double reward() const;          // mean over UAVs of each UAV's return
  double average_reward() const;  // total reward / steps
  std::uint32_t count(world::Outcome o) const;
  std::uint32_t captured() const;    // UAVs that captured at least once
  std::uint32_t near_ticks() const;  // all UAVs
};

// What one UAV's tick means for its flight and its replay transition.
struct TickEnd {
  bool done = false;  // the flight ends here (no bootstrap past it)
  bool near = false;  // the tick ended within d_min2
  double reward = 0;
};
// How one episode treats a capture (Hyperparams' tracking fields).
struct StayRule {
  bool tracking = false;              // flies on after a capture
  double reward = 0;                  // in place of the capture term
  bool tangent = false;               // ... times sin^2 of the bearing off the heading
  double crash = -world::kTerminalK;  // a collision's terminal term
  double action = world::kAlpha;      // the action term's weight
};
StayRule stay_rule(const Hyperparams& hp, std::uint32_t episode);  // 0-based episode
// Capture episode: a collision or a capture ends the flight, reward as given.
// Tracking episode: only a collision does; a capture tick earns the stay reward
// in place of the capture term. `bearing_off_rad`: chi - psi after the tick.
TickEnd tick_end(const StayRule& rule, world::Outcome out, const world::RewardTerms& r, double bearing_off_rad);

// A start within d_min2 of `target`: the start rule's clearance and turn circle,
// its distance condition dropped (Hyperparams::near_starts). Where no such start
// exists it falls back to the layout's own rule.
world::UavState near_start(const world::Layout& layout, world::Vec2 target, std::uint64_t seed);

class Trainer {
 public:
  Trainer(const Hyperparams& hp, std::uint64_t seed);

  // Runs episode number `episodes_done()`. `stop`, when set, ends it after the
  // current tick (the log says interrupted).
  EpisodeLog run_episode(const std::atomic<bool>* stop = nullptr);

  std::uint32_t episodes_done() const { return episodes_; }
  std::uint64_t env_steps() const { return env_steps_; }
  std::uint64_t updates() const { return updates_; }
  // Time spent inside updates (sampling + gradient step), seconds.
  double update_seconds() const { return update_seconds_; }
  const Agent<float>& agent() const { return agent_; }
  Agent<float>& agent() { return agent_; }
  const Hyperparams& hparams() const { return hp_; }
  std::uint64_t seed() const { return seed_; }
  // Windows the policy saw, for the fixed-point quantiser's calibration.
  const std::vector<fw::ObsWindow>& calibration_windows() const { return calib_; }

 private:
  void record_calibration(const fw::ObsWindow& w);

  Hyperparams hp_;
  std::uint64_t seed_;
  tools::Rng init_rng_;
  Agent<float> agent_;
  Replay replay_;
  tools::Rng sample_rng_, noise_rng_, layout_rng_, calib_rng_;
  Batch<float> batch_;
  Workspace<float> w_, tw_, act_w_;
  Mat<float> act_x_;
  std::vector<fw::ObsWindow> calib_;
  std::uint64_t calib_seen_ = 0;
  std::uint32_t episodes_ = 0;
  std::uint64_t env_steps_ = 0;
  std::uint64_t updates_ = 0;
  double update_seconds_ = 0;
};

}  // namespace arcpilot::trainer
