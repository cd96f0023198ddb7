// Valid blobs with random weights from the model's tools (one writer): any
// policy will do for tests of the control path around the network.
#pragma once

#include <cmath>
#include <cstdint>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"

namespace arcpilot::test {

// An f32 blob with the given flight parameters; `poison` (a tensor index) gets a
// NaN in its first element, to drive the non-finite path.
inline tools::Bytes random_f32_blob(std::uint64_t seed, const fw::FlightParams& params = fw::FlightParams{},
                                    int poison = -1, arch::Algorithm algo = arch::Algorithm::kArc) {
  auto t = tools::random_tensors(algo, seed);
  if (poison >= 0) t[static_cast<std::size_t>(poison)][0] = NAN;
  return tools::make_f32_blob(algo, t, params, tools::Provenance{seed, 0, "control test"});
}

}  // namespace arcpilot::test
