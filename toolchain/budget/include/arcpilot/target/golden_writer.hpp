// Host side of the self-test vectors: sensor sequences that resemble flight, and
// their serialisation into the .golden section format (arcpilot/target/golden_format.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "arcpilot/fw/types.hpp"
#include "arcpilot/target/golden_format.hpp"

namespace arcpilot::target {

struct GoldenRecord {
  golden::Kind kind = golden::Kind::kFresh;
  fw::SensorSet set{};  // set.tick is the record's tick for every kind
};

// A seeded flight-like sequence of `ticks` records: heading and bearing random
// walks, a closing target, obstacles sweeping through the rays, a few dropped
// sensor sets (stale ticks, one run long enough for FAILSAFE), one out-of-range
// reading (a fault) and one re-arm in the middle.
std::vector<GoldenRecord> make_flight_sequence(std::uint64_t seed, std::size_t ticks);

// A seeded capture and orbit, `ticks` records after a re-arm (ticks numbered from
// first_tick): a kinematic UAV closes on a slow target and circles it inside
// cfg::kCaptureRadius, among walls across the orbit and scattered posts that the
// rays really see (ray casting), so TRACK steps run the orbit tracker's full
// path: its memory filled, the guard rejecting the wanted action.
std::vector<GoldenRecord> make_track_sequence(std::uint64_t seed, std::size_t ticks, std::uint32_t first_tick = 1);

// What the budget and the target tests run: make_flight_sequence(seed, ticks),
// then make_track_sequence(seed, track_ticks) after it.
std::vector<GoldenRecord> make_budget_sequence(std::uint64_t seed, std::size_t ticks, std::size_t track_ticks);

// The .golden section bytes for `records` (header with CRC, then the records).
std::vector<std::uint8_t> serialise_golden(const std::vector<GoldenRecord>& records);

}  // namespace arcpilot::target
