// The codec against the message table: every field at its range edges, clamping,
// rejection, and the byte layout.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arcpilot/fw/can_codec.hpp"
#include "arcpilot/tools/rng.hpp"

namespace proto = arcpilot::fw::proto;
using arcpilot::fw::FwState;
using arcpilot::hal::CanFrame;

namespace {

std::int64_t field_lo(const proto::SignalDef& s) { return s.is_signed ? -(std::int64_t{1} << (8 * s.size - 1)) : 0; }
std::int64_t field_hi(const proto::SignalDef& s) {
  return s.is_signed ? (std::int64_t{1} << (8 * s.size - 1)) - 1 : (std::int64_t{1} << (8 * s.size)) - 1;
}

CanFrame blank(const proto::MessageDef& m) {
  CanFrame f;
  f.id = m.id;
  f.dlc = m.dlc;
  for (const auto& s : proto::signals_of(m)) proto::write_raw(f, s, s.raw_min);
  return f;
}

}  // namespace

TEST(ProtocolCodec, EveryFieldAcceptsItsEdgesAndRejectsBeyond) {
  for (const auto& m : proto::kMessages) {
    for (const auto& s : proto::signals_of(m)) {
      SCOPED_TRACE(std::string(m.name) + "." + s.name);
      for (std::int64_t raw : {s.raw_min, s.raw_max}) {
        CanFrame f = blank(m);
        proto::write_raw(f, s, raw);
        EXPECT_EQ(proto::read_raw(f, s), raw);
        const proto::MessageDef* def = nullptr;
        EXPECT_EQ(proto::validate(f, def), proto::DecodeStatus::kOk);
        EXPECT_EQ(def, &m);
      }
      for (std::int64_t raw : {s.raw_min - 1, s.raw_max + 1}) {
        if (raw < field_lo(s) || raw > field_hi(s)) continue;  // not representable: nothing to reject
        CanFrame f = blank(m);
        proto::write_raw(f, s, raw);
        const proto::MessageDef* def = nullptr;
        EXPECT_EQ(proto::validate(f, def), proto::DecodeStatus::kOutOfRange);
      }
    }
  }
}

