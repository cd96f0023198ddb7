#include "arcpilot/trainer/evaluate.hpp"

#include <chrono>
#include <string>

#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/sil/kinematic_dynamics.hpp"
#include "arcpilot/tools/error.hpp"

namespace arcpilot::trainer {

EvalResult evaluate(std::span<const std::uint8_t> blob, const world::Layout& layout, const EvalOptions& opt) {
  sil::InProcessFirmware fc(blob);
  if (fc.error() != fw::BlobError::kOk) {
    throw tools::Error(std::string("blob rejected: ") + fw::blob_error_message(fc.error()));
  }
  fc.set_tracker(opt.tracker);
  fc.set_controller(opt.controller);
  fc.set_shield(opt.fw_shield);
  sil::KinematicDynamics dyn(layout, fw::FlightParams{});
  // A hostile pilot stands outside the firmware, unless the shield it is to test
  // is the firmware's own: then it stands in for the policy inside.
  std::optional<sil::HostilePilot> hostile;
  std::optional<sil::HostileCandidates> inside;
  if (opt.hostile && opt.fw_shield) {
    inside.emplace(*opt.hostile, opt.seed);
    fc.set_candidate_source(&*inside);
  } else if (opt.hostile) {
    hostile.emplace(*opt.hostile, opt.seed, &fc);
  }
  sil::FlightComputer& pilot = hostile ? static_cast<sil::FlightComputer&>(*hostile) : fc;
  std::optional<sil::MapShield> shield;
  if (opt.map_shield) shield.emplace(pilot, layout, dyn, *opt.map_shield);
  sil::FlightComputer& flown = shield ? static_cast<sil::FlightComputer&>(*shield) : pilot;
  sil::EpisodeOptions eo;
  eo.seed = opt.seed;
  eo.mode = opt.mode;
  eo.max_ticks = opt.max_ticks;
  EvalResult res;
  res.summary.scenario = layout.name;
  res.summary.mode = opt.mode;
  res.summary.tracker = opt.tracker;
  res.summary.controller = opt.controller;
  if (shield) res.summary.shield = sil::shield_map_name(opt.map_shield->map);
  if (opt.fw_shield) res.summary.shield = "on";
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint32_t ep = 0; ep < opt.episodes; ++ep) {
    if (opt.stop != nullptr && (res.stopped_by = opt.stop->load()) != 0) break;
    std::ostream* rows = ep < opt.trajectory_episodes ? opt.trajectories : nullptr;
    if (inside) inside->begin_episode();
    res.episodes.push_back(sil::run_episode(layout, dyn, flown, ep, eo, rows));
    if (shield) shield->annotate(res.episodes.back());
    // The firmware's count: reset_episode() clears it at the next episode's first exchange.
    if (opt.fw_shield) {
      res.episodes.back().interventions = fc.controller().status().overrides;
      res.episodes.back().override_reasons = fc.controller().status().overrides_by_reason;
    }
    res.summary.add(res.episodes.back());
  }
  res.summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace arcpilot::trainer
