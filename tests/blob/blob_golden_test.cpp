// The golden blobs under tests/data, read back field by field at the byte
// offsets of docs/BLOB_FORMAT.md. They were written (format v1, before v2) by
//   arcpilot blob new --random --seed 7 --type f32|fixed --out tests/data/golden-arc-<type>.bin
// so a change of the format or of the generator shows up here, and a v1 blob
// must keep loading.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <string>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"

namespace {

using namespace arcpilot;
using namespace arcpilot::fw::blob;
using arcpilot::fw::get_u16, arcpilot::fw::get_u32, arcpilot::fw::get_u64;
using arcpilot::fw::put_u16, arcpilot::fw::put_u32, arcpilot::fw::put_u64;

void check_golden(const std::string& name, fw::NumberType type) {
  const auto b = tools::read_blob_file(std::string(ARCPILOT_TEST_DATA) + "/" + name);
  const auto algo = arch::Algorithm::kArc;
  ASSERT_EQ(b.size(), blob_size(type, algo));
  EXPECT_EQ(std::memcmp(b.data(), "APWB", 4), 0);
  EXPECT_EQ(get_u16(b, 4), 1);
  EXPECT_EQ(get_u16(b, 6), 256);
  EXPECT_EQ(b[8], static_cast<std::uint8_t>(type));
  EXPECT_EQ(b[9], 1);
  EXPECT_EQ(get_u16(b, 10), 0);
  EXPECT_EQ(get_u32(b, 12), b.size());
  EXPECT_EQ(get_u32(b, 20), layout_hash(type, algo, 1));
  const std::uint16_t dims[] = {12, 5, 20, 4, 200, 1, 9, 0};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(get_u16(b, 24 + 2 * i), dims[i]) << i;
  const std::uint16_t shapes[9][2] = {{80, 12},   {80, 20}, {80, 1},  {200, 20}, {200, 1},
                                      {200, 200}, {200, 1}, {1, 200}, {1, 1}};
  for (std::size_t t = 0; t < 9; ++t) {
    EXPECT_EQ(get_u16(b, 40 + 4 * t), shapes[t][0]) << t;
    EXPECT_EQ(get_u16(b, 42 + 4 * t), shapes[t][1]) << t;
  }
  const fw::FlightParams defaults{};
  const float params[] = {defaults.speed_mps,          defaults.dt_s,        defaults.action_max_rad,
                          defaults.d0_norm_m,          defaults.ray_range_m, defaults.lat_acc_limit_mps2,
                          defaults.lat_jerk_limit_mps2};
  for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(std::bit_cast<float>(get_u32(b, 92 + 4 * i)), params[i]) << i;
  EXPECT_EQ(get_u64(b, 120), 7u);
  EXPECT_EQ(get_u32(b, 128), 0u);
  EXPECT_EQ(get_u32(b, 132), 0u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(b.data() + 136)), "random seed=7");
  const auto offsets = tensor_offsets(type, algo);
  for (std::size_t t = 0; t < 9; ++t) {
    EXPECT_EQ(get_u32(b, 168 + 8 * t), offsets[t]) << t;
    EXPECT_EQ(offsets[t] % 16, 0u);
    EXPECT_EQ(get_u32(b, 172 + 8 * t), std::size_t{shapes[t][0]} * shapes[t][1]) << t;
  }
  for (std::size_t i = 240; i < 256; ++i) EXPECT_EQ(b[i], 0) << i;

  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(b, info), fw::BlobError::kOk);
  EXPECT_EQ(info.policy_params, 47241u);
  // Format v1: the shield flies FlightParams' defaults (docs/BLOB_FORMAT.md).
  EXPECT_EQ(info.format_version, 1);
  EXPECT_EQ(info.params.shield_chord_clear_m, defaults.shield_chord_clear_m);
  EXPECT_EQ(info.params.shield_orbit_clear_m, defaults.shield_orbit_clear_m);
  EXPECT_EQ(info.params.shield_lookahead_ticks, defaults.shield_lookahead_ticks);
  EXPECT_EQ(info.params.shield_hold_steps, defaults.shield_hold_steps);
  EXPECT_EQ(info.crc32, get_u32(b, 16));
  // Q formats: zero for f32, in range for fixed (the reader checked the rules).
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(info.q.weight[i], static_cast<std::int8_t>(b[76 + i]));
    if (type == fw::NumberType::kF32) {
      EXPECT_EQ(info.q.weight[i], 0);
    }
  }
  for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(info.q.act[i], static_cast<std::int8_t>(b[85 + i]));
  if (type == fw::NumberType::kFixed) {
    EXPECT_EQ(info.q.act[static_cast<std::size_t>(fw::ActPoint::kInput)], 14);
    EXPECT_EQ(info.q.act[static_cast<std::size_t>(fw::ActPoint::kHidden)], 15);
  }
  // The payload holds the generator's weights.
  const auto t = tools::random_tensors(algo, 7);
  const auto d2 = static_cast<std::size_t>(arch::Tensor::kDense2W);
  if (type == fw::NumberType::kF32) {
    for (std::size_t k = 0; k < t[d2].size(); k += 997) {
      EXPECT_EQ(std::bit_cast<float>(get_u32(b, offsets[d2] + 4 * k)), t[d2][k]) << k;
    }
  }
  // And the current writer (format v2) reproduces the file, upgraded, byte for
  // byte: version 2, v2's layout hash, the shield defaults at 240, the CRC.
  const auto now = tools::make_random_blob(7, type, algo);
  EXPECT_EQ(get_u16(now, 4), 2);
  EXPECT_EQ(get_u32(now, 20), layout_hash(type, algo, 2));
  EXPECT_EQ(std::bit_cast<float>(get_u32(now, 240)), defaults.shield_chord_clear_m);
  EXPECT_EQ(std::bit_cast<float>(get_u32(now, 244)), defaults.shield_orbit_clear_m);
  EXPECT_EQ(get_u16(now, 248), defaults.shield_lookahead_ticks);
  EXPECT_EQ(get_u16(now, 250), defaults.shield_hold_steps);
  for (std::size_t i = 252; i < 256; ++i) EXPECT_EQ(now[i], 0) << i;
  const auto upgraded = tools::set_shield_params(b, defaults);
  ASSERT_EQ(upgraded.error, fw::BlobError::kOk);
  EXPECT_EQ(now, upgraded.blob);
}

TEST(BlobGolden, ArcF32FieldByField) { check_golden("golden-arc-f32.bin", fw::NumberType::kF32); }
TEST(BlobGolden, ArcFixedFieldByField) { check_golden("golden-arc-fixed.bin", fw::NumberType::kFixed); }

}  // namespace