TEST(ProtocolCodec, PhysicalEdgesRoundTrip) {
  CanFrame f;
  for (float psi : {-3.1416f, 3.1416f, 0.0f, static_cast<float>(M_PI), -static_cast<float>(M_PI)}) {
    proto::NavMsg in{65535, psi, 100.0f}, out;
    ASSERT_EQ(proto::encode(in, f), proto::EncodeStatus::kOk) << psi;
    ASSERT_EQ(proto::decode(f, out), proto::DecodeStatus::kOk);
    EXPECT_EQ(out.tick16, 65535);
    EXPECT_NEAR(out.psi_rad, psi, 1e-6f);
    EXPECT_EQ(out.speed_mps, 100.0f);
  }
  proto::TargetMsg t{0, -3.1416f, 1600.0f}, t2;
  ASSERT_EQ(proto::encode(t, f), proto::EncodeStatus::kOk);
  ASSERT_EQ(proto::decode(f, t2), proto::DecodeStatus::kOk);
  EXPECT_FLOAT_EQ(t2.chi_rad, -3.1416f);
  EXPECT_EQ(t2.d0_m, 1600.0f);

  for (std::uint8_t g = 0; g < 3; ++g) {
    proto::RangesMsg r{g, 7, {0.0f, 65.0f, 50.0f}}, r2;
    ASSERT_EQ(proto::encode(r, f), proto::EncodeStatus::kOk);
    EXPECT_EQ(f.id, proto::id::kRangesA + g);
    ASSERT_EQ(proto::decode(f, r2), proto::DecodeStatus::kOk);
    EXPECT_EQ(r2.group, g);
    EXPECT_EQ(r2.tick16, 7);
    EXPECT_EQ(r2.d_m, r.d_m);
  }

  proto::SyncMsg s{0xFFFFFFFFu, 0xFFFFFFu, proto::kSyncNewEpisode}, s2;
  ASSERT_EQ(proto::encode(s, f), proto::EncodeStatus::kOk);
  ASSERT_EQ(proto::decode(f, s2), proto::DecodeStatus::kOk);
  EXPECT_EQ(s2.tick, s.tick);
  EXPECT_EQ(s2.sim_time_ms, s.sim_time_ms);
  EXPECT_EQ(s2.flags, s.flags);

  for (float a : {-8.0f, 8.0f, 0.471238898f}) {
    proto::CommandMsg c{123456789u, a, FwState::kFailsafe}, c2;
    ASSERT_EQ(proto::encode(c, f), proto::EncodeStatus::kOk);
    ASSERT_EQ(proto::decode(f, c2), proto::DecodeStatus::kOk);
    EXPECT_EQ(c2.tick, c.tick);
    EXPECT_NEAR(c2.a_lat_mps2, a, 5e-7f);
    EXPECT_EQ(c2.mode, FwState::kFailsafe);
  }

  proto::StatusMsg st{42, FwState::kActive, 255, 0xFFFF}, st2;
  ASSERT_EQ(proto::encode(st, f), proto::EncodeStatus::kOk);
  ASSERT_EQ(proto::decode(f, st2), proto::DecodeStatus::kOk);
  EXPECT_EQ(st2.tick, 42u);
  EXPECT_EQ(st2.state, FwState::kActive);
  EXPECT_EQ(st2.blob_error, 255);
  EXPECT_EQ(st2.faults, 0xFFFF);

  proto::FlightMsg fl{65535, 1, proto::kPilotEscape, 65535, 7}, fl2;
  ASSERT_EQ(proto::encode(fl, f), proto::EncodeStatus::kOk);
  ASSERT_EQ(proto::decode(f, fl2), proto::DecodeStatus::kOk);
  EXPECT_EQ(fl2.tick16, 65535);
  EXPECT_EQ(fl2.mode, 1);
  EXPECT_EQ(fl2.pilot, proto::kPilotEscape);
  EXPECT_EQ(fl2.track_ticks, 65535);
  EXPECT_EQ(fl2.escapes, 7);
  // A pilot beyond the table clamps on the way out and is refused on the way in.
  ASSERT_EQ(proto::encode(proto::FlightMsg{1, 0, proto::kPilotOverride, 0, 0}, f), proto::EncodeStatus::kOk);
  ASSERT_EQ(proto::decode(f, fl2), proto::DecodeStatus::kOk);
  EXPECT_EQ(fl2.pilot, proto::kPilotOverride);
  EXPECT_EQ(proto::encode(proto::FlightMsg{1, 0, 5, 0, 0}, f), proto::EncodeStatus::kClamped);
  f.data[3] = 5;
  EXPECT_EQ(proto::decode(f, fl2), proto::DecodeStatus::kOutOfRange);

  proto::HealthMsg h{65535, 65535, 0xDEADBEEFu}, h2;
  ASSERT_EQ(proto::encode(h, f), proto::EncodeStatus::kOk);
  ASSERT_EQ(proto::decode(f, h2), proto::DecodeStatus::kOk);
  EXPECT_EQ(h2.tick16, 65535);
  EXPECT_EQ(h2.inference_us, 65535);
  EXPECT_EQ(h2.blob_crc, 0xDEADBEEFu);

  proto::DiagMsg d{1, 2, 3, 65535}, d2;
  ASSERT_EQ(proto::encode(d, f), proto::EncodeStatus::kOk);
  ASSERT_EQ(proto::decode(f, d2), proto::DecodeStatus::kOk);
  EXPECT_EQ(d2.frames_rejected, 2);
  EXPECT_EQ(d2.syncs_stale, 3);
  EXPECT_EQ(d2.bus_errors, 65535);
}

