// Blob reader: every check a flight computer makes before trusting the weights.
#include "arcpilot/fw/blob.hpp"

#include <bit>
#include <cmath>

#include "arcpilot/fw/crc32.hpp"

namespace arcpilot::fw {
namespace {

using namespace blob;

struct ErrorText {
  const char* name;
  const char* message;
};

constexpr std::array<ErrorText, static_cast<std::size_t>(BlobError::kCount)> kErrorText = {{
    {"ok", "blob valid"},
    {"too_small", "blob smaller than its 256-byte header"},
    {"bad_magic", "not a weight blob: magic is not \"APWB\""},
    {"bad_version", "unsupported blob format version (this firmware reads versions 1 and 2)"},
    {"bad_header_size", "header size field is not 256 (the header size of v1 and v2)"},
    {"bad_number_type", "unknown number type (expected 1 = f32 or 2 = fixed)"},
    {"bad_algorithm", "unknown algorithm (expected 1 = ARC or 2 = DDPG)"},
    {"bad_reserved", "a reserved header field is not zero"},
    {"bad_total_size", "total size field is not the size of this layout (multiple of 16, within the limit)"},
    {"truncated", "blob truncated: fewer bytes than its total size field"},
    {"arch_mismatch", "architecture descriptor (dims or tensor shapes) differs from this firmware's network"},
    {"layout_hash_mismatch", "layout hash differs from this firmware's layout"},
    {"bad_q_format", "Q format out of range [0, 15], set for an unused point, or LSTM alignment shift > 27"},
    {"bad_params", "flight parameter non-finite or out of range"},
    {"tensor_size_mismatch", "tensor directory element count differs from the tensor's shape"},
    {"tensor_misaligned", "tensor not 16-byte aligned in memory (offset, or the blob's base address)"},
    {"tensor_out_of_bounds", "tensor lies outside the blob's payload"},
    {"tensor_overlap", "tensors out of order or overlapping"},
    {"bad_padding", "padding byte between tensors is not zero"},
    {"bad_crc", "CRC32 mismatch: blob corrupted"},
    {"buffer_too_small", "output buffer too small for the blob"},
    {"bad_shield_params",
     "shield parameter out of range: clearances finite in [0, 50] m, look-ahead at most 20 ticks, hold at most 1000 "
     "steps"},
}};

bool all_zero(std::span<const std::uint8_t> b) {
  for (const auto v : b) {
    if (v != 0) return false;
  }
  return true;
}

float get_f32(std::span<const std::uint8_t> b, std::size_t off) { return std::bit_cast<float>(get_u32(b, off)); }

bool fits_fixed(std::int8_t q) { return q >= 0 && q <= kMaxFracBits; }

}  // namespace

const char* blob_error_message(BlobError e) {
  const auto i = static_cast<std::size_t>(e);
  return i < kErrorText.size() ? kErrorText[i].message : "unknown blob error";
}

const char* blob_error_name(BlobError e) {
  const auto i = static_cast<std::size_t>(e);
  return i < kErrorText.size() ? kErrorText[i].name : "unknown";
}

BlobError check_q_formats(NumberType t, arch::Algorithm a, const QFormats& q) {
  if (t == NumberType::kF32) {
    for (const auto v : q.weight) {
      if (v != 0) return BlobError::kBadQFormat;
    }
    for (const auto v : q.act) {
      if (v != 0) return BlobError::kBadQFormat;
    }
    return BlobError::kOk;
  }
  const auto shapes = arch::tensor_shapes(a);
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    const bool used = shapes[i].size() != 0;
    if (used ? !fits_fixed(q.weight[i]) : q.weight[i] != 0) return BlobError::kBadQFormat;
  }
  const bool arc = a == arch::Algorithm::kArc;
  for (std::size_t i = 0; i < kActPointCount; ++i) {
    const auto p = static_cast<ActPoint>(i);
    const bool lstm_point = p == ActPoint::kGatePre || p == ActPoint::kCell || p == ActPoint::kHidden;
    const bool used = arc || !lstm_point;
    if (used ? !fits_fixed(q.act[i]) : q.act[i] != 0) return BlobError::kBadQFormat;
  }
  if (arc) {
    const int fx =
        q.weight[static_cast<std::size_t>(arch::Tensor::kLstmWx)] + q.act[static_cast<std::size_t>(ActPoint::kInput)];
    const int fh =
        q.weight[static_cast<std::size_t>(arch::Tensor::kLstmWh)] + q.act[static_cast<std::size_t>(ActPoint::kHidden)];
    const int fb = q.weight[static_cast<std::size_t>(arch::Tensor::kLstmB)];
    const int hi = fx > fh ? (fx > fb ? fx : fb) : (fh > fb ? fh : fb);
    const int lo = fx < fh ? fx : fh;
    if (hi - lo > kMaxLstmAlignShift) return BlobError::kBadQFormat;
  }
  return BlobError::kOk;
}

