// Patching a new weight blob (or self-test vectors) into an existing Cortex-M4F
// image without relinking: objcopy --update-section, then the section is read
// back from the written file and compared byte for byte and by CRC-32.
// The output appears only once verified (written beside it, then renamed), so a
// failure (tools::Error) leaves `out_elf` as it was.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace arcpilot::tools {

// Replaces the image's .weights section with `blob`. Refuses an empty blob or one
// larger than the image's reserved window (__weights_window_size).
void flash_blob_into_image(const std::filesystem::path& in_elf, std::span<const std::uint8_t> blob,
                           const std::filesystem::path& out_elf);

// The same for any patchable section (.weights, .golden), with no check of what the
// bytes mean: tests use it to flash a deliberately broken blob. `window_symbol` names
// the linker symbol holding the section's reserved size.
void patch_image_section(const std::filesystem::path& in_elf, std::string_view section, std::string_view window_symbol,
                         std::span<const std::uint8_t> bytes, const std::filesystem::path& out_elf);

}  // namespace arcpilot::tools
