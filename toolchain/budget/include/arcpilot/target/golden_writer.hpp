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

// The .golden section bytes for `records` (header with CRC, then the records).
std::vector<std::uint8_t> serialise_golden(const std::vector<GoldenRecord>& records);

}  // namespace arcpilot::target