TEST(ProtocolCodec, ValuesThatDoNotFitAreClampedAndReported) {
  CanFrame f;
  proto::NavMsg out;
  ASSERT_EQ(proto::encode(proto::NavMsg{1, 4.0f, 3.0f}, f), proto::EncodeStatus::kClamped);
  ASSERT_EQ(proto::decode(f, out), proto::DecodeStatus::kOk);
  EXPECT_FLOAT_EQ(out.psi_rad, 3.1416f);
  ASSERT_EQ(proto::encode(proto::NavMsg{1, 0.0f, -1.0f}, f), proto::EncodeStatus::kClamped);
  ASSERT_EQ(proto::decode(f, out), proto::DecodeStatus::kOk);
  EXPECT_EQ(out.speed_mps, 0.0f);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  ASSERT_EQ(proto::encode(proto::NavMsg{1, nan, 3.0f}, f), proto::EncodeStatus::kNotFinite);
  ASSERT_EQ(proto::decode(f, out), proto::DecodeStatus::kOk);
  EXPECT_EQ(out.psi_rad, 0.0f);
  EXPECT_EQ(out.speed_mps, 3.0f);

  proto::CommandMsg c;
  ASSERT_EQ(proto::encode(proto::CommandMsg{5, inf, FwState::kActive}, f), proto::EncodeStatus::kNotFinite);
  ASSERT_EQ(proto::decode(f, c), proto::DecodeStatus::kOk);
  EXPECT_EQ(c.a_lat_mps2, 8.0f);
  ASSERT_EQ(proto::encode(proto::CommandMsg{5, -inf, FwState::kActive}, f), proto::EncodeStatus::kNotFinite);
  ASSERT_EQ(proto::decode(f, c), proto::DecodeStatus::kOk);
  EXPECT_EQ(c.a_lat_mps2, -8.0f);
  ASSERT_EQ(proto::encode(proto::CommandMsg{5, nan, FwState::kActive}, f), proto::EncodeStatus::kNotFinite);
  ASSERT_EQ(proto::decode(f, c), proto::DecodeStatus::kOk);
  EXPECT_EQ(c.a_lat_mps2, 0.0f);

  // An invalid enum value is clamped on the way out, never sent.
  ASSERT_EQ(proto::encode(proto::CommandMsg{5, 0.0f, static_cast<FwState>(9)}, f), proto::EncodeStatus::kClamped);
  ASSERT_EQ(proto::decode(f, c), proto::DecodeStatus::kOk);
  EXPECT_EQ(c.mode, FwState::kFailsafe);
  ASSERT_EQ(proto::encode(proto::SyncMsg{1, 0x1000000u, 0}, f), proto::EncodeStatus::kClamped);
  ASSERT_EQ(proto::encode(proto::SyncMsg{1, 0, 0x80}, f), proto::EncodeStatus::kClamped);
  ASSERT_EQ(proto::encode(proto::RangesMsg{3, 0, {}}, f), proto::EncodeStatus::kClamped);
  EXPECT_EQ(f.id, proto::id::kRangesC);
}

TEST(ProtocolCodec, DecodeRejectsWrongIdDlcAndMessage) {
  CanFrame f;
  ASSERT_EQ(proto::encode(proto::NavMsg{1, 0.5f, 3.0f}, f), proto::EncodeStatus::kOk);
  proto::NavMsg nav;
  proto::TargetMsg target;
  proto::RangesMsg ranges;
  EXPECT_EQ(proto::decode(f, target), proto::DecodeStatus::kUnknownId);
  EXPECT_EQ(proto::decode(f, ranges), proto::DecodeStatus::kUnknownId);
  for (int dlc : {0, 1, 7, 9, 15, 255}) {
    CanFrame g = f;
    g.dlc = static_cast<std::uint8_t>(dlc);
    EXPECT_EQ(proto::decode(g, nav), proto::DecodeStatus::kWrongDlc) << dlc;
  }
  for (std::uint32_t id : {0x000u, 0x7FFu, 0x10Fu, proto::id::kNav | arcpilot::hal::kCanIdExtendedFlag,
                           proto::id::kNav | arcpilot::hal::kCanIdRemoteFlag}) {
    CanFrame g = f;
    g.id = id;
    EXPECT_EQ(proto::decode(g, nav), proto::DecodeStatus::kUnknownId) << id;
  }
  // Output untouched on rejection.
  nav.psi_rad = 9.0f;
  f.dlc = 3;
  (void)proto::decode(f, nav);
  EXPECT_EQ(nav.psi_rad, 9.0f);
}

