// Every rejection path of the blob reader, each with its own code.
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/policy.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "blob_test_util.hpp"

namespace {

using namespace arcpilot;
using namespace arcpilot::fw::blob;
using arcpilot::fw::get_u16, arcpilot::fw::get_u32, arcpilot::fw::get_u64;
using arcpilot::fw::put_u16, arcpilot::fw::put_u32, arcpilot::fw::put_u64;
using fw::BlobError;
using fw::NumberType;
using arch::Algorithm;
using blobtest::fix_crc;
using blobtest::parse;

struct Case {
  NumberType type;
  Algorithm algo;
};

class BlobReader : public ::testing::TestWithParam<Case> {
 protected:
  std::vector<std::uint8_t> good() const { return tools::make_random_blob(11, GetParam().type, GetParam().algo); }
};

INSTANTIATE_TEST_SUITE_P(AllKinds, BlobReader,
                         ::testing::Values(Case{NumberType::kF32, Algorithm::kArc},
                                           Case{NumberType::kFixed, Algorithm::kArc},
                                           Case{NumberType::kF32, Algorithm::kDdpg},
                                           Case{NumberType::kFixed, Algorithm::kDdpg}),
                         [](const auto& i) {
                           return std::string(i.param.type == NumberType::kF32 ? "f32" : "fixed") +
                                  (i.param.algo == Algorithm::kArc ? "_arc" : "_ddpg");
                         });

TEST_P(BlobReader, AcceptsValidBlobAndReportsFields) {
  const auto b = good();
  ASSERT_EQ(b.size(), blob_size(GetParam().type, GetParam().algo));
  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(b, info), BlobError::kOk);
  EXPECT_EQ(info.format_version, 2);
  EXPECT_EQ(info.number_type, GetParam().type);
  EXPECT_EQ(info.algorithm, GetParam().algo);
  EXPECT_EQ(info.policy_params, arch::policy_params(GetParam().algo));
  EXPECT_EQ(info.seed, 11u);
  EXPECT_EQ(info.total_size, b.size());
  EXPECT_EQ(info.layout_hash, layout_hash(GetParam().type, GetParam().algo));
}

TEST_P(BlobReader, RejectsEveryTruncation) {
  const auto b = good();
  for (std::size_t n = 0; n < b.size(); ++n) {
    fw::BlobInfo info;
    const auto e = fw::parse_blob(std::span<const std::uint8_t>(b.data(), n), info);
    ASSERT_EQ(e, n < kHeaderSize ? BlobError::kTooSmall : BlobError::kTruncated) << "length " << n;
  }
}

TEST_P(BlobReader, AcceptsTrailingFlashBytes) {
  auto b = good();
  const auto n = b.size();
  b.resize(n + 4096, 0xFF);  // an erased flash partition after the blob
  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(b, info), BlobError::kOk);
  EXPECT_EQ(info.total_size, n);
}