BlobError check_params(const FlightParams& p) {
  const auto ok = [](float v, float max) { return std::isfinite(v) && v > 0.0f && v <= max; };
  const bool good = ok(p.speed_mps, kMaxSpeedMps) && ok(p.dt_s, kMaxDtS) && ok(p.action_max_rad, kMaxActionRad) &&
                    ok(p.d0_norm_m, kMaxD0NormM) && ok(p.ray_range_m, kMaxRayRangeM) &&
                    ok(p.lat_acc_limit_mps2, kMaxLatAccMps2) && ok(p.lat_jerk_limit_mps2, kMaxLatJerkMps2);
  if (!good) return BlobError::kBadParams;
  const auto clear_ok = [](float v) { return std::isfinite(v) && v >= 0.0f && v <= kMaxShieldClearM; };
  const bool shield = clear_ok(p.shield_chord_clear_m) && clear_ok(p.shield_orbit_clear_m) &&
                      p.shield_lookahead_ticks <= kMaxShieldLookaheadTicks &&
                      p.shield_hold_steps <= kMaxShieldHoldSteps;
  return shield ? BlobError::kOk : BlobError::kBadShieldParams;
}

BlobError parse_blob(std::span<const std::uint8_t> bytes, BlobInfo& out) {
  if (bytes.size() < kHeaderSize) return BlobError::kTooSmall;
  for (std::size_t i = 0; i < kMagic.size(); ++i) {
    if (bytes[kOffMagic + i] != kMagic[i]) return BlobError::kBadMagic;
  }
  BlobInfo info{};
  info.format_version = get_u16(bytes, kOffVersion);
  if (info.format_version < kOldestFormatVersion || info.format_version > kFormatVersion) return BlobError::kBadVersion;
  const bool v1 = info.format_version == 1;
  if (get_u16(bytes, kOffHeaderSize) != kHeaderSize) return BlobError::kBadHeaderSize;
  const std::uint8_t nt = bytes[kOffNumberType];
  if (nt != static_cast<std::uint8_t>(NumberType::kF32) && nt != static_cast<std::uint8_t>(NumberType::kFixed)) {
    return BlobError::kBadNumberType;
  }
  info.number_type = static_cast<NumberType>(nt);
  const std::uint8_t al = bytes[kOffAlgorithm];
  if (al != static_cast<std::uint8_t>(arch::Algorithm::kArc) &&
      al != static_cast<std::uint8_t>(arch::Algorithm::kDdpg)) {
    return BlobError::kBadAlgorithm;
  }
  info.algorithm = static_cast<arch::Algorithm>(al);
  if (get_u16(bytes, kOffReserved0) != 0 || get_u16(bytes, kOffReserved1) != 0 || get_u32(bytes, kOffReserved2) != 0 ||
      !all_zero(
          bytes.subspan(v1 ? kOffReserved3V1 : kOffReserved3, kHeaderSize - (v1 ? kOffReserved3V1 : kOffReserved3)))) {
    return BlobError::kBadReserved;
  }
  info.total_size = get_u32(bytes, kOffTotalSize);
  const std::size_t expected_size = blob_size(info.number_type, info.algorithm);
  if (info.total_size != expected_size) return BlobError::kBadTotalSize;
  if (bytes.size() < info.total_size) return BlobError::kTruncated;
  const auto blob = bytes.first(info.total_size);

  // Architecture descriptor against the compiled-in network.
  const std::array<std::size_t, 7> dims = {arch::kObsDim, arch::kWindow,    arch::kLstmUnits,  arch::kLstmGates,
                                           arch::kHidden, arch::kActionDim, arch::kTensorCount};
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (get_u16(blob, kOffObsDim + 2 * i) != dims[i]) return BlobError::kArchMismatch;
  }
  const auto shapes = arch::tensor_shapes(info.algorithm);
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    if (get_u16(blob, kOffShapes + 4 * i) != shapes[i].rows ||
        get_u16(blob, kOffShapes + 4 * i + 2) != shapes[i].cols) {
      return BlobError::kArchMismatch;
    }
  }
  info.layout_hash = get_u32(blob, kOffLayoutHash);
  if (info.layout_hash != layout_hash(info.number_type, info.algorithm, info.format_version)) {
    return BlobError::kLayoutHashMismatch;
  }

  for (std::size_t i = 0; i < arch::kTensorCount; ++i)
    info.q.weight[i] = static_cast<std::int8_t>(blob[kOffWeightQ + i]);
  for (std::size_t i = 0; i < kActPointCount; ++i) info.q.act[i] = static_cast<std::int8_t>(blob[kOffActQ + i]);
  if (const auto e = check_q_formats(info.number_type, info.algorithm, info.q); e != BlobError::kOk) return e;

  info.params.speed_mps = get_f32(blob, kOffParams + 0);
  info.params.dt_s = get_f32(blob, kOffParams + 4);
  info.params.action_max_rad = get_f32(blob, kOffParams + 8);
  info.params.d0_norm_m = get_f32(blob, kOffParams + 12);
  info.params.ray_range_m = get_f32(blob, kOffParams + 16);
  info.params.lat_acc_limit_mps2 = get_f32(blob, kOffParams + 20);
  info.params.lat_jerk_limit_mps2 = get_f32(blob, kOffParams + 24);
  if (!v1) {  // v1 flies FlightParams' shield defaults
    info.params.shield_chord_clear_m = get_f32(blob, kOffShieldChord);
    info.params.shield_orbit_clear_m = get_f32(blob, kOffShieldOrbit);
    info.params.shield_lookahead_ticks = get_u16(blob, kOffShieldLookahead);
    info.params.shield_hold_steps = get_u16(blob, kOffShieldHold);
  }
  if (const auto e = check_params(info.params); e != BlobError::kOk) return e;

  info.seed = get_u64(blob, kOffSeed);
  info.episodes = get_u32(blob, kOffEpisodes);
  for (std::size_t i = 0; i < kTagSize; ++i) info.tag[i] = blob[kOffTag + i];

  // Tensor directory: sizes, alignment in memory, bounds, order, zero padding.
  const std::size_t elem = element_size(info.number_type);
  const auto base = reinterpret_cast<std::uintptr_t>(bytes.data());
  std::size_t cursor = kHeaderSize;  // end of the previous tensor
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) {
    TensorRef& t = info.tensors[i];
    t.offset = get_u32(blob, kOffDirectory + 8 * i);
    t.count = get_u32(blob, kOffDirectory + 8 * i + 4);
    if (t.count != shapes[i].size()) return BlobError::kTensorSizeMismatch;
    if ((base + t.offset) % kAlign != 0) return BlobError::kTensorMisaligned;
    if (t.offset < kHeaderSize || t.offset > info.total_size ||
        std::size_t{t.count} * elem > info.total_size - t.offset) {
      return BlobError::kTensorOutOfBounds;
    }
    if (t.offset < cursor) return BlobError::kTensorOverlap;
    if (!all_zero(blob.subspan(cursor, t.offset - cursor))) return BlobError::kBadPadding;
    cursor = t.offset + std::size_t{t.count} * elem;
    info.policy_params += t.count;
  }
  if (!all_zero(blob.subspan(cursor))) return BlobError::kBadPadding;

  Crc32 crc;
  crc.update(blob.first(kOffCrc));
  crc.update(blob.subspan(kOffCrc + 4));
  info.crc32 = get_u32(blob, kOffCrc);
  if (crc.value() != info.crc32) return BlobError::kBadCrc;

  out = info;
  return BlobError::kOk;
}

}  // namespace arcpilot::fw
