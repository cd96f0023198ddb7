// Weight blob format v2 (and v1, still read): byte offsets, enums and derived
// sizes shared by the reader (firmware) and the writer (trainer, tools).
// docs/BLOB_FORMAT.md is the byte-level table; keep the two in step.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/byte_order.hpp"

namespace arcpilot::fw {

enum class NumberType : std::uint8_t { kF32 = 1, kFixed = 2 };

// Points of the fixed-point datapath whose Q format the blob stores.
enum class ActPoint : std::uint8_t {
  kInput = 0,  // normalised observation, [0, 1]
  kGatePre,    // LSTM gate pre-activations (all four gates)
  kCell,       // LSTM cell state c
  kHidden,     // LSTM output h, |h| < 1
  kDense1,     // Dense1 output after ReLU
  kDense2,     // Dense2 output after ReLU
  kOutPre,     // Dense3 output before tanh
  kCount
};
inline constexpr std::size_t kActPointCount = static_cast<std::size_t>(ActPoint::kCount);

// Q format = number of fractional bits of an int16 value (value = raw / 2^frac).
inline constexpr int kMaxFracBits = 15;

struct QFormats {
  std::array<std::int8_t, arch::kTensorCount> weight{};  // per tensor, by arch::Tensor
  std::array<std::int8_t, kActPointCount> act{};         // per ActPoint
  bool operator==(const QFormats&) const = default;
};

namespace blob {

inline constexpr std::array<std::uint8_t, 4> kMagic = {'A', 'P', 'W', 'B'};
// The writer writes kFormatVersion; the reader also takes kOldestFormatVersion..
// (v1: no shield parameters, the defaults of FlightParams fly).
inline constexpr std::uint16_t kFormatVersion = 2;
inline constexpr std::uint16_t kOldestFormatVersion = 1;
inline constexpr std::size_t kAlign = 16;  // tensors, and the blob's base address
inline constexpr std::size_t kTagSize = 32;

// Flight parameters a blob may carry: each finite and in (0, max].
inline constexpr float kMaxSpeedMps = 1000.0f;
inline constexpr float kMaxDtS = 60.0f;
inline constexpr float kMaxActionRad = static_cast<float>(cfg::kPi);
inline constexpr float kMaxD0NormM = 1.0e6f;
inline constexpr float kMaxRayRangeM = 1.0e5f;
inline constexpr float kMaxLatAccMps2 = 1000.0f;
inline constexpr float kMaxLatJerkMps2 = 1000.0f;
// v2's shield parameters: clearances finite in [0, max]; the look-ahead at most
// the longest of the guard's straight-then-orbit plans; the hold at most this.
inline constexpr float kMaxShieldClearM = 50.0f;
inline constexpr std::uint16_t kMaxShieldLookaheadTicks = cfg::kRuleStraightTicks.back();
inline constexpr std::uint16_t kMaxShieldHoldSteps = 1000;
// The LSTM gate sum aligns Wx*x, Wh*h and b to the largest of their fractions
// in int64: a shift of at most this keeps |sum| < 2^63 (docs/BLOB_FORMAT.md).
inline constexpr int kMaxLstmAlignShift = 27;

// Header field offsets (bytes from the blob start). All little-endian.
inline constexpr std::size_t kOffMagic = 0;         // u8[4]
inline constexpr std::size_t kOffVersion = 4;       // u16
inline constexpr std::size_t kOffHeaderSize = 6;    // u16
inline constexpr std::size_t kOffNumberType = 8;    // u8
inline constexpr std::size_t kOffAlgorithm = 9;     // u8
inline constexpr std::size_t kOffReserved0 = 10;    // u16, zero
inline constexpr std::size_t kOffTotalSize = 12;    // u32
inline constexpr std::size_t kOffCrc = 16;          // u32
inline constexpr std::size_t kOffLayoutHash = 20;   // u32
inline constexpr std::size_t kOffObsDim = 24;       // u16 (descriptor starts here)
inline constexpr std::size_t kOffWindow = 26;       // u16
inline constexpr std::size_t kOffLstmUnits = 28;    // u16
inline constexpr std::size_t kOffLstmGates = 30;    // u16
inline constexpr std::size_t kOffHidden = 32;       // u16
inline constexpr std::size_t kOffActionDim = 34;    // u16
inline constexpr std::size_t kOffTensorCount = 36;  // u16
inline constexpr std::size_t kOffReserved1 = 38;    // u16, zero
inline constexpr std::size_t kOffShapes = 40;       // kTensorCount x (u16 rows, u16 cols)
inline constexpr std::size_t kDescriptorEnd = kOffShapes + 4 * arch::kTensorCount;  // 76
inline constexpr std::size_t kOffWeightQ = kDescriptorEnd;                          // i8[9]
inline constexpr std::size_t kOffActQ = kOffWeightQ + arch::kTensorCount;           // i8[7]
inline constexpr std::size_t kOffParams = kOffActQ + kActPointCount;                // f32[7]
inline constexpr std::size_t kParamCount = 7;
inline constexpr std::size_t kOffSeed = kOffParams + 4 * kParamCount;  // u64
inline constexpr std::size_t kOffEpisodes = kOffSeed + 8;              // u32
inline constexpr std::size_t kOffReserved2 = kOffEpisodes + 4;         // u32, zero
inline constexpr std::size_t kOffTag = kOffReserved2 + 4;              // u8[32]
inline constexpr std::size_t kOffDirectory = kOffTag + kTagSize;       // kTensorCount x (u32 off, u32 count)
inline constexpr std::size_t kDirectoryEnd = kOffDirectory + 8 * arch::kTensorCount;
// v2 only (v1: zero, reserved): the shield's parameters.
inline constexpr std::size_t kOffShieldChord = kDirectoryEnd;            // f32, m
inline constexpr std::size_t kOffShieldOrbit = kOffShieldChord + 4;      // f32, m
inline constexpr std::size_t kOffShieldLookahead = kOffShieldOrbit + 4;  // u16, ticks
inline constexpr std::size_t kOffShieldHold = kOffShieldLookahead + 2;   // u16, steps
inline constexpr std::size_t kOffReserved3V1 = kDirectoryEnd;            // v1: zero up to kHeaderSize
inline constexpr std::size_t kOffReserved3 = kOffShieldHold + 2;         // v2: zero up to kHeaderSize
inline constexpr std::size_t kHeaderSize = 256;
static_assert(kOffParams == 92 && kOffSeed == 120 && kOffTag == 136 && kOffDirectory == 168);
static_assert(kDirectoryEnd == 240 && kOffReserved3 == 252 && kHeaderSize % kAlign == 0);

constexpr std::size_t align_up(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

constexpr std::size_t element_size(NumberType t) { return t == NumberType::kF32 ? 4 : 2; }

// Offset of each tensor as the writer lays them out: in arch::Tensor order, each
// at the next 16-byte boundary (an empty tensor takes the current boundary).
constexpr std::array<std::size_t, arch::kTensorCount> tensor_offsets(NumberType t, arch::Algorithm a) {
  std::array<std::size_t, arch::kTensorCount> off{};
  std::size_t cursor = kHeaderSize;
  const auto shapes = arch::tensor_shapes(a);
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    off[i] = cursor;
    cursor = align_up(cursor + shapes[i].size() * element_size(t));
  }
  return off;
}

constexpr std::size_t blob_size(NumberType t, arch::Algorithm a) {
  const auto shapes = arch::tensor_shapes(a);
  const auto off = tensor_offsets(t, a);
  return align_up(off[arch::kTensorCount - 1] + shapes[arch::kTensorCount - 1].size() * element_size(t));
}

inline constexpr std::size_t kMaxBlobSize = blob_size(NumberType::kF32, arch::Algorithm::kArc);

// FNV-1a 32 over the layout identity: format version, number type, algorithm and
// the canonical descriptor bytes (dims, tensor count, shapes) for this build. A
// blob carries the hash of its own version.
constexpr std::uint32_t fnv1a_step(std::uint32_t h, std::uint8_t b) { return (h ^ b) * 16777619u; }
constexpr std::uint32_t fnv1a_u16(std::uint32_t h, std::uint16_t v) {
  return fnv1a_step(fnv1a_step(h, static_cast<std::uint8_t>(v & 0xFFu)), static_cast<std::uint8_t>(v >> 8));
}
constexpr std::uint32_t layout_hash(NumberType t, arch::Algorithm a, std::uint16_t version = kFormatVersion) {
  std::uint32_t h = 2166136261u;
  h = fnv1a_u16(h, version);
  h = fnv1a_step(h, static_cast<std::uint8_t>(t));
  h = fnv1a_step(h, static_cast<std::uint8_t>(a));
  for (std::size_t v : {arch::kObsDim, arch::kWindow, arch::kLstmUnits, arch::kLstmGates, arch::kHidden,
                        arch::kActionDim, arch::kTensorCount, std::size_t{0}}) {
    h = fnv1a_u16(h, static_cast<std::uint16_t>(v));
  }
  for (const auto& s : arch::tensor_shapes(a)) {
    h = fnv1a_u16(h, s.rows);
    h = fnv1a_u16(h, s.cols);
  }
  return h;
}

}  // namespace blob
}  // namespace arcpilot::fw
