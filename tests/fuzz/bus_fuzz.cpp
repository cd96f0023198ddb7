// FlightApp behind the real loopback bus, fed an arbitrary sequence of 16-byte
// Linux can_frame records (the Unix-socket bus's wire format; a record with
// can_id 0xFFFFFFFF instead advances the clock by its first four data bytes, in
// microseconds, to reach the watchdog). The oracle, after every record: every
// command finite and inside the airframe limit, every frame the firmware sends
// valid, the state one of the four. At the end a SIL flies good ticks from a
// tick the input picks, and from the cfg::kResyncSyncs-th on every one must be
// answered ACTIVE: no input locks the firmware out.
#include <linux/can.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/can_frame_linux.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "fuzz_check.hpp"

namespace fw = arcpilot::fw;
namespace proto = arcpilot::fw::proto;
namespace hal = arcpilot::hal;
namespace host = arcpilot::hal::host;

namespace {

constexpr std::uint32_t kClockRecord = 0xFFFFFFFFu;
constexpr std::size_t kMaxRecords = 4096;

class FakeClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now; }
  std::uint64_t now = 1'000'000;
};

class QuietLog final : public hal::Log {
 public:
  void write(hal::LogLevel, const char*) override {}
};

const arcpilot::tools::AlignedBlob& flash() {
  static const arcpilot::tools::AlignedBlob b(
      arcpilot::tools::make_random_blob(5, fw::NumberType::kFixed, arcpilot::arch::Algorithm::kArc));
  return b;
}

struct Rig {
  Rig() {
    std::string err;
    fw_bus = host::open_bus("loopback", err);
    FUZZ_CHECK(fw_bus != nullptr);
    sil = fw_bus->open_peer(err);
    FUZZ_CHECK(sil != nullptr);
    fw::FlightAppConfig cfg;
    cfg.poll_timeout_us = 0;
    app = std::make_unique<fw::FlightApp>(*fw_bus, clock, log, ctrl, cfg);
    FUZZ_CHECK(app->init(flash().bytes()) == fw::BlobError::kOk);
  }

  // Polls, checks everything the firmware sent; returns the command for `tick` if one came.
  bool poll_and_check(std::uint32_t want_tick, proto::CommandMsg* got) {
    app->poll();
    const fw::FwState st = ctrl.status().state;
    FUZZ_CHECK(st == fw::FwState::kBoot || st == fw::FwState::kStandby || st == fw::FwState::kActive ||
               st == fw::FwState::kFailsafe);
    bool answered = false;
    hal::CanFrame f;
    while (sil->receive(f, 0) == hal::RxStatus::kFrame) {
      const proto::MessageDef* def = nullptr;
      FUZZ_CHECK(proto::validate(f, def) == proto::DecodeStatus::kOk);  // never an invalid frame out
      proto::CommandMsg cmd;
      if (proto::decode(f, cmd) != proto::DecodeStatus::kOk) continue;
      FUZZ_CHECK(std::isfinite(cmd.a_lat_mps2));
      FUZZ_CHECK(std::fabs(cmd.a_lat_mps2) <= ctrl.params().lat_acc_limit_mps2);
      if (cmd.tick == want_tick) {
        answered = true;
        if (got != nullptr) *got = cmd;
      }
    }
    return answered;
  }

  FakeClock clock;
  QuietLog log;
  fw::Controller ctrl{&clock};
  std::unique_ptr<host::LinuxCanBus> fw_bus, sil;
  std::unique_ptr<fw::FlightApp> app;
};

void send_good_tick(host::LinuxCanBus& bus, std::uint32_t tick) {
  fw::SensorSet s;
  s.psi_rad = 0.5f;
  s.speed_mps = 3.0f;
  s.chi_rad = -0.25f;
  s.d0_m = 220.0f;
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) s.ranges_m[i] = 40.0f - 3.0f * static_cast<float>(i / 3);
  std::array<hal::CanFrame, proto::kSensorFrames> frames;
  (void)proto::encode_sensor_frames(s, tick, frames);
  // The queue is drained every tick, so a send never fails here; if one did,
  // the oracle would see the tick unanswered.
  for (const auto& f : frames) (void)bus.send(f);
  hal::CanFrame sync;
  (void)proto::encode(proto::SyncMsg{tick, 0, 0}, sync);
  (void)bus.send(sync);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::size_t records = size / sizeof(struct can_frame);
  if (records > kMaxRecords) return 0;
  Rig rig;
  std::uint32_t good = 0;
  for (std::size_t i = 0; i < records; ++i) {
    struct can_frame rec;
    std::memcpy(&rec, data + i * sizeof rec, sizeof rec);
    if (rec.can_id == kClockRecord) {
      std::uint32_t us = 0;
      std::memcpy(&us, rec.data, sizeof us);
      rig.clock.now += us;
    } else {
      hal::CanFrame f;
      if (host::from_linux(rec, f) == host::LinuxFrameKind::kData) (void)rig.sil->send(f);  // a refusal is counted
      std::memcpy(&good, rec.data, sizeof good);  // the SIL's tick: any value must do
    }
    (void)rig.poll_and_check(~0u, nullptr);
  }
  for (std::uint32_t k = 0; k < 3 * arcpilot::cfg::kResyncSyncs; ++k) {
    rig.clock.now += 1000;
    send_good_tick(*rig.sil, good + k);
    proto::CommandMsg cmd;
    const bool answered = rig.poll_and_check(good + k, &cmd);
    if (k < arcpilot::cfg::kResyncSyncs) continue;
    FUZZ_CHECK(answered);
    FUZZ_CHECK(cmd.mode == fw::FwState::kActive);
  }
  return 0;
}
