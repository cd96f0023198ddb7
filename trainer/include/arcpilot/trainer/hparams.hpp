// Every training hyper-parameter in one place (SPEC §3). `paper` is the
// default preset; improvements are named options on top of it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/sil/episode.hpp"
#include "arcpilot/world/world_config.hpp"

namespace arcpilot::trainer {

struct Hyperparams {
  std::string preset = "paper";
  arch::Algorithm algo = arch::Algorithm::kArc;
  double gamma = 0.9;
  double tau = 0.01;  // soft target update
  double lr = 1e-3;   // RMSprop
  double rho = 0.9;
  double eps = 1e-7;
  int batch = 32;
  int replay = 4000;
  double noise_sigma = 0.2;  // Gaussian on a_n, then clipped to [-1, 1]
  int episodes = 300;
  int max_ticks = static_cast<int>(world::kMaxTicks);
  int uavs = 4;  // multi-UAV exploration (DDPG: 1)
  int updates_per_tick = 1;
  int checkpoint_every = 10;      // episodes between checkpoint blobs
  int calibration_windows = 256;  // recorded for the fixed-point quantiser
  // tracking: a capture neither stops the UAV nor ends its return (done only on a
  // collision), so every tick within d_min2 earns the capture term again.
  sil::EvalMode mode = sil::EvalMode::kCapture;
  // Tracking only: what a tick ending within d_min2 earns in place of the capture
  // term (SPEC §2's k: the reward unchanged).
  double stay_reward = world::kTerminalK;
  // Tracking only: episodes before this one still end each flight at its capture
  // (a capture curriculum; 0: tracking from the start).
  int track_from = 0;
  // Tracking only: from track_from on, one episode in this many is a tracking
  // episode and the others capture episodes (1: all).
  int track_every = 1;
  // Tracking only: the stay reward times sin^2(chi - psi), so a tick spent across
  // the target earns little and one spent circling it the most.
  bool stay_tangent = false;
  // Tracking only: this many of the M UAVs of a tracking episode start within
  // d_min2 of the target (the start rule's clearances, any distance), so more of
  // the run is spent where tracking is learnt.
  int near_starts = 0;
  // Tracking only: what a collision earns in place of -k (a stay stream is worth
  // up to stay_reward / (1 - gamma), so -k may no longer outweigh the risk).
  double crash_reward = -world::kTerminalK;
  // Tracking only: the action term's weight in place of SPEC §2's alpha (per unit
  // of |a_n - a_n_prev|); heavier, it stops a policy from dithering +-1.
  double action_weight = world::kAlpha;
};

// nullopt for an unknown preset name.
std::optional<Hyperparams> make_preset(std::string_view name, arch::Algorithm algo);

}  // namespace arcpilot::trainer