// One field changed, CRC recomputed: the field's own code.
TEST_P(BlobReader, EachFieldWrongHasItsOwnCode) {
  const auto base = good();
  const auto expect = [&](const char* what, BlobError code, auto&& edit, bool refresh_crc = true) {
    auto b = base;
    edit(b);
    if (refresh_crc) fix_crc(b);
    EXPECT_EQ(parse(b), code) << what << ": got " << fw::blob_error_name(parse(b));
  };
  using B = std::vector<std::uint8_t>;
  expect("magic", BlobError::kBadMagic, [](B& b) { b[kOffMagic + 3] = 'X'; });
  expect("version", BlobError::kBadVersion, [](B& b) { put_u16(b, kOffVersion, 3); });
  expect("version 0", BlobError::kBadVersion, [](B& b) { put_u16(b, kOffVersion, 0); });
  expect("header size", BlobError::kBadHeaderSize, [](B& b) { put_u16(b, kOffHeaderSize, 240); });
  expect("number type 0", BlobError::kBadNumberType, [](B& b) { b[kOffNumberType] = 0; });
  expect("number type 3", BlobError::kBadNumberType, [](B& b) { b[kOffNumberType] = 3; });
  expect("algorithm", BlobError::kBadAlgorithm, [](B& b) { b[kOffAlgorithm] = 7; });
  expect("reserved0", BlobError::kBadReserved, [](B& b) { b[kOffReserved0] = 1; });
  expect("reserved1", BlobError::kBadReserved, [](B& b) { b[kOffReserved1 + 1] = 1; });
  expect("reserved2", BlobError::kBadReserved, [](B& b) { b[kOffReserved2 + 2] = 1; });
  expect("reserved3", BlobError::kBadReserved, [](B& b) { b[kHeaderSize - 1] = 1; });
  expect("reserved3 first byte", BlobError::kBadReserved, [](B& b) { b[kOffReserved3] = 1; });
  // A v2 blob's header relabelled v1: its shield fields are v1's reserved bytes.
  expect("v2 header as v1", BlobError::kBadReserved, [](B& b) { put_u16(b, kOffVersion, 1); });
  // ... and with them zeroed, the layout hash is v2's, not v1's.
  expect("v2 hash in a v1 blob", BlobError::kLayoutHashMismatch, [](B& b) {
    put_u16(b, kOffVersion, 1);
    for (std::size_t i = kOffReserved3V1; i < kHeaderSize; ++i) b[i] = 0;
  });
  expect("total size +16", BlobError::kBadTotalSize,
         [](B& b) { put_u32(b, kOffTotalSize, get_u32(b, kOffTotalSize) + 16); });
  expect("total size odd", BlobError::kBadTotalSize,
         [](B& b) { put_u32(b, kOffTotalSize, get_u32(b, kOffTotalSize) - 1); });
  // The other number type's layout has another size: the size check names it.
  expect("number type swapped", BlobError::kBadTotalSize,
         [](B& b) { b[kOffNumberType] = b[kOffNumberType] == 1 ? 2 : 1; });
  for (std::size_t d = 0; d < 7; ++d) {
    expect("descriptor dim", BlobError::kArchMismatch, [d](B& b) {
      put_u16(b, kOffObsDim + 2 * d, static_cast<std::uint16_t>(get_u16(b, kOffObsDim + 2 * d) + 1));
    });
  }
  for (std::size_t t = 0; t < arch::kTensorCount; ++t) {
    expect("shape rows", BlobError::kArchMismatch, [t](B& b) {
      put_u16(b, kOffShapes + 4 * t, static_cast<std::uint16_t>(get_u16(b, kOffShapes + 4 * t) ^ 1));
    });
    expect("shape cols", BlobError::kArchMismatch, [t](B& b) {
      put_u16(b, kOffShapes + 4 * t + 2, static_cast<std::uint16_t>(get_u16(b, kOffShapes + 4 * t + 2) ^ 2));
    });
  }
  expect("layout hash", BlobError::kLayoutHashMismatch,
         [](B& b) { put_u32(b, kOffLayoutHash, get_u32(b, kOffLayoutHash) ^ 0x100u); });
  const bool fixed = GetParam().type == NumberType::kFixed;
  const bool arc = GetParam().algo == Algorithm::kArc;
  if (fixed) {
    expect("weight q 16", BlobError::kBadQFormat, [](B& b) { b[kOffWeightQ + 5] = 16; });
    expect("weight q -1", BlobError::kBadQFormat, [](B& b) { b[kOffWeightQ + 5] = 0xFF; });
    expect("act q 16", BlobError::kBadQFormat, [](B& b) { b[kOffActQ + 4] = 16; });
    if (!arc) {
      expect("unused lstm weight q", BlobError::kBadQFormat, [](B& b) { b[kOffWeightQ + 0] = 3; });
      expect("unused lstm act q", BlobError::kBadQFormat, [](B& b) { b[kOffActQ + 2] = 3; });
    } else {
      // Wx*x at fraction 0, b at fraction 15 + Wh*h at 15 + 15: shift 30 > 27.
      expect("lstm shift", BlobError::kBadQFormat, [](B& b) {
        b[kOffWeightQ + 0] = 0;
        b[kOffActQ + 0] = 0;
        b[kOffWeightQ + 1] = 15;
        b[kOffActQ + 3] = 15;
      });
    }
  } else {
    expect("f32 weight q set", BlobError::kBadQFormat, [](B& b) { b[kOffWeightQ + 5] = 1; });
    expect("f32 act q set", BlobError::kBadQFormat, [](B& b) { b[kOffActQ] = 1; });
  }
  for (std::size_t p = 0; p < kParamCount; ++p) {
    expect("param NaN", BlobError::kBadParams, [p](B& b) {
      put_u32(b, kOffParams + 4 * p, std::bit_cast<std::uint32_t>(std::numeric_limits<float>::quiet_NaN()));
    });
    expect("param negative", BlobError::kBadParams,
           [p](B& b) { put_u32(b, kOffParams + 4 * p, std::bit_cast<std::uint32_t>(-1.0f)); });
    expect("param inf", BlobError::kBadParams, [p](B& b) {
      put_u32(b, kOffParams + 4 * p, std::bit_cast<std::uint32_t>(std::numeric_limits<float>::infinity()));
    });
  }
  for (const std::size_t off : {kOffShieldChord, kOffShieldOrbit}) {
    expect("shield clearance NaN", BlobError::kBadShieldParams,
           [off](B& b) { put_u32(b, off, std::bit_cast<std::uint32_t>(std::numeric_limits<float>::quiet_NaN())); });
    expect("shield clearance negative", BlobError::kBadShieldParams,
           [off](B& b) { put_u32(b, off, std::bit_cast<std::uint32_t>(-0.5f)); });
    expect("shield clearance too large", BlobError::kBadShieldParams,
           [off](B& b) { put_u32(b, off, std::bit_cast<std::uint32_t>(std::nextafter(kMaxShieldClearM, 100.0f))); });
  }
  expect("shield look-ahead", BlobError::kBadShieldParams,
         [](B& b) { put_u16(b, kOffShieldLookahead, kMaxShieldLookaheadTicks + 1); });
  expect("shield hold", BlobError::kBadShieldParams, [](B& b) { put_u16(b, kOffShieldHold, kMaxShieldHoldSteps + 1); });
  constexpr std::size_t d2 = static_cast<std::size_t>(arch::Tensor::kDense2W);
  constexpr std::size_t d3b = static_cast<std::size_t>(arch::Tensor::kDense3B);
  expect("count", BlobError::kTensorSizeMismatch, [](B& b) { put_u32(b, kOffDirectory + 8 * d2 + 4, 39999); });
  expect("offset misaligned", BlobError::kTensorMisaligned,
         [](B& b) { put_u32(b, kOffDirectory + 8 * d2, get_u32(b, kOffDirectory + 8 * d2) + 8); });
  expect("offset past end", BlobError::kTensorOutOfBounds,
         [](B& b) { put_u32(b, kOffDirectory + 8 * d3b, get_u32(b, kOffTotalSize)); });
  expect("offset in header", BlobError::kTensorOutOfBounds, [](B& b) { put_u32(b, kOffDirectory + 8 * d2, 128); });
  expect("offset huge", BlobError::kTensorOutOfBounds, [](B& b) { put_u32(b, kOffDirectory + 8 * d2, 0xFFFFFFF0u); });
  expect("overlap", BlobError::kTensorOverlap,
         [](B& b) { put_u32(b, kOffDirectory + 8 * d2, get_u32(b, kOffDirectory + 8 * (d2 - 1))); });
  expect("padding", BlobError::kBadPadding, [](B& b) { b[get_u32(b, kOffTotalSize) - 1] = 0x5A; });
  expect(
      "stale crc", BlobError::kBadCrc, [](B& b) { b[get_u32(b, kOffDirectory + 8 * 5) + 7] ^= 0x10; }, false);
  expect(
      "crc field", BlobError::kBadCrc, [](B& b) { b[kOffCrc] ^= 1; }, false);
}

