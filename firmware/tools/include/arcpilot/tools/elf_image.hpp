// A read-only view of a 32-bit little-endian ARM ELF image: sections, program
// headers, symbols. Enough for the budget checker and the blob flasher; every
// offset and size is bounds-checked, so a corrupt file is an error, not a crash.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace arcpilot::tools {

inline constexpr std::uint32_t kShtProgbits = 1;
inline constexpr std::uint32_t kShtNobits = 8;
inline constexpr std::uint32_t kShfWrite = 0x1;
inline constexpr std::uint32_t kShfAlloc = 0x2;
inline constexpr std::uint32_t kShfExec = 0x4;

struct ElfSection {
  std::string name;
  std::uint32_t type = 0;
  std::uint32_t flags = 0;
  std::uint32_t addr = 0;    // run-time (virtual) address
  std::uint32_t offset = 0;  // in the file
  std::uint32_t size = 0;
  std::uint32_t load_addr = 0;  // where the loader puts its bytes (LMA; = addr unless copied)
};

struct ElfSymbol {
  std::string name;
  std::uint32_t value = 0;
  std::uint32_t size = 0;
  std::uint8_t type = 0;  // STT_*
  bool defined = false;   // st_shndx != SHN_UNDEF
};

class ElfImage {
 public:
  // Loads and validates `path`; throws tools::Error ("PATH: what").
  [[nodiscard]] static ElfImage load(const std::filesystem::path& path);

  const std::vector<ElfSection>& sections() const { return sections_; }
  const std::vector<ElfSymbol>& symbols() const { return symbols_; }
  const ElfSection* section(std::string_view name) const;
  std::optional<std::uint32_t> symbol_value(std::string_view name) const;
  bool has_defined_symbol(std::string_view name) const;
  // File bytes of a PROGBITS section (empty for NOBITS or unknown).
  std::span<const std::uint8_t> section_bytes(std::string_view name) const;

 private:
  void read(const std::filesystem::path& path);
  std::vector<std::uint8_t> bytes_;
  std::vector<ElfSection> sections_;
  std::vector<ElfSymbol> symbols_;
};

}  // namespace arcpilot::tools
