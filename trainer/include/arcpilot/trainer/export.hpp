// The trained policy as a firmware weight blob (arch.hpp tensor order,
// row-major [out][in], gates i, f, c, o), and atomic file writes.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/trainer/agent.hpp"

namespace arcpilot::trainer {

// Policy tensors in blob order; DDPG's LSTM tensors are empty.
using PolicyTensors = std::array<std::vector<float>, arch::kTensorCount>;
PolicyTensors policy_tensors(const Agent<float>& agent);

struct Provenance {
  std::uint64_t seed = 0;
  std::uint32_t episodes = 0;
  std::string tag;  // at most 32 bytes are kept
};

// An f32 blob; throws tools::Error with the writer's message on failure.
std::vector<std::uint8_t> export_f32_blob(const Agent<float>& agent, const Provenance& prov);

// Writes a temporary sibling then renames it over `path` (tools/files.hpp), so a
// reader never sees half a file and a failure leaves no temporary behind.
// Throws tools::Error on failure.
void write_file_atomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace arcpilot::trainer
