// A valid f32 blob with random weights, written by the model's writer: any
// policy will do for tests of the control path around the network.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/world/rng.hpp"

namespace arcpilot::test {

struct RandomBlob {
  alignas(fw::blob::kAlign) std::array<std::uint8_t, fw::blob::kMaxBlobSize> bytes{};
  std::size_t size = 0;
  std::span<const std::uint8_t> span() const { return std::span<const std::uint8_t>(bytes).first(size); }
};

// Weights uniform in +-1/sqrt(fan_in). `poison` (a tensor index) gets a NaN
// bias-like entry when set, to drive the non-finite path.
inline fw::BlobError make_random_f32_blob(std::uint64_t seed, RandomBlob& out,
                                          const fw::FlightParams& params = fw::FlightParams{},
                                          int poison = -1) {
  world::Rng rng(seed);
  const auto shapes = arch::tensor_shapes(arch::Algorithm::kArc);
  std::array<std::vector<float>, arch::kTensorCount> w;
  fw::BlobContents c;
  c.number_type = fw::NumberType::kF32;
  c.algorithm = arch::Algorithm::kArc;
  c.params = params;
  c.seed = seed;
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    const double scale = 1.0 / std::sqrt(static_cast<double>(shapes[i].cols > 1 ? shapes[i].cols : 20));
    w[i].resize(shapes[i].size());
    for (auto& v : w[i]) v = static_cast<float>(rng.uniform(-scale, scale));
    if (static_cast<int>(i) == poison) w[i][0] = NAN;
    c.f32[i] = w[i];
  }
  const auto r = fw::write_blob(c, out.bytes);
  out.size = r.size;
  return r.error;
}

}  // namespace arcpilot::test
