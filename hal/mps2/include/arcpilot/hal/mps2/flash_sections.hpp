// The patchable flash windows of the image (toolchain/mps2-an386.ld). A window is
// the whole reserved region: the patched contents are shorter and carry their own
// length in their header; the rest reads as whatever the loader left (zero in QEMU).
#pragma once

#include <cstdint>
#include <span>

namespace arcpilot::hal::mps2 {

std::span<const std::uint8_t> weights_window();  // .weights: the policy blob
std::span<const std::uint8_t> golden_window();   // .golden: self-test vectors

}  // namespace arcpilot::hal::mps2