// Any single bit flip is rejected: all eight bits of each header byte; in the
// payload every byte once (bit = byte index mod 8) for the smallest blob (fixed
// DDPG), every 61st byte for the others (each parse runs the CRC over the blob).
TEST_P(BlobReader, RejectsSingleBitFlipAtEveryByte) {
  auto b = good();
  const bool every = GetParam().type == NumberType::kFixed && GetParam().algo == Algorithm::kDdpg;
  const std::size_t stride = every ? 1 : 61;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t flips = 0;
  for (std::size_t i = 0; i < b.size(); i += (i < kHeaderSize ? 1 : stride)) {
    const int first = i < kHeaderSize ? 0 : static_cast<int>(i % 8);
    const int last = i < kHeaderSize ? 7 : first;
    for (int bit = first; bit <= last; ++bit) {
      b[i] ^= static_cast<std::uint8_t>(1u << bit);
      ASSERT_NE(parse(b), BlobError::kOk) << "byte " << i << " bit " << bit;
      b[i] ^= static_cast<std::uint8_t>(1u << bit);
      ++flips;
    }
  }
  ASSERT_EQ(parse(b), BlobError::kOk);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%zu single-bit flips rejected in %.2f s\n", flips, s);
}

TEST_P(BlobReader, RejectsMisalignedBase) {
  const auto b = good();
  for (std::size_t shift : {1u, 2u, 4u, 8u, 12u}) {
    blobtest::Buffer buf(b, shift);
    fw::BlobInfo info;
    EXPECT_EQ(fw::parse_blob(buf.span(), info), BlobError::kTensorMisaligned) << shift;
  }
  blobtest::Buffer aligned(b, 16);
  fw::BlobInfo info;
  EXPECT_EQ(fw::parse_blob(aligned.span(), info), BlobError::kOk);
}

