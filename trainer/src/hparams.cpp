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
  return std::nullopt;
}

}  // namespace arcpilot::trainer
