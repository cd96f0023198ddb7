// Bus faults as a test axis (docs/SIL.md, "Bus faults"): a CanBus decorator on
// the SIL's end of the bus that drops, corrupts, duplicates, reorders and delays
// frames in both directions, seeded, every fault counted and optionally logged.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include "arcpilot/hal/can.hpp"
#include "arcpilot/tools/rng.hpp"

namespace arcpilot::sil {

// Longest delay: well past an episode's capture (~80 ticks), and it bounds the
// delay line (kFaultQueueFrames).
inline constexpr std::uint32_t kMaxFaultDelayTicks = 100;
// Frames a direction's delay line and reorder slot hold at most; beyond, the
// oldest is lost and counted as `overflow`.
inline constexpr std::size_t kFaultQueueFrames = 4096;
// With faults, a firmware in another process counts as hung after this many
// missed deadlines in a row (10 without faults); in process there is no check.
inline constexpr std::uint32_t kFaultMaxConsecutiveMisses = 200;

// "drop=P,corrupt=P,delay=TICKS,duplicate=P,reorder=P" (any subset, any order),
// or "none"/"" for no faults.
struct FaultSpec {
  double drop = 0, corrupt = 0, duplicate = 0, reorder = 0;
  std::uint32_t delay = 0;  // lockstep ticks
  bool any() const { return drop > 0 || corrupt > 0 || duplicate > 0 || reorder > 0 || delay > 0; }
  // Canonical form ("none", or the keys given in the order above); parse(text()) == *this.
  std::string text() const;
  bool operator==(const FaultSpec&) const = default;
};
// What is wrong throws tools::Error("--faults: ...").
FaultSpec parse_fault_spec(std::string_view text);

enum class FaultDir : std::uint8_t { kToFirmware = 0, kToSil = 1 };
const char* fault_dir_name(FaultDir d);  // "sil_to_fw", "fw_to_sil"

struct FaultCounters {
  std::uint64_t frames = 0;  // entering the faulty stretch of bus
  std::uint64_t dropped = 0, corrupted = 0, duplicated = 0, reordered = 0, delayed = 0;
  std::uint64_t overflow = 0;  // lost because a queue was full
  nlohmann::json to_json() const;
  FaultCounters& operator+=(const FaultCounters& o);
};

// The SIL's side of the bus with faults in between. SIL -> firmware: send()
// applies the faults, then hands the frames to `inner`; firmware -> SIL:
// frames from `inner` go through the faults before receive() returns them.
// Each frame: drop, else corrupt (one payload bit), duplicate, reorder
// (swapped with the next frame of its direction), then delay. The tick of the
// delay line is the SIL's SYNC: a frame the SIL sends in tick n reaches the
// firmware right after SYNC(n+D); one the firmware sends in tick n reaches
// the SIL after SYNC(n+D) too. Five draws per frame whatever the outcome, so
// specs that differ in one probability see the same draws frame for frame.
class FaultBus final : public hal::CanBus {
 public:
  // `tap`: every frame as it goes onto the wire towards the firmware (after
  // the faults), for the candump log. `log`: one CSV row per fault.
  FaultBus(hal::CanBus& inner, const FaultSpec& spec, std::uint64_t seed);

  [[nodiscard]] bool send(const hal::CanFrame& frame) override;
  hal::RxStatus receive(hal::CanFrame& out, std::uint32_t timeout_us) override;
  hal::CanCounters counters() const override { return inner_.counters(); }
  [[nodiscard]] bool set_filter(std::uint32_t id, std::uint32_t mask) override { return inner_.set_filter(id, mask); }

  // Faults act from here on; before, frames pass as they are (start-up).
  void arm() { armed_ = true; }
  void set_tap(std::function<void(const hal::CanFrame&)> tap) { tap_ = std::move(tap); }
  void set_log(std::ostream* log);
  // A new random stream, and every frame in flight lost (not counted as faults).
  void reseed(std::uint64_t seed);

  const FaultSpec& spec() const { return spec_; }
  const FaultCounters& counters(FaultDir d) const { return counters_[static_cast<std::size_t>(d)]; }
  nlohmann::json to_json() const;  // {"spec", "sil_to_fw": {...}, "fw_to_sil": {...}}
  std::size_t in_flight(FaultDir d) const;
  std::uint64_t tick() const { return syncs_; }

 private:
  struct Held {
    hal::CanFrame frame;
    std::uint64_t due;  // release when syncs_ >= due
  };
  struct Lane {
    std::deque<Held> line;  // the delay line, in order
    bool has_slot = false;  // a frame held back by reorder
    hal::CanFrame slot{};
    std::deque<hal::CanFrame> ready;  // to the SIL: released, not yet received
  };
  void inject(FaultDir d, const hal::CanFrame& f);
  void emit(FaultDir d, const hal::CanFrame& f);  // after reorder: into the delay line or out
  void deliver(FaultDir d, const hal::CanFrame& f);
  void release();
  void note(FaultDir d, const char* kind, const hal::CanFrame& f, int detail = -1);

  hal::CanBus& inner_;
  FaultSpec spec_;
  tools::Rng rng_;
  std::array<Lane, 2> lanes_;
  std::array<FaultCounters, 2> counters_{};
  std::uint64_t syncs_ = 0;  // SYNCs the SIL has sent
  std::function<void(const hal::CanFrame&)> tap_;
  std::ostream* log_ = nullptr;
  bool armed_ = false;
};

// The fault stream of a run (arcpilot sil) and of a campaign's episode: the
// world's seed mixing, its own stream constant.
std::uint64_t fault_seed(std::uint64_t seed);
std::uint64_t fault_seed(std::uint64_t seed, std::uint64_t episode);

}  // namespace arcpilot::sil