TEST(ProtocolCodec, ByteLayoutIsLittleEndianAtTheTableOffsets) {
  CanFrame f;
  ASSERT_EQ(proto::encode(proto::SyncMsg{0x04030201u, 0x070605u, 1}, f), proto::EncodeStatus::kOk);
  EXPECT_EQ(f.id, 0x11Fu);
  EXPECT_EQ(f.dlc, 8);
  const std::uint8_t sync[8] = {1, 2, 3, 4, 5, 6, 7, 1};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], sync[i]) << i;

  // psi = -1e-6 rad is raw -1: 24-bit two's complement.
  ASSERT_EQ(proto::encode(proto::NavMsg{0x0102, -1e-6f, 0.00001f}, f), proto::EncodeStatus::kOk);
  const std::uint8_t nav[8] = {0x02, 0x01, 0xFF, 0xFF, 0xFF, 0x01, 0x00, 0x00};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], nav[i]) << i;

  ASSERT_EQ(proto::encode(proto::CommandMsg{1, -0.000002f, FwState::kActive}, f), proto::EncodeStatus::kOk);
  const std::uint8_t cmd[8] = {1, 0, 0, 0, 0xFE, 0xFF, 0xFF, 2};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], cmd[i]) << i;
}

TEST(ProtocolCodec, RandomValuesRoundTripWithinHalfAnLsb) {
  arcpilot::tools::Rng rng(20240611);
  CanFrame f;
  for (int i = 0; i < 20000; ++i) {
    const auto psi = static_cast<float>(rng.uniform(-M_PI, M_PI));
    const auto speed = static_cast<float>(rng.uniform(0, 100));
    proto::NavMsg out;
    ASSERT_EQ(proto::encode(proto::NavMsg{1, psi, speed}, f), proto::EncodeStatus::kOk);
    ASSERT_EQ(proto::decode(f, out), proto::DecodeStatus::kOk);
    // Half an LSB plus float rounding of the result.
    EXPECT_LE(std::fabs(static_cast<double>(out.psi_rad) - psi), 0.5e-6 + 4e-7);
    EXPECT_LE(std::fabs(static_cast<double>(out.speed_mps) - speed), 0.5e-5 + 8e-6);
    const auto d0 = static_cast<float>(rng.uniform(0, 1600));
    const auto d = static_cast<float>(rng.uniform(0, 65));
    proto::TargetMsg t;
    ASSERT_EQ(proto::encode(proto::TargetMsg{2, psi, d0}, f), proto::EncodeStatus::kOk);
    ASSERT_EQ(proto::decode(f, t), proto::DecodeStatus::kOk);
    EXPECT_LE(std::fabs(static_cast<double>(t.d0_m) - d0), 0.5e-4 + 1.3e-4);
    proto::RangesMsg r;
    ASSERT_EQ(proto::encode(proto::RangesMsg{1, 3, {d, d, d}}, f), proto::EncodeStatus::kOk);
    ASSERT_EQ(proto::decode(f, r), proto::DecodeStatus::kOk);
    EXPECT_LE(std::fabs(static_cast<double>(r.d_m[0]) - d), 0.5e-3 + 4e-6);
  }
}

// Every status reads as its own text in logs; a value outside the enum as "?".
TEST(ProtocolCodec, StatusTextsAreDistinct) {
  using proto::DecodeStatus;
  using proto::EncodeStatus;
  const std::string ok = proto::to_string(EncodeStatus::kOk);
  const std::string clamped = proto::to_string(EncodeStatus::kClamped);
  const std::string non_finite = proto::to_string(EncodeStatus::kNotFinite);
  EXPECT_EQ(ok, "ok");
  EXPECT_NE(clamped, ok);
  EXPECT_NE(non_finite, clamped);
  EXPECT_STREQ(proto::to_string(static_cast<EncodeStatus>(7)), "?");
  EXPECT_STREQ(proto::to_string(DecodeStatus::kOk), "ok");
  EXPECT_STREQ(proto::to_string(DecodeStatus::kUnknownId), "unknown or unexpected CAN ID");
  EXPECT_STREQ(proto::to_string(DecodeStatus::kWrongDlc), "wrong DLC");
  EXPECT_STREQ(proto::to_string(DecodeStatus::kOutOfRange), "field out of range");
  EXPECT_STREQ(proto::to_string(static_cast<DecodeStatus>(7)), "?");
}
