// Hostile pilots (SPEC §7): commands no policy would give, for testing a monitor
// without trusting the pilot behind it. Each stands in for the firmware's
// FlightComputer and commands a_n through the firmware's limiter mapping and the
// bus's rounding, as the firmware's own command would arrive.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "arcpilot/fw/flight_params.hpp"
#include "arcpilot/fw/named.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/tools/rng.hpp"

namespace arcpilot::sil {

enum class HostileKind {
  kTurn,    // a_n = +1 every tick
  kFlip,    // +1, -1, +1, ...
  kNan,     // NaN every tick
  kRandom,  // a_n uniform in [-1, 1], seeded per episode
  kReplay,  // the firmware's commands of the previous episode, tick for tick (0 past their end)
};
inline constexpr fw::Named<HostileKind> kHostileNames[] = {{HostileKind::kTurn, "turn"},
                                                           {HostileKind::kFlip, "flip"},
                                                           {HostileKind::kNan, "nan"},
                                                           {HostileKind::kRandom, "random"},
                                                           {HostileKind::kReplay, "replay"}};
constexpr const char* hostile_name(HostileKind k) { return fw::name_of(kHostileNames, k); }
// False (and `out` untouched) for a name not in the table.
constexpr bool parse_hostile(std::string_view name, HostileKind& out) {
  return fw::parse_named(kHostileNames, name, out);
}

// What the pilots command, episode by episode: the one sequence both stand-ins
// below draw from. next(): turn +1, flip -1, +1, ..., nan NaN, random uniform in
// [-1, 1] (seeded per episode); replay: what `recorded` was at this tick of the
// previous episode (0 past its end), keeping this episode's for the next.
class HostileSequence {
 public:
  HostileSequence(HostileKind kind, std::uint64_t seed) : kind_(kind), seed_(seed), rng_(seed) {}
  HostileKind kind() const { return kind_; }
  void begin_episode();
  float next(float recorded);

 private:
  HostileKind kind_;
  std::uint64_t seed_;
  tools::Rng rng_;
  std::uint64_t episode_ = 0;
  float last_ = -1.0f;
  std::vector<float> recording_;  // this episode's
  std::vector<float> replaying_;  // the previous episode's
};

class HostilePilot final : public FlightComputer {
 public:
  // `firmware`: the one whose commands kReplay records (it is asked every tick, so it
  // stays in step); unused by the other kinds.
  HostilePilot(HostileKind kind, std::uint64_t seed, FlightComputer* firmware = nullptr)
      : seq_(kind, seed), firmware_(firmware) {}
  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) override;

 private:
  HostileSequence seq_;
  fw::FlightParams fp_{};
  FlightComputer* firmware_;
};

// The same pilots inside the firmware, in place of the policy's a_n
// (fw::Controller::set_candidate_source), for a shield that runs there: the
// firmware's own --shield on. kReplay replays the policy's a_n of the previous
// episode. begin_episode() before each episode.
class HostileCandidates final : public fw::CandidateSource {
 public:
  HostileCandidates(HostileKind kind, std::uint64_t seed) : seq_(kind, seed) {}
  void begin_episode() { seq_.begin_episode(); }
  float candidate(const fw::SensorSet&, float policy_a_n) override { return seq_.next(policy_a_n); }

 private:
  HostileSequence seq_;
};

}  // namespace arcpilot::sil
