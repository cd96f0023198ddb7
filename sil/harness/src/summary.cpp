#include "arcpilot/sil/summary.hpp"

#include <algorithm>
#include <cmath>

#include "arcpilot/tools/error.hpp"

namespace arcpilot::sil {

std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / (1 + z2 / nn);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

void Summary::add(const EpisodeResult& r) {
  ++episodes;
  ticks += r.steps;
  successes += r.success ? 1u : 0u;
  collisions += r.outcome == world::Outcome::kCollision ? 1u : 0u;
  timeouts += r.outcome == world::Outcome::kTimeout ? 1u : 0u;
  if (r.first_capture_tick >= 0) {
    ++captured_once;
    first_capture_tick_sum += static_cast<double>(r.first_capture_tick);
  }
  ticks_after_capture += r.ticks_after_capture;
  near_ticks_after_capture += r.near_ticks_after_capture;
  d0_sum_after_capture += r.d0_sum_after_capture;
  d0_max_after_capture = std::max(d0_max_after_capture, r.d0_max_after_capture);
  interventions += r.interventions;
  for (std::size_t i = 0; i < override_reasons.size(); ++i) override_reasons[i] += r.override_reasons[i];
  unprotected_starts += r.unprotected_start ? 1u : 0u;
  unprotected_collisions += r.ended_unprotected && r.outcome == world::Outcome::kCollision ? 1u : 0u;
}

nlohmann::json Summary::to_json() const {
  const auto [lo, hi] = wilson_interval(successes, episodes);
  const double n = episodes ? static_cast<double>(episodes) : 1.0;
  nlohmann::json j{
      {"scenario", scenario},
      {"mode", mode_name(mode)},
      {"episodes", episodes},
      {"success_rate", success_rate()},
      {"ci95", {lo, hi}},
      {"collision_rate", static_cast<double>(collisions) / n},
      {"timeout_rate", static_cast<double>(timeouts) / n},
      {"mean_steps", static_cast<double>(ticks) / n},
      {"ticks", ticks},
      {"wall_seconds", wall_seconds},
      {"ticks_per_second", wall_seconds > 0 ? static_cast<double>(ticks) / wall_seconds : 0.0},
  };
  j["controller"] = fw::controller_name(controller);
  j["shield"] = shield;
  j["interventions"] = interventions;
  j["intervention_rate"] = ticks ? static_cast<double>(interventions) / static_cast<double>(ticks) : 0.0;
  if (shield == "on") {  // why the firmware's shield overrode (docs/PROTOCOL.md, the Shield frame)
    nlohmann::json why = nlohmann::json::object();
    for (std::size_t i = 1; i < override_reasons.size(); ++i)
      why[fw::shield_reason_name(static_cast<fw::ShieldReason>(i))] = override_reasons[i];
    j["override_reasons"] = why;
  }
  if (shield != "on" && shield != "off") {  // the reference monitor's plan bookkeeping
    {
      j["unprotected_starts"] = unprotected_starts;
      j["unprotected_collisions"] = unprotected_collisions;
    }
  }
  if (mode == EvalMode::kTracking) {
    j["tracker"] = fw::tracker_name(tracker);
    j["captured_episodes"] = captured_once;
    j["mean_time_to_first_capture"] =
        captured_once ? nlohmann::json(first_capture_tick_sum / static_cast<double>(captured_once)) : nlohmann::json();
    j["tracking_ratio"] = ticks_after_capture
                              ? static_cast<double>(near_ticks_after_capture) / static_cast<double>(ticks_after_capture)
                              : 0.0;
    j["mean_d0_after_capture"] =
        ticks_after_capture ? d0_sum_after_capture / static_cast<double>(ticks_after_capture) : 0.0;
    j["max_d0_after_capture"] = d0_max_after_capture;
    j["collisions"] = collisions;
  }
  return j;
}

nlohmann::json episode_json(const EpisodeResult& r) {
  nlohmann::json j{{"episode", r.episode},
                   {"outcome", world::outcome_name(r.outcome)},
                   {"success", r.success},
                   {"steps", r.steps},
                   {"reward", r.total_reward}};
  if (r.first_capture_tick >= 0) j["first_capture_tick"] = r.first_capture_tick;
  return j;
}

nlohmann::json episode_record(const EpisodeResult& r) {
  nlohmann::json j = episode_json(r);
  j["ticks_after_capture"] = r.ticks_after_capture;
  j["near_ticks_after_capture"] = r.near_ticks_after_capture;
  j["d0_sum_after_capture"] = r.d0_sum_after_capture;
  j["d0_max_after_capture"] = r.d0_max_after_capture;
  j["interventions"] = r.interventions;
  j["override_reasons"] = r.override_reasons;
  return j;
}

EpisodeResult episode_from_record(const nlohmann::json& j) {
  const auto field = [&j](const char* key) -> const nlohmann::json& {
    const auto it = j.find(key);
    if (it == j.end()) throw tools::Error(std::string("episode record without '") + key + "'");
    return *it;
  };
  try {
    EpisodeResult r;
    r.episode = field("episode").get<std::uint64_t>();
    const std::string outcome = field("outcome").get<std::string>();
    bool known = false;
    for (world::Outcome o : {world::Outcome::kCollision, world::Outcome::kCapture, world::Outcome::kTimeout}) {
      if (world::outcome_name(o) == outcome) {
        r.outcome = o;
        known = true;
      }
    }
    if (!known) throw tools::Error("episode record with outcome '" + outcome + "'");
    r.success = field("success").get<bool>();
    r.steps = field("steps").get<std::uint32_t>();
    r.total_reward = field("reward").get<double>();
    r.first_capture_tick = j.contains("first_capture_tick") ? j["first_capture_tick"].get<std::int64_t>() : -1;
    r.ticks_after_capture = field("ticks_after_capture").get<std::uint32_t>();
    r.near_ticks_after_capture = field("near_ticks_after_capture").get<std::uint32_t>();
    r.d0_sum_after_capture = field("d0_sum_after_capture").get<double>();
    r.d0_max_after_capture = field("d0_max_after_capture").get<double>();
    r.interventions = field("interventions").get<std::uint32_t>();
    r.override_reasons = field("override_reasons").get<std::array<std::uint32_t, fw::kShieldReasonCount>>();
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw tools::Error(std::string("malformed episode record: ") + e.what());
  }
}

}  // namespace arcpilot::sil
