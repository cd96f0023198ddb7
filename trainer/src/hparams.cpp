#include "arcpilot/trainer/hparams.hpp"

namespace arcpilot::trainer {

std::optional<Hyperparams> make_preset(std::string_view name, arch::Algorithm algo) {
  Hyperparams hp;
  hp.algo = algo;
  // The baseline explores with one UAV (SPEC §3).
  if (algo == arch::Algorithm::kDdpg) hp.uavs = 1;
  if (name == "paper") {
    hp.preset = "paper";
    return hp;
  }
  // Learned tracking (docs/TRAINING.md, "Tracking"): a longer horizon, so that
  // circling is worth more than crossing the target, and a stay reward that
  // pays for circling.
  if (name == "track") {
    hp.preset = "track";
    hp.mode = sil::EvalMode::kTracking;
    hp.gamma = 0.97;
    hp.episodes = 1000;
    hp.stay_reward = 10;
    hp.stay_tangent = true;
    return hp;
  }
  return std::nullopt;
}

}  // namespace arcpilot::trainer