TEST_P(BlobReader, PolicyLoadFailureLeavesStateUnchanged) {
  const auto b = good();
  fw::Policy p;
  auto bad = b;
  bad[kOffMagic] = 0;
  EXPECT_EQ(p.load(bad), BlobError::kBadMagic);
  EXPECT_FALSE(p.loaded());
  ASSERT_EQ(p.load(b), BlobError::kOk);
  const auto crc = p.info().crc32;
  const auto other = tools::make_random_blob(12, GetParam().type, GetParam().algo);
  auto corrupt = other;
  corrupt[corrupt.size() / 2] ^= 4;
  EXPECT_EQ(p.load(corrupt), BlobError::kBadCrc);
  EXPECT_TRUE(p.loaded());
  EXPECT_EQ(p.info().crc32, crc);
}

TEST(BlobErrors, EveryCodeHasDistinctNameAndMessage) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(BlobError::kCount); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      EXPECT_STRNE(fw::blob_error_message(static_cast<BlobError>(i)),
                   fw::blob_error_message(static_cast<BlobError>(k)));
      EXPECT_STRNE(fw::blob_error_name(static_cast<BlobError>(i)), fw::blob_error_name(static_cast<BlobError>(k)));
    }
  }
  EXPECT_STREQ(fw::blob_error_name(static_cast<BlobError>(200)), "unknown");
}

TEST(BlobWriter, RejectsBadContents) {
  const auto t = tools::random_tensors(Algorithm::kArc, 3);
  fw::BlobContents c;
  for (std::size_t i = 0; i < arch::kTensorCount; ++i) c.f32[i] = t[i];
  std::vector<std::uint8_t> out(kMaxBlobSize);
  EXPECT_EQ(fw::write_blob(c, out).error, BlobError::kOk);
  EXPECT_EQ(fw::write_blob(c, std::span(out).first(out.size() - 1)).error, BlobError::kBufferTooSmall);
  auto c2 = c;
  c2.f32[4] = std::span<const float>(t[4]).first(10);
  EXPECT_EQ(fw::write_blob(c2, out).error, BlobError::kTensorSizeMismatch);
  auto c3 = c;
  c3.q.weight[0] = 3;
  EXPECT_EQ(fw::write_blob(c3, out).error, BlobError::kBadQFormat);
  auto c4 = c;
  c4.params.dt_s = 0;
  EXPECT_EQ(fw::write_blob(c4, out).error, BlobError::kBadParams);
  auto c5 = c;
  c5.algorithm = Algorithm::kDdpg;  // ARC tensors in a DDPG blob
  EXPECT_EQ(fw::write_blob(c5, out).error, BlobError::kTensorSizeMismatch);
}

