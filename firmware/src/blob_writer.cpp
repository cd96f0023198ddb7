// Blob writer: the one serialiser of format v2, heap-free so that any side
// (trainer, tools, a test on the target) can use it.
#include <bit>
#include <cstring>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/crc32.hpp"

namespace arcpilot::fw {

WriteResult write_blob(const BlobContents& c, std::span<std::uint8_t> out) {
  using namespace blob;
  if (c.number_type != NumberType::kF32 && c.number_type != NumberType::kFixed) return {BlobError::kBadNumberType, 0};
  if (c.algorithm != arch::Algorithm::kArc && c.algorithm != arch::Algorithm::kDdpg)
    return {BlobError::kBadAlgorithm, 0};
  const auto shapes = arch::tensor_shapes(c.algorithm);
  const bool f32 = c.number_type == NumberType::kF32;
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    const std::size_t n = f32 ? c.f32[i].size() : c.fixed[i].size();
    if (n != shapes[i].size()) return {BlobError::kTensorSizeMismatch, 0};
  }
  if (const auto e = check_q_formats(c.number_type, c.algorithm, c.q); e != BlobError::kOk) return {e, 0};
  if (const auto e = check_params(c.params); e != BlobError::kOk) return {e, 0};
  const std::size_t size = blob_size(c.number_type, c.algorithm);
  if (out.size() < size) return {BlobError::kBufferTooSmall, 0};

  const auto b = out.first(size);
  std::memset(b.data(), 0, size);  // padding and reserved fields
  for (std::size_t i = 0; i < kMagic.size(); ++i) b[kOffMagic + i] = kMagic[i];
  put_u16(b, kOffVersion, kFormatVersion);
  put_u16(b, kOffHeaderSize, static_cast<std::uint16_t>(kHeaderSize));
  b[kOffNumberType] = static_cast<std::uint8_t>(c.number_type);
  b[kOffAlgorithm] = static_cast<std::uint8_t>(c.algorithm);
  put_u32(b, kOffTotalSize, static_cast<std::uint32_t>(size));
  put_u32(b, kOffLayoutHash, layout_hash(c.number_type, c.algorithm));
  const std::array<std::size_t, 7> dims = {arch::kObsDim, arch::kWindow,    arch::kLstmUnits,  arch::kLstmGates,
                                           arch::kHidden, arch::kActionDim, arch::kTensorCount};
  for (std::size_t i = 0; i < dims.size(); ++i) put_u16(b, kOffObsDim + 2 * i, static_cast<std::uint16_t>(dims[i]));
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    put_u16(b, kOffShapes + 4 * i, shapes[i].rows);
    put_u16(b, kOffShapes + 4 * i + 2, shapes[i].cols);
    b[kOffWeightQ + i] = static_cast<std::uint8_t>(c.q.weight[i]);
  }
  for (std::size_t i = 0; i < kActPointCount; ++i) b[kOffActQ + i] = static_cast<std::uint8_t>(c.q.act[i]);
  const std::array<float, kParamCount> params = {c.params.speed_mps,          c.params.dt_s,
                                                 c.params.action_max_rad,     c.params.d0_norm_m,
                                                 c.params.ray_range_m,        c.params.lat_acc_limit_mps2,
                                                 c.params.lat_jerk_limit_mps2};
  for (std::size_t i = 0; i < kParamCount; ++i) put_u32(b, kOffParams + 4 * i, std::bit_cast<std::uint32_t>(params[i]));
  put_u32(b, kOffShieldChord, std::bit_cast<std::uint32_t>(c.params.shield_chord_clear_m));
  put_u32(b, kOffShieldOrbit, std::bit_cast<std::uint32_t>(c.params.shield_orbit_clear_m));
  put_u16(b, kOffShieldLookahead, c.params.shield_lookahead_ticks);
  put_u16(b, kOffShieldHold, c.params.shield_hold_steps);
  put_u64(b, kOffSeed, c.seed);
  put_u32(b, kOffEpisodes, c.episodes);
  for (std::size_t i = 0; i < kTagSize; ++i) b[kOffTag + i] = c.tag[i];

  const auto offsets = tensor_offsets(c.number_type, c.algorithm);
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    put_u32(b, kOffDirectory + 8 * i, static_cast<std::uint32_t>(offsets[i]));
    put_u32(b, kOffDirectory + 8 * i + 4, static_cast<std::uint32_t>(shapes[i].size()));
    std::size_t at = offsets[i];
    if (f32) {
      for (const float v : c.f32[i]) {
        put_u32(b, at, std::bit_cast<std::uint32_t>(v));
        at += 4;
      }
    } else {
      for (const std::int16_t v : c.fixed[i]) {
        put_u16(b, at, static_cast<std::uint16_t>(v));
        at += 2;
      }
    }
  }
  Crc32 crc;
  crc.update(b.first(kOffCrc));
  crc.update(b.subspan(kOffCrc + 4));
  put_u32(b, kOffCrc, crc.value());
  return {BlobError::kOk, size};
}

}  // namespace arcpilot::fw
