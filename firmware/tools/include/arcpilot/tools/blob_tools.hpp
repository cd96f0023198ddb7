// Host-side blob conveniences: files, random blobs, the f32 -> fixed quantiser.
// Everything here builds on the firmware's one reader/writer (arcpilot/fw/blob.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/policy_net.hpp"

namespace arcpilot::tools {

using Bytes = std::vector<std::uint8_t>;  // operator new: 16-byte aligned on the host ABIs we build for

// Tensors in arch::Tensor order, each with arch::tensor_shapes(algorithm)[i].size() values.
using F32Tensors = std::array<std::vector<float>, arch::kTensorCount>;

struct Provenance {
  std::uint64_t seed = 0;
  std::uint32_t episodes = 0;
  std::string tag;  // at most 32 bytes are kept
};

// Writes an f32 blob (the trainer's export). Throws tools::Error with the blob
// error message when the contents are wrong.
Bytes make_f32_blob(arch::Algorithm algorithm, const F32Tensors& tensors, const fw::FlightParams& params,
                    const Provenance& provenance);

// Glorot-uniform weights (fan_in = cols, fan_out = rows), biases uniform in
// [-0.1, 0.1], LSTM forget-gate biases +1; deterministic from `seed`. A fixed blob
// is the f32 one quantised with random calibration windows from the same seed.
F32Tensors random_tensors(arch::Algorithm algorithm, std::uint64_t seed);
Bytes make_random_blob(std::uint64_t seed, fw::NumberType type, arch::Algorithm algorithm);

// The blob (v1 or v2, valid) as a v2 blob carrying `p`'s shield parameters; its
// weights and every other field as they were. kOk and the blob, or the input's
// error, or kBadShieldParams for out-of-range parameters (nothing written).
struct ShieldParamsResult {
  fw::BlobError error = fw::BlobError::kOk;
  Bytes blob;
};
ShieldParamsResult set_shield_params(std::span<const std::uint8_t> blob, const fw::FlightParams& p);

// Uniform random normalised windows in [0, 1].
std::vector<fw::ObsWindow> random_windows(std::uint64_t seed, std::size_t count);

struct QuantizeOptions {
  std::uint64_t random_seed = 1;      // for the random calibration windows
  std::size_t random_windows = 4096;  // added to the supplied ones
  double headroom = 1.25;             // recorded max |x| * headroom must fit
};

struct QuantizeResult {
  fw::BlobError error = fw::BlobError::kOk;  // of the input blob (or of the chosen Q formats)
  Bytes blob;                                // the fixed blob when error == kOk
  fw::QFormats q{};
  fw::nn::ActRange ranges{};  // recorded on the float path
};

// f32 blob -> fixed blob. Weight Q per tensor: the most fractional bits with
// max |w| representable. Activation Q: from the ranges the f32 policy produces
// over the calibration windows (supplied + random), times `headroom`; the input
// is [0, 1] and |h| < 1 by construction. Provenance and flight params are kept.
QuantizeResult quantize_blob(std::span<const std::uint8_t> f32_blob, std::span<const fw::ObsWindow> calibration,
                             const QuantizeOptions& options = {});

// Largest fraction in [0, 15] with max_abs * 2^frac <= 32767.
int frac_bits_for(double max_abs);

// Files (arcpilot/tools/files.hpp). Throw tools::Error("<path>: <what>").
// A larger file is not a weight blob (the flash partition holds 256 KiB).
inline constexpr std::size_t kMaxBlobFileBytes = std::size_t{1} << 20;
inline constexpr std::size_t kMaxCalibrationFileBytes = std::size_t{64} << 20;
Bytes read_blob_file(const std::string& path);
// Complete or not at all: a temporary sibling renamed into place.
void write_file(const std::string& path, std::span<const std::uint8_t> bytes);
// Calibration windows: one per line, kWindow * kObsDim = 60 numbers separated by
// spaces or commas, oldest observation first; '#' starts a comment line.
std::vector<fw::ObsWindow> read_calibration_file(const std::string& path);

}  // namespace arcpilot::tools
