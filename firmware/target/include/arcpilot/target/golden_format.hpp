// The self-test vector format of the .golden section (docs/TARGET.md): a header
// then one fixed-size record per tick, little-endian. Shared by the image (reader)
// and the host harness (writer), so both agree by construction.
#pragma once

#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/arch.hpp"

namespace arcpilot::target::golden {

inline constexpr std::uint32_t kMagic = 0x31564741u;  // "AGV1"
inline constexpr std::uint16_t kVersion = 1;

// Header fields (bytes from the section start).
inline constexpr std::size_t kOffMagic = 0;        // u32
inline constexpr std::size_t kOffVersion = 4;      // u16
inline constexpr std::size_t kOffHeaderSize = 6;   // u16
inline constexpr std::size_t kOffCount = 8;        // u32 records
inline constexpr std::size_t kOffRecordSize = 12;  // u32
inline constexpr std::size_t kOffCrc = 16;         // u32 CRC-32 of all records
inline constexpr std::size_t kHeaderSize = 32;     // rest zero

// What the harness does at a record.
enum class Kind : std::uint32_t {
  kFresh = 0,  // Controller::step(sensor set)
  kStale = 1,  // Controller::step_stale(tick)
  kRearm = 2,  // Controller::reset_episode(), no command printed
};

// Record fields: tick u32, kind u32, then f32 psi, speed, chi, d0, d1..d9.
inline constexpr std::size_t kRecOffTick = 0;
inline constexpr std::size_t kRecOffKind = 4;
inline constexpr std::size_t kRecOffFloats = 8;
inline constexpr std::size_t kRecFloats = 4 + arch::kRays;
inline constexpr std::size_t kRecordSize = 64;
static_assert(kRecOffFloats + 4 * kRecFloats <= kRecordSize);

// Bounded by the .golden window (512 KiB in toolchain/mps2-an386.ld).
inline constexpr std::uint32_t kMaxRecords = 8000;

// Exit codes of the image.
inline constexpr int kExitOk = 0;            // self-test ran, blob armed
inline constexpr int kExitBlobRejected = 2;  // blob refused: never left BOOT
inline constexpr int kExitBadGolden = 3;     // .golden present but malformed
inline constexpr int kExitNoGolden = 4;      // no vectors: run_selftest returns it and the image flies instead

}  // namespace arcpilot::target::golden