// Format v2 carries the shield's parameters; the ends of their ranges load.
TEST_P(BlobReader, CarriesTheShieldParameters) {
  const auto base = good();
  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(base, info), BlobError::kOk);
  const fw::FlightParams defaults{};
  EXPECT_EQ(info.params.shield_chord_clear_m, defaults.shield_chord_clear_m);
  EXPECT_EQ(info.params.shield_orbit_clear_m, defaults.shield_orbit_clear_m);
  EXPECT_EQ(info.params.shield_lookahead_ticks, defaults.shield_lookahead_ticks);
  EXPECT_EQ(info.params.shield_hold_steps, defaults.shield_hold_steps);
  EXPECT_EQ(std::bit_cast<float>(get_u32(base, kOffShieldChord)), defaults.shield_chord_clear_m);
  EXPECT_EQ(get_u16(base, kOffShieldHold), defaults.shield_hold_steps);
  for (const auto& [chord, orbit, look, hold] :
       {std::tuple{0.0f, kMaxShieldClearM, std::uint16_t{0}, kMaxShieldHoldSteps},
        std::tuple{kMaxShieldClearM, 0.0f, kMaxShieldLookaheadTicks, std::uint16_t{0}},
        std::tuple{7.5f, 2.25f, std::uint16_t{6}, std::uint16_t{3}}}) {
    fw::FlightParams p;
    p.shield_chord_clear_m = chord;
    p.shield_orbit_clear_m = orbit;
    p.shield_lookahead_ticks = look;
    p.shield_hold_steps = hold;
    const auto r = tools::set_shield_params(base, p);
    ASSERT_EQ(r.error, BlobError::kOk);
    ASSERT_EQ(fw::parse_blob(r.blob, info), BlobError::kOk);
    EXPECT_EQ(info.params.shield_chord_clear_m, chord);
    EXPECT_EQ(info.params.shield_orbit_clear_m, orbit);
    EXPECT_EQ(info.params.shield_lookahead_ticks, look);
    EXPECT_EQ(info.params.shield_hold_steps, hold);
    // Only the shield fields and the CRC differ; the weights are the input's.
    for (std::size_t i = 0; i < base.size(); ++i) {
      if ((i >= kOffShieldChord && i < kOffReserved3) || (i >= kOffCrc && i < kOffCrc + 4)) continue;
      ASSERT_EQ(r.blob[i], base[i]) << "byte " << i;
    }
  }
  fw::FlightParams bad;
  bad.shield_lookahead_ticks = kMaxShieldLookaheadTicks + 1;
  EXPECT_EQ(tools::set_shield_params(base, bad).error, BlobError::kBadShieldParams);
  auto broken = base;
  broken[kOffMagic] = 'x';
  EXPECT_EQ(tools::set_shield_params(broken, fw::FlightParams{}).error, BlobError::kBadMagic);
}

// A v1 blob (no shield fields: those bytes reserved, zero) still loads, with the
// documented defaults; set_shield_params makes it a v2 blob with the same weights.
TEST_P(BlobReader, LoadsAVersion1BlobWithTheShieldDefaults) {
  auto v1 = good();
  put_u16(v1, kOffVersion, 1);
  for (std::size_t i = kOffReserved3V1; i < kHeaderSize; ++i) v1[i] = 0;
  put_u32(v1, kOffLayoutHash, layout_hash(GetParam().type, GetParam().algo, 1));
  fix_crc(v1);
  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(v1, info), BlobError::kOk);
  EXPECT_EQ(info.format_version, 1);
  const fw::FlightParams defaults{};
  EXPECT_EQ(info.params.shield_chord_clear_m, defaults.shield_chord_clear_m);
  EXPECT_EQ(info.params.shield_orbit_clear_m, defaults.shield_orbit_clear_m);
  EXPECT_EQ(info.params.shield_lookahead_ticks, defaults.shield_lookahead_ticks);
  EXPECT_EQ(info.params.shield_hold_steps, defaults.shield_hold_steps);
  // Upgraded with the defaults, it is byte for byte the v2 blob it came from.
  const auto up = tools::set_shield_params(v1, defaults);
  ASSERT_EQ(up.error, BlobError::kOk);
  EXPECT_EQ(up.blob, good());
}

}  // namespace
