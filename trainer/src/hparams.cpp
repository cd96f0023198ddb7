#include "arcpilot/trainer/hparams.hpp"

namespace arcpilot::trainer {

const char* algo_name(Algo a) { return a == Algo::kArc ? "arc" : "ddpg"; }

std::optional<Algo> parse_algo(std::string_view s) {
  if (s == "arc") return Algo::kArc;
  if (s == "ddpg") return Algo::kDdpg;
  return std::nullopt;
}

std::optional<Hyperparams> make_preset(std::string_view name, Algo algo) {
  Hyperparams hp;
  hp.algo = algo;
  // The baseline explores with one UAV (SPEC §3).
  if (algo == Algo::kDdpg) hp.uavs = 1;
  if (name == "paper") {
    hp.preset = "paper";
    return hp;
  }
  return std::nullopt;
}

}  // namespace arcpilot::trainer
