// Assembles the sensor set of a tick from bus frames, trusting nothing: every
// malformed, foreign, late, duplicated or mixed frame is counted and ignored.
// Every tick check is a bounded window around the last accepted SYNC, and a
// documented rule re-anchors after a jump, so no sequence of frames can hold
// the decoder off good traffic for more than cfg::kResyncSyncs SYNCs
// (docs/PROTOCOL.md, "Freshness"). No heap, constant time per frame.
#pragma once

#include <cstdint>

#include "arcpilot/fw/can_codec.hpp"
#include "arcpilot/fw/types.hpp"
#include "arcpilot/hal/can.hpp"

namespace arcpilot::fw {

// Frame counters. Every frame fed lands in exactly one of: accepted, unknown_id,
// wrong_dlc, out_of_range, foreign, late, duplicate, out_of_sequence. Sets and
// SYNCs (not frames) are counted by mixed_sets, syncs_fresh, syncs_stale, resyncs.
struct DecoderCounters {
  std::uint32_t frames = 0;
  std::uint32_t accepted = 0;    // sensor frames stored, and SYNCs acted on
  std::uint32_t unknown_id = 0;  // not in the table, extended or remote
  std::uint32_t wrong_dlc = 0;
  std::uint32_t out_of_range = 0;     // a field outside its valid range
  std::uint32_t foreign = 0;          // a protocol ID the firmware sends, not consumes
  std::uint32_t late = 0;             // sensor frame for a tick whose SYNC has passed
  std::uint32_t duplicate = 0;        // same sensor frame twice for one tick, or a repeated SYNC
  std::uint32_t out_of_sequence = 0;  // SYNC outside the window, not (yet) re-anchoring
  std::uint32_t mixed_sets = 0;       // partial sets dropped because another tick's frame came
  std::uint32_t syncs_fresh = 0;
  std::uint32_t syncs_stale = 0;
  std::uint32_t resyncs = 0;  // accepted SYNCs that moved the anchor outside the window

  std::uint32_t rejected() const {
    return unknown_id + wrong_dlc + out_of_range + foreign + late + duplicate + out_of_sequence;
  }
};

enum class [[nodiscard]] FeedResult : std::uint8_t{
    kStored = 0,    // a sensor frame kept for the set being assembled
    kRejected = 1,  // counted and ignored
    kFresh = 2,     // SYNC: sensor_set() is complete and belongs to sync().tick
    kStale = 3,     // SYNC: no complete set for this tick; run the stale path
};

class BusDecoder {
 public:
  FeedResult feed(const hal::CanFrame& frame);

  // Valid after kFresh (sensor_set) or kFresh/kStale (sync).
  const SensorSet& sensor_set() const { return out_; }
  const proto::SyncMsg& sync() const { return sync_; }
  bool have_sync() const { return have_sync_; }
  const DecoderCounters& counters() const { return counters_; }

  void reset() { *this = BusDecoder{}; }

 private:
  // One bit per sensor frame: nav, target, ranges A, B, C.
  static constexpr std::uint8_t kNavBit = 1u << 0;
  static constexpr std::uint8_t kTargetBit = 1u << 1;
  static constexpr std::uint8_t kRangesBit0 = 1u << 2;
  static constexpr std::uint8_t kAllBits = 0x1F;

  FeedResult on_sensor(std::uint16_t tick16, std::uint8_t bit);
  FeedResult on_sync(const proto::SyncMsg& s);
  // Whether an out-of-sequence SYNC completes a re-anchoring run.
  bool resync_candidate(std::uint32_t tick);
  FeedResult reject(std::uint32_t& counter) {
    ++counter;
    return FeedResult::kRejected;
  }

  SensorSet pending_{};  // being assembled
  std::uint16_t pending_tick16_ = 0;
  std::uint8_t pending_bits_ = 0;  // 0: nothing pending
  SensorSet out_{};
  proto::SyncMsg sync_{};  // the anchor: last accepted SYNC
  bool have_sync_ = false;
  std::uint32_t candidate_tick_ = 0;  // last out-of-sequence SYNC
  std::uint32_t candidate_run_ = 0;   // out-of-sequence SYNCs in sequence with each other
  DecoderCounters counters_{};
};

}  // namespace arcpilot::fw
