// Bad input on the bus (SPEC §4-§5): malformed,
// foreign, out-of-range, duplicated, mixed, late, backwards and missing frames go
// through a real bus into (a) arcpilot-fw as its own process on a Unix-socket bus
// and (b) the in-process FlightApp on the loopback bus. Each answer is checked
// against the Controller called directly with the data a correct decoder keeps,
// each rejection is counted by hand against the Diag frame, FAILSAFE comes on
// exactly the cfg::kStaleTicks-th stale tick and goes on fresh data. Then (a)
// takes 10^4 raw garbage records and still flies a fresh tick correctly.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "arcpilot/fw/bus_decoder.hpp"
#include "arcpilot/fw/can_codec.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/fw/state_machine.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/can_frame_linux.hpp"
#include "arcpilot/sil/firmware_process.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/rng.hpp"
#include "support/temp_dir.hpp"

namespace arcpilot::sil {
namespace {

namespace fs = std::filesystem;
namespace proto = fw::proto;
namespace host = hal::host;
using Clock = std::chrono::steady_clock;
using Bytes = tools::Bytes;

constexpr std::uint32_t kStatusPeriodUs = 100'000;  // arcpilot-fw's default heartbeat
constexpr auto kAnswerTimeout = std::chrono::seconds(5);

// ---------------------------------------------------------------- frames

const proto::SignalDef& sig(proto::Msg m, std::size_t k) { return proto::kSignals[proto::message(m).first_signal + k]; }

// A copy of `f` with one field's raw value replaced (in or out of its range).
hal::CanFrame with_raw(hal::CanFrame f, proto::Msg m, std::size_t k, std::int64_t raw) {
  proto::write_raw(f, sig(m, k), raw);
  return f;
}

hal::CanFrame with_dlc(hal::CanFrame f, std::uint8_t dlc) {
  f.dlc = dlc;
  return f;
}

hal::CanFrame with_id(hal::CanFrame f, std::uint32_t id) {
  f.id = id;
  return f;
}

// A sensor set whose values move with the tick, so that the policy's answer does.
fw::SensorSet make_set(std::uint32_t tick) {
  fw::SensorSet s;
  s.tick = tick;
  s.psi_rad = -2.5f + 0.37f * static_cast<float>(tick % 13);
  s.speed_mps = 3.0f;
  s.chi_rad = 1.0f - 0.21f * static_cast<float>(tick % 11);
  s.d0_m = 300.0f + 7.0f * static_cast<float>(tick % 17);
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
    s.ranges_m[i] = 5.0f + 3.0f * static_cast<float>(i) + static_cast<float>(tick % 5);
  }
  return s;
}

enum Part : std::size_t { kNav = 0, kTarget = 1, kRangesA = 2, kRangesB = 3, kRangesC = 4 };

// nav, target, ranges A/B/C of a set; `worst` gets the worst encode status.
std::array<hal::CanFrame, 5> frames_of(const fw::SensorSet& s, proto::EncodeStatus* worst = nullptr) {
  std::array<hal::CanFrame, 5> out;
  const std::uint16_t t16 = proto::tick16(s.tick);
  std::array<proto::EncodeStatus, 5> st{};
  st[kNav] = proto::encode(proto::NavMsg{t16, s.psi_rad, s.speed_mps}, out[kNav]);
  st[kTarget] = proto::encode(proto::TargetMsg{t16, s.chi_rad, s.d0_m}, out[kTarget]);
  for (std::size_t g = 0; g < proto::kRangeFrames; ++g) {
    proto::RangesMsg r{
        static_cast<std::uint8_t>(g), t16, {s.ranges_m[3 * g], s.ranges_m[3 * g + 1], s.ranges_m[3 * g + 2]}};
    st[kRangesA + g] = proto::encode(r, out[kRangesA + g]);
  }
  if (worst != nullptr) {
    *worst = proto::EncodeStatus::kOk;
    for (const auto e : st) *worst = e > *worst ? e : *worst;
  }
  return out;
}

hal::CanFrame sync_frame(std::uint32_t tick, std::uint8_t flags = 0) {
  hal::CanFrame f;
  EXPECT_EQ(proto::encode(proto::SyncMsg{tick, (tick * 1000u) & 0xFFFFFFu, flags}, f), proto::EncodeStatus::kOk);
  return f;
}

std::string describe(const proto::CommandMsg& c) {
  std::ostringstream s;
  s << "tick " << c.tick << " a_lat " << c.a_lat_mps2 << " mode " << fw::state_name(c.mode);
  return s.str();
}

// Byte equality on the wire: the command the firmware sent is the one `want` encodes to.
void expect_command(const proto::CommandMsg& got, const fw::Command& want, const std::string& what) {
  hal::CanFrame a;
  hal::CanFrame b;
  (void)proto::encode(got, a);
  (void)proto::encode(proto::CommandMsg{want.tick, want.a_lat_mps2, want.mode}, b);
  EXPECT_EQ(std::memcmp(a.data, b.data, sizeof a.data), 0)
      << what << ": got " << describe(got) << ", want "
      << describe(proto::CommandMsg{want.tick, want.a_lat_mps2, want.mode});
}

// ---------------------------------------------------------------- oracles

// The Controller called directly with the set a correct decoder keeps (rounded
// through the codec, as the bus rounds it): what the firmware must answer.
class Reference {
 public:
  explicit Reference(const Bytes& blob) : ctrl_(std::make_unique<fw::Controller>()) {
    EXPECT_EQ(ctrl_->init(blob), fw::BlobError::kOk);
  }
  fw::Command fresh(const fw::SensorSet& s, bool new_episode = false) {
    if (new_episode) ctrl_->reset_episode();
    return ctrl_->step(through_codec(s));
  }
  fw::Command stale(std::uint32_t tick) { return ctrl_->step_stale(tick); }
  // What `fresh(s)` would answer, without advancing this reference.
  fw::Command fresh_if(const fw::SensorSet& s) const {
    auto alt = std::make_unique<fw::Controller>(*ctrl_);
    return alt->step(through_codec(s));
  }
  std::uint16_t faults() const { return ctrl_->status().faults; }
  const fw::FlightParams& params() const { return ctrl_->params(); }

 private:
  std::unique_ptr<fw::Controller> ctrl_;
};

struct Predicted {
  fw::Command cmd;
  fw::FwState state;
  std::uint16_t faults;
  bool fresh;
};

// FlightApp's frame handling (flight_app.cpp: handle, on_sync) replayed on an
// in-process decoder and controller, fed every record the firmware's transport
// delivers. It predicts each command, status and Diag counter of the process.
class Mirror {
 public:
  Mirror(const Bytes& blob, hal::CanFilter filter) : filter_(filter), ctrl_(std::make_unique<fw::Controller>()) {
    EXPECT_EQ(ctrl_->init(blob), fw::BlobError::kOk);
  }

  // A record as it reaches the firmware's bus (from_linux, then its acceptance filter).
  void take_record(const struct can_frame& rec) {
    hal::CanFrame f;
    if (host::from_linux(rec, f) == host::LinuxFrameKind::kError) {
      ++bus_errors_;
      return;
    }
    if (!filter_.accepts(f)) return;
    const std::uint32_t before = suspicious();
    const fw::FeedResult r = dec_.feed(f);
    if (suspicious() != before) bus_fault_pending_ = true;
    if (r != fw::FeedResult::kFresh && r != fw::FeedResult::kStale) return;
    const bool fresh = r == fw::FeedResult::kFresh;
    if ((dec_.sync().flags & proto::kSyncNewEpisode) != 0) ctrl_->reset_episode();
    if (bus_fault_pending_) ctrl_->note_faults(fw::kFaultBusDecode);
    bus_fault_pending_ = false;
    const fw::Command c = fresh ? ctrl_->step(dec_.sensor_set()) : ctrl_->step_stale(dec_.sync().tick);
    answers_.push_back({c, ctrl_->status().state, ctrl_->status().faults, fresh});
  }
  void take(const hal::CanFrame& f) {
    struct can_frame rec;
    if (host::to_linux(f, rec)) take_record(rec);
  }

  const std::vector<Predicted>& answers() const { return answers_; }
  const fw::DecoderCounters& counters() const { return dec_.counters(); }
  std::uint32_t bus_errors() const { return bus_errors_; }
  // The lowest tick a new SYNC can have and still be accepted.
  std::uint32_t next_tick() const { return dec_.have_sync() ? dec_.sync().tick + 1 : 0; }

 private:
  std::uint32_t suspicious() const { return dec_.counters().rejected() - dec_.counters().foreign; }

  hal::CanFilter filter_;
  fw::BusDecoder dec_;
  std::unique_ptr<fw::Controller> ctrl_;
  std::vector<Predicted> answers_;
  std::uint32_t bus_errors_ = 0;
  bool bus_fault_pending_ = false;
};

// ---------------------------------------------------------------- the firmware, seen from the SIL

struct Answer {
  bool ok = false;                          // the command for the tick came, and the status after it
  std::vector<proto::CommandMsg> commands;  // every command on the way; the last answers the tick
  proto::StatusMsg status{};                // sent right after that command
};

class FirmwareUnderTest {
 public:
  virtual ~FirmwareUnderTest() = default;
  virtual void send(const hal::CanFrame& f) = 0;
  // Frames the firmware sent up to its command for `tick` and the status after it.
  virtual Answer answer(std::uint32_t tick) = 0;
  // The first Diag after everything sent so far was handled (call after answer()).
  virtual std::optional<proto::DiagMsg> diag(std::uint16_t tick16) = 0;
  virtual std::optional<proto::StatusMsg> first_status() = 0;
  // Whether an acceptance filter stands between the bus and the decoder (arcpilot-fw
  // sets proto::kIdBase/kIdMask in FlightApp::init): extended, remote and foreign-range
  // frames then never reach the decoder.
  virtual bool filtered() const = 0;
  virtual std::string log_text() = 0;
  // Raw 16-byte records, each as far as the transport carries it.
  virtual void send_records(std::span<const struct can_frame> recs) = 0;
  // Raw records sent but not yet accounted for on the SIL's side.
  virtual std::size_t echoes_pending() const { return 0; }
  // Whether error-flagged records reach the firmware's transport (and its bus_errors).
  virtual bool carries_error_frames() const = 0;
  // Everything the firmware's decoder was given, replayed (see Mirror).
  virtual const Mirror& mirror() const = 0;
  void send_all(std::span<const hal::CanFrame> frames) {
    for (const auto& f : frames) send(f);
  }
};

// Scans the firmware's output stream for one tick's answer.
struct AnswerScan {
  std::uint32_t tick;
  Answer a;
  bool have_cmd = false;
  bool on(const hal::CanFrame& f) {  // true when complete
    if (f.id == proto::id::kCommand) {
      proto::CommandMsg c;
      EXPECT_EQ(proto::decode(f, c), proto::DecodeStatus::kOk);
      a.commands.push_back(c);
      have_cmd = have_cmd || c.tick == tick;
    } else if (have_cmd && f.id == proto::id::kStatus) {
      EXPECT_EQ(proto::decode(f, a.status), proto::DecodeStatus::kOk);
      a.ok = true;
    }
    return a.ok;
  }
};

struct TempDir : arcpilot::test::TempDir {
  TempDir() : arcpilot::test::TempDir("arcpilot-faults") {}
};

// (a) arcpilot-fw as a child process; this test is the unix bus hub (it opens the
// path first), plus a raw client socket for records the HAL would refuse to send.
class ProcessFirmware final : public FirmwareUnderTest {
 public:
  ProcessFirmware(const Bytes& blob, const fs::path& dir)
      : dir_(dir), blob_(blob), mirror_(blob, hal::CanFilter{proto::kIdBase, proto::kIdMask}) {}
  ~ProcessFirmware() override {
    if (raw_fd_ >= 0) ::close(raw_fd_);
  }

  // False with the bus's reason; a firmware that cannot start throws tools::Error.
  bool start(std::string& error) {
    const std::string spec = "unix:" + (dir_ / "bus.sock").string();
    bus_ = host::open_bus(spec, error);
    if (!bus_) return false;
    // The script's answers come from an unshielded Controller: what is tested
    // here is the bus path, the same with the shield (FwProcess, CliFlags).
    fw_.start(ARCPILOT_FW_BINARY, spec, blob_, dir_ / "fw.log", {"--shield", "off"});
    return true;
  }
  bool open_raw(std::string& error) {
    raw_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    const std::string p = (dir_ / "bus.sock").string();
    std::memcpy(addr.sun_path, p.c_str(), p.size() + 1);
    if (raw_fd_ < 0 || ::connect(raw_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      error = std::string("raw client: ") + std::strerror(errno);
      return false;
    }
    return true;
  }

  void send(const hal::CanFrame& f) override {
    ASSERT_TRUE(bus_->send(f)) << "id 0x" << std::hex << f.id;
    mirror_.take(f);
  }
  // Records written as they are, through the hub, to the firmware.
  void send_records(std::span<const struct can_frame> recs) override {
    drain_raw();
    const auto* p = reinterpret_cast<const std::uint8_t*>(recs.data());
    std::size_t left = recs.size_bytes();
    while (left > 0) {
      const ssize_t n = ::send(raw_fd_, p, left, MSG_NOSIGNAL);
      ASSERT_GT(n, 0) << std::strerror(errno);
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    for (const auto& r : recs) {
      mirror_.take_record(r);
      hal::CanFrame f;
      if (host::from_linux(r, f) == host::LinuxFrameKind::kData) echoes_.push_back(f);
    }
  }
  // Raw records the hub has not handed to this test's own participant yet.
  std::size_t echoes_pending() const override { return echoes_.size(); }
  bool carries_error_frames() const override { return true; }

  Answer answer(std::uint32_t tick) override {
    AnswerScan scan{tick, {}};
    const auto deadline = Clock::now() + kAnswerTimeout;
    hal::CanFrame f;
    while (next(f, deadline)) {
      if (scan.on(f)) break;
    }
    return scan.a;
  }
  std::optional<proto::DiagMsg> diag(std::uint16_t tick16) override {
    const auto deadline = Clock::now() + kAnswerTimeout;
    hal::CanFrame f;
    while (next(f, deadline)) {
      proto::DiagMsg d;
      if (f.id == proto::id::kDiag && proto::decode(f, d) == proto::DecodeStatus::kOk && d.tick16 == tick16) return d;
    }
    return std::nullopt;
  }
  std::optional<proto::StatusMsg> first_status() override {
    const auto deadline = Clock::now() + kAnswerTimeout;
    hal::CanFrame f;
    while (next(f, deadline)) {
      proto::StatusMsg st;
      if (f.id == proto::id::kStatus && proto::decode(f, st) == proto::DecodeStatus::kOk) return st;
    }
    return std::nullopt;
  }
  bool filtered() const override { return true; }
  std::string log_text() override {
    std::ifstream in(dir_ / "fw.log");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::optional<std::string> ended() { return fw_.ended(); }
  int stop() { return fw_.stop(); }
  const Mirror& mirror() const override { return mirror_; }
  hal::CanCounters hub_counters() const { return bus_->counters(); }

 private:
  bool next(hal::CanFrame& f, Clock::time_point deadline) {
    while (Clock::now() < deadline) {
      if (bus_->receive(f, 20'000) == hal::RxStatus::kFrame) {
        if (!is_echo(f)) return true;
        continue;
      }
      if (const auto e = fw_.ended()) {
        ADD_FAILURE() << "arcpilot-fw " << *e << "\n" << log_text();
        return false;
      }
    }
    return false;
  }
  // The hub also keeps a copy of each raw record for its own participant (this
  // test): those are not the firmware's frames, even where their IDs are.
  bool is_echo(const hal::CanFrame& f) {
    for (auto it = echoes_.begin(); it != echoes_.end(); ++it) {
      if (it->id == f.id && it->dlc == f.dlc && std::memcmp(it->data, f.data, sizeof f.data) == 0) {
        echoes_.erase(it);
        return true;
      }
    }
    return false;
  }
  // The hub relays all traffic to the raw client too; read it so none is dropped.
  void drain_raw() {
    std::uint8_t buf[4096];
    while (::recv(raw_fd_, buf, sizeof buf, MSG_DONTWAIT) > 0) {
    }
  }

  fs::path dir_;
  Bytes blob_;
  Mirror mirror_;
  std::unique_ptr<host::LinuxCanBus> bus_;
  FirmwareProcess fw_;
  int raw_fd_ = -1;
  std::vector<hal::CanFrame> echoes_;
};

class HandClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override { return now; }
  std::uint64_t now = 1'000'000;
};

class TextLog final : public hal::Log {
 public:
  void write(hal::LogLevel, const char* line) override {
    text += line;
    text += '\n';
  }
  std::string text;
};

// (b) the FlightApp in this process on the loopback bus, without an acceptance
// filter, so that its decoder sees every frame the test sends.
class InProcessFlightApp final : public FirmwareUnderTest {
 public:
  explicit InProcessFlightApp(const Bytes& blob)
      : blob_(blob), ctrl_(std::make_unique<fw::Controller>(&clock_)), mirror_(blob_, hal::CanFilter{}) {
    std::string error;
    fw_bus_ = host::open_bus("loopback", error);
    sil_ = fw_bus_->open_peer(error);
    fw::FlightAppConfig cfg;
    cfg.status_period_us = kStatusPeriodUs;
    app_ = std::make_unique<fw::FlightApp>(*fw_bus_, clock_, log_, *ctrl_, cfg);
    init_error_ = app_->init(blob_);
    // init() set the protocol's filter; opened again, the decoder sees every frame.
    EXPECT_TRUE(fw_bus_->set_filter(0, 0));
  }

  void send(const hal::CanFrame& f) override {
    ASSERT_TRUE(sil_->send(f));
    mirror_.take(f);
  }
  // The loopback carries CanFrames: error records do not exist there, and a DLC
  // above 8 is refused by send() (counted as dropped on the sender, not delivered).
  void send_records(std::span<const struct can_frame> recs) override {
    for (const auto& r : recs) {
      hal::CanFrame f;
      if (host::from_linux(r, f) != host::LinuxFrameKind::kData) continue;
      if (f.dlc > hal::kCanMaxDlc) {
        EXPECT_FALSE(sil_->send(f));
        continue;
      }
      send(f);
    }
  }
  bool carries_error_frames() const override { return false; }
  const Mirror& mirror() const override { return mirror_; }
  Answer answer(std::uint32_t tick) override {
    AnswerScan scan{tick, {}};
    for (int i = 0; i < 100; ++i) {  // each poll handles at most 32 frames
      app_->poll();
      hal::CanFrame f;
      while (sil_->receive(f, 0) == hal::RxStatus::kFrame) {
        if (scan.on(f)) return scan.a;
      }
    }
    return scan.a;
  }
  std::optional<proto::DiagMsg> diag(std::uint16_t tick16) override {
    clock_.now += kStatusPeriodUs;
    app_->poll();
    hal::CanFrame f;
    while (sil_->receive(f, 0) == hal::RxStatus::kFrame) {
      proto::DiagMsg d;
      if (f.id == proto::id::kDiag && proto::decode(f, d) == proto::DecodeStatus::kOk && d.tick16 == tick16) return d;
    }
    return std::nullopt;
  }
  std::optional<proto::StatusMsg> first_status() override {
    hal::CanFrame f;
    while (sil_->receive(f, 0) == hal::RxStatus::kFrame) {
      proto::StatusMsg st;
      if (f.id == proto::id::kStatus && proto::decode(f, st) == proto::DecodeStatus::kOk) return st;
    }
    return std::nullopt;
  }
  bool filtered() const override { return false; }
  std::string log_text() override { return log_.text; }

  fw::BlobError init_error() const { return init_error_; }
  const fw::FlightApp& app() const { return *app_; }

 private:
  Bytes blob_;  // the controller reads the weights in place
  HandClock clock_;
  TextLog log_;
  std::unique_ptr<fw::Controller> ctrl_;
  Mirror mirror_;
  std::unique_ptr<host::LinuxCanBus> fw_bus_, sil_;
  std::unique_ptr<fw::FlightApp> app_;
  fw::BlobError init_error_ = fw::BlobError::kOk;
};

// ---------------------------------------------------------------- the scripted faults

struct Tally {
  std::uint32_t rejected = 0;  // frames the decoder must reject (DecoderCounters::rejected)
  std::uint32_t stale = 0;     // SYNCs without a fresh set of their own tick
};

// One answered SYNC: exactly one command (a rejected SYNC is never answered), the
// expected bytes, and a status for the same tick and state whose faults are the
// reference's plus the report-only bus-decode bit when a frame was rejected.
void check(const Answer& a, const fw::Command& want, std::uint16_t ref_faults, bool bus_fault,
           const std::string& what) {
  ASSERT_TRUE(a.ok) << what << ": no command for tick " << want.tick;
  ASSERT_EQ(a.commands.size(), 1u) << what << ": first command " << describe(a.commands.front());
  const proto::CommandMsg& c = a.commands.back();
  EXPECT_EQ(c.tick, want.tick) << what;
  EXPECT_EQ(c.mode, want.mode) << what;
  expect_command(c, want, what);
  EXPECT_EQ(a.status.tick, want.tick) << what;
  EXPECT_EQ(a.status.state, want.mode) << what;
  EXPECT_EQ(a.status.blob_error, 0) << what;
  const std::uint16_t bus_bit = bus_fault ? std::uint16_t{fw::kFaultBusDecode} : std::uint16_t{0};
  EXPECT_EQ(a.status.faults, static_cast<std::uint16_t>(ref_faults | bus_bit)) << what;
}

void check_diag(FirmwareUnderTest& fw, std::uint32_t tick, const Tally& x, const std::string& what) {
  const auto d = fw.diag(proto::tick16(tick));
  ASSERT_TRUE(d.has_value()) << what << ": no Diag for tick " << tick;
  EXPECT_EQ(d->frames_rejected, static_cast<std::uint16_t>(x.rejected)) << what;
  EXPECT_EQ(d->syncs_stale, static_cast<std::uint16_t>(x.stale)) << what;
  EXPECT_EQ(d->bus_errors, 0) << what;
}

// Drives the whole script from tick `t0`; leaves the firmware ACTIVE after a fresh tick.
void run_script(FirmwareUnderTest& fw, const Bytes& blob, std::uint32_t t0, Tally& x) {
  Reference ref(blob);
  const auto st0 = fw.first_status();
  ASSERT_TRUE(st0.has_value()) << "no status after init";
  EXPECT_EQ(st0->state, fw::FwState::kStandby);
  EXPECT_EQ(st0->blob_error, 0);
  EXPECT_EQ(st0->faults, 0);
  // Counted only where no acceptance filter keeps the frame from the decoder.
  const std::uint32_t hidden = fw.filtered() ? 0u : 1u;

  // A normal fresh tick, first of an episode: STANDBY -> ACTIVE.
  std::uint32_t t = t0;
  fw.send_all(frames_of(make_set(t)));
  fw.send(sync_frame(t, proto::kSyncNewEpisode));
  {
    const fw::Command want = ref.fresh(make_set(t), true);
    EXPECT_EQ(want.mode, fw::FwState::kActive);
    check(fw.answer(t), want, ref.faults(), false, "first fresh tick");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    check_diag(fw, t, x, "first fresh tick");
  }

  // Malformed and foreign frames ahead of tick t+1's good ones: each is counted
  // and dropped, and the good frames after them still make a fresh set.
  ++t;
  {
    const auto good = frames_of(make_set(t));
    const hal::CanFrame sync = sync_frame(t);
    hal::CanFrame cmd_frame;
    (void)proto::encode(proto::CommandMsg{t, 0.1f, fw::FwState::kActive}, cmd_frame);
    hal::CanFrame status_frame;
    (void)proto::encode(proto::StatusMsg{t, fw::FwState::kFailsafe, 0, 0}, status_frame);
    const std::vector<std::pair<hal::CanFrame, std::uint32_t>> bad{
        {with_dlc(good[kNav], 7), 1},          // wrong DLC
        {with_dlc(good[kTarget], 0), 1},       // wrong DLC, no data
        {with_dlc(sync, 4), 1},                // a short SYNC must not run a step
        {with_id(good[kNav], 0x1AB), 1},       // unknown ID inside the filter window
        {with_id(good[kNav], 0x7AB), hidden},  // unknown ID outside it
        {with_id(good[kNav], proto::id::kNav | hal::kCanIdExtendedFlag), hidden},  // extended frame, same number
        {with_id(good[kNav], proto::id::kNav | hal::kCanIdRemoteFlag), hidden},    // remote frame
        {cmd_frame, 1},                                                            // another node's command: foreign
        {status_frame, 1},                                                         // another node's status: foreign
        {with_raw(good[kRangesA], proto::Msg::kRangesA, 1, 0xFFFF), 1},            // a range of 0xFFFF
        {with_raw(good[kRangesC], proto::Msg::kRangesC, 3, 65001), 1},             // 65.001 m, one above the range
        {with_raw(good[kNav], proto::Msg::kNav, 1, 3141601), 1},                   // psi beyond +pi
        {with_raw(good[kTarget], proto::Msg::kTarget, 1, -3141601), 1},            // chi beyond -pi
        {with_raw(good[kTarget], proto::Msg::kTarget, 2, 16000001), 1},            // d0 above 1600 m
        {with_raw(good[kNav], proto::Msg::kNav, 2, 0xFFFFFF), 1},                  // speed 167 m/s
        {with_raw(sync, proto::Msg::kSync, 2, 0x02), 1},                           // undefined SYNC flag
        {with_raw(sync, proto::Msg::kSync, 2, 0x81), 1},  // undefined SYNC flag with new-episode
    };
    for (const auto& [f, counted] : bad) {
      fw.send(f);
      x.rejected += counted;
    }
    fw.send_all(good);
    fw.send(sync);
    const fw::Command want = ref.fresh(make_set(t));
    check(fw.answer(t), want, ref.faults(), true, "fresh set after malformed frames");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    check_diag(fw, t, x, "malformed frames");
  }

  // Every field at the end of its valid range is accepted and flown (no value the
  // wire can carry decodes to NaN or makes the controller fault): +pi, -pi, 100 m/s,
  // 1600 m, ranges 0 and 65 m.
  ++t;
  {
    fw::SensorSet s = make_set(t);
    s.psi_rad = 3.1416f;
    s.chi_rad = -3.1416f;
    s.speed_mps = 100.0f;
    s.d0_m = 1600.0f;
    for (std::size_t i = 0; i < s.ranges_m.size(); ++i) s.ranges_m[i] = i % 2 == 0 ? 0.0f : 65.0f;
    proto::EncodeStatus worst{};
    auto frames = frames_of(s, &worst);
    EXPECT_EQ(worst, proto::EncodeStatus::kOk) << "extremes must be valid on the wire";
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const proto::MessageDef* def = nullptr;
      EXPECT_EQ(proto::validate(frames[k], def), proto::DecodeStatus::kOk) << k;
    }
    EXPECT_EQ(proto::read_raw(frames[kNav], sig(proto::Msg::kNav, 1)), sig(proto::Msg::kNav, 1).raw_max);
    EXPECT_EQ(proto::read_raw(frames[kTarget], sig(proto::Msg::kTarget, 1)), sig(proto::Msg::kTarget, 1).raw_min);
    EXPECT_EQ(proto::read_raw(frames[kNav], sig(proto::Msg::kNav, 2)), sig(proto::Msg::kNav, 2).raw_max);
    EXPECT_EQ(proto::read_raw(frames[kTarget], sig(proto::Msg::kTarget, 2)), sig(proto::Msg::kTarget, 2).raw_max);
    for (const auto& m : proto::kMessages) {  // the decode is raw / den: finite at both ends of every field
      if (m.sender != proto::Node::kSil) continue;
      for (const auto& sd : proto::signals_of(m)) {
        EXPECT_TRUE(std::isfinite(proto::to_physical(sd, sd.raw_min)) &&
                    std::isfinite(proto::to_physical(sd, sd.raw_max)))
            << m.name << "." << sd.name;
      }
    }
    fw.send_all(frames);
    fw.send(sync_frame(t));
    const fw::Command want = ref.fresh(s);
    EXPECT_EQ(want.mode, fw::FwState::kActive);
    EXPECT_TRUE(std::isfinite(want.a_lat_mps2));
    EXPECT_LE(std::fabs(want.a_lat_mps2), ref.params().lat_acc_limit_mps2);
    check(fw.answer(t), want, ref.faults(), false, "extreme valid values");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
  }

  // A NaN or infinity on the SIL side never crosses the bus: the encoder says so and
  // sends 0 (psi) or the range end (d0 = +inf -> 1600 m), which the firmware flies.
  ++t;
  {
    fw::SensorSet s = make_set(t);
    s.psi_rad = std::numeric_limits<float>::quiet_NaN();
    s.d0_m = std::numeric_limits<float>::infinity();
    proto::EncodeStatus worst{};
    const auto frames = frames_of(s, &worst);
    EXPECT_EQ(worst, proto::EncodeStatus::kNotFinite);
    fw.send_all(frames);
    fw.send(sync_frame(t));
    fw::SensorSet as_sent = s;
    as_sent.psi_rad = 0.0f;
    as_sent.d0_m = 1600.0f;
    const fw::Command want = ref.fresh(as_sent);
    check(fw.answer(t), want, ref.faults(), false, "NaN and inf replaced by the encoder");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
  }

  // Duplicates: a second nav (different values), target (identical) and ranges B
  // (different) for the same tick, and the SYNC twice. The first copies are flown;
  // the repeated SYNC is not answered (the next tick's answer has one command).
  ++t;
  {
    const fw::SensorSet s = make_set(t);
    fw::SensorSet other = s;
    other.psi_rad = -s.psi_rad + 0.5f;
    other.speed_mps = 7.0f;
    for (auto& r : other.ranges_m) r += 11.0f;
    const auto f = frames_of(s);
    const auto g = frames_of(other);
    const fw::Command with_second = ref.fresh_if(other);
    fw.send_all(
        std::array{f[kNav], g[kNav], f[kTarget], f[kTarget], f[kRangesA], f[kRangesB], g[kRangesB], f[kRangesC]});
    fw.send(sync_frame(t));
    fw.send(sync_frame(t));
    x.rejected += 4;
    const fw::Command want = ref.fresh(s);
    EXPECT_NE(want.a_lat_mps2, with_second.a_lat_mps2) << "the duplicate's values must change the answer";
    check(fw.answer(t), want, ref.faults(), true, "duplicates keep the first copy");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
  }

  // A set mixed from two ticks is never flown. First with two frames of the tick
  // already synced (late): SYNC t is stale, the last command is held.
  ++t;
  {
    const auto now = frames_of(make_set(t));
    const auto old = frames_of(make_set(t - 1));
    fw.send_all(std::array{now[kNav], now[kTarget], now[kRangesA], old[kRangesB], old[kRangesC]});
    fw.send(sync_frame(t));
    x.rejected += 2;
    ++x.stale;
    const fw::Command want = ref.stale(t);
    const Answer a = fw.answer(t);
    check(a, want, ref.faults(), true, "set with two late frames");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    EXPECT_EQ(a.commands.back().mode, fw::FwState::kActive) << "1st stale tick holds";
    EXPECT_EQ(a.status.faults & fw::kFaultStale, 0);
  }
  // Then with the ranges of the next tick: the partial set of t is dropped, SYNC t
  // is stale (2nd in a row, still holding), and the next tick's frames are kept for
  // it: its nav and target complete a fresh set.
  ++t;
  {
    const auto now = frames_of(make_set(t));
    const auto ahead = frames_of(make_set(t + 1));
    fw.send_all(std::array{now[kNav], now[kTarget], ahead[kRangesA], ahead[kRangesB], ahead[kRangesC]});
    fw.send(sync_frame(t));
    ++x.stale;
    const fw::Command want = ref.stale(t);
    const Answer a = fw.answer(t);
    check(a, want, ref.faults(), false, "set mixed with the next tick's ranges");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    EXPECT_EQ(a.commands.back().mode, fw::FwState::kActive) << "2nd stale tick holds";
    EXPECT_EQ(a.status.faults & fw::kFaultStale, 0);

    ++t;
    fw.send_all(std::array{ahead[kNav], ahead[kTarget]});
    fw.send(sync_frame(t));
    const fw::Command fresh = ref.fresh(make_set(t));
    check(fw.answer(t), fresh, ref.faults(), false, "set completed across a SYNC");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    check_diag(fw, t, x, "duplicates and mixed sets");
  }

  // Going backwards: a whole older tick (five late frames and a SYNC below the last)
  // and the last SYNC again; none is answered. Then a tick whose frames come in
  // reverse order is fresh, and a SYNC ahead of its own frames is stale and
  // makes them late.
  proto::CommandMsg last_fresh{};
  {
    const std::uint32_t last = t;
    fw.send_all(frames_of(make_set(last - 2)));
    fw.send(sync_frame(last - 2));
    fw.send(sync_frame(last));
    x.rejected += 7;
    ++t;
    const auto f = frames_of(make_set(t));
    fw.send_all(std::array{f[kRangesC], f[kRangesB], f[kRangesA], f[kTarget], f[kNav]});
    fw.send(sync_frame(t));
    const fw::Command want = ref.fresh(make_set(t));
    check(fw.answer(t), want, ref.faults(), true, "after a backwards tick, frames in reverse order");
    ASSERT_FALSE(testing::Test::HasFatalFailure());

    ++t;
    fw.send(sync_frame(t));
    ++x.stale;
    const fw::Command held = ref.stale(t);
    const Answer a = fw.answer(t);
    check(a, held, ref.faults(), false, "SYNC before its frames");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    fw.send_all(frames_of(make_set(t)));
    x.rejected += 5;
    ++t;
    fw.send_all(frames_of(make_set(t)));
    fw.send(sync_frame(t));
    const fw::Command fresh = ref.fresh(make_set(t));
    const Answer fa = fw.answer(t);
    check(fa, fresh, ref.faults(), true, "fresh tick after late frames");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    last_fresh = fa.commands.back();
    check_diag(fw, t, x, "backwards and out of order");
  }

  // SYNC without sensor frames: hold, hold, FAILSAFE with the loiter command and
  // the stale fault on exactly the cfg::kStaleTicks-th, and FAILSAFE after that.
  static_assert(cfg::kStaleTicks == 3, "the script counts three stale ticks");
  std::uint32_t failsafe_tick = 0;
  {
    const fw::FlightParams& p = ref.params();
    const double full = 2.0 * static_cast<double>(p.speed_mps) * std::tan(static_cast<double>(p.action_max_rad) / 2.0) /
                        static_cast<double>(p.dt_s);
    for (std::uint32_t k = 1; k <= cfg::kStaleTicks + 1; ++k) {
      ++t;
      fw.send(sync_frame(t));
      ++x.stale;
      const fw::Command want = ref.stale(t);
      const Answer a = fw.answer(t);
      check(a, want, ref.faults(), false, "stale tick " + std::to_string(k));
      ASSERT_FALSE(testing::Test::HasFatalFailure());
      const proto::CommandMsg& c = a.commands.back();
      if (k < cfg::kStaleTicks) {
        EXPECT_EQ(c.mode, fw::FwState::kActive) << k;
        EXPECT_EQ(a.status.faults & fw::kFaultStale, 0) << k;
        EXPECT_EQ(c.a_lat_mps2, last_fresh.a_lat_mps2) << "stale tick " << k << " holds the last fresh command";
      } else {
        EXPECT_EQ(c.mode, fw::FwState::kFailsafe) << k;
        EXPECT_EQ(a.status.state, fw::FwState::kFailsafe) << k;
        EXPECT_NE(a.status.faults & fw::kFaultStale, 0) << k;
        // The loiter: full left turn, a_n = +1, within the airframe and jerk limits.
        ASSERT_LE(full, static_cast<double>(p.lat_acc_limit_mps2));
        EXPECT_NEAR(static_cast<double>(c.a_lat_mps2), full, 2e-6) << k;
        ASSERT_LE(std::fabs(full - static_cast<double>(last_fresh.a_lat_mps2)),
                  static_cast<double>(p.lat_jerk_limit_mps2));
        if (k == cfg::kStaleTicks) failsafe_tick = t;
      }
    }
    check_diag(fw, t, x, "stale ticks");
  }

  // Fresh complete sets return: ACTIVE again, the history restarted.
  for (int k = 0; k < 2; ++k) {
    ++t;
    fw.send_all(frames_of(make_set(t)));
    fw.send(sync_frame(t));
    const fw::Command want = ref.fresh(make_set(t));
    EXPECT_EQ(want.mode, fw::FwState::kActive);
    const Answer a = fw.answer(t);
    check(a, want, ref.faults(), false, "recovery " + std::to_string(k));
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    EXPECT_EQ(a.status.faults & fw::kFaultStale, 0);
  }
  check_diag(fw, t, x, "recovered");
  EXPECT_EQ(x.rejected, 32u + 3u * hidden);
  EXPECT_EQ(x.stale, 7u);
  const std::string log = fw.log_text();
  const std::string failsafe_line =
      "state ACTIVE -> FAILSAFE at tick " + std::to_string(failsafe_tick) + ", faults 0x00000004";
  EXPECT_NE(log.find(failsafe_line), std::string::npos) << log;
}

// ---------------------------------------------------------------- garbage

// A random 16-byte record: a quarter anything at all (extended, remote and error
// frames, lengths up to 255), a quarter a protocol ID with any length, a quarter a
// valid SIL frame with random fields and often one byte overwritten, a quarter a
// DLC-8 frame in the acceptance window with random data.
struct can_frame garbage_record(tools::Rng& rng) {
  struct can_frame r;
  auto* bytes = reinterpret_cast<std::uint8_t*>(&r);
  for (std::size_t i = 0; i < sizeof r; ++i) bytes[i] = static_cast<std::uint8_t>(rng.next_u64());
  switch (rng.uniform_int(0, 3)) {
    case 0: break;
    case 1:
      r.can_id = proto::kMessages[static_cast<std::size_t>(
                                      rng.uniform_int(0, static_cast<std::int64_t>(proto::kMessageCount) - 1))]
                     .id;
      r.len = static_cast<std::uint8_t>(rng.uniform_int(0, 15));
      break;
    case 2: {
      const auto m = static_cast<proto::Msg>(
          rng.uniform_int(static_cast<std::int64_t>(proto::Msg::kNav), static_cast<std::int64_t>(proto::Msg::kSync)));
      hal::CanFrame f;
      f.id = proto::message(m).id;
      f.dlc = proto::kDlc;
      for (const auto& s : proto::signals_of(proto::message(m)))
        proto::write_raw(f, s, rng.uniform_int(s.raw_min, s.raw_max));
      if (rng.uniform() < 0.5)
        f.data[static_cast<std::size_t>(rng.uniform_int(0, 7))] = static_cast<std::uint8_t>(rng.next_u64());
      EXPECT_TRUE(host::to_linux(f, r));
      break;
    }
    default:
      r.can_id = proto::kIdBase | static_cast<canid_t>(rng.uniform_int(0, 0xFF));
      r.len = proto::kDlc;
      break;
  }
  return r;
}

// 10^4 garbage records in batches; after each, a probe tick (every other one with
// sensor frames) whose answer, and every answer to a garbage SYNC that happened
// to be valid, equals the mirror's prediction. Then two fresh ticks
// flown as by a controller that never saw garbage, and a Diag equal to the mirror's.
void run_garbage(FirmwareUnderTest& fw, const Bytes& blob, const Tally& x, std::uint64_t seed) {
  tools::Rng rng(seed);
  constexpr int kBatches = 100;
  constexpr int kPerBatch = 100;
  std::size_t garbage_syncs = 0;
  for (int b = 0; b < kBatches; ++b) {
    std::vector<struct can_frame> recs(kPerBatch);
    for (auto& r : recs) r = garbage_record(rng);
    const std::size_t before = fw.mirror().answers().size();
    fw.send_records(recs);
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    garbage_syncs += fw.mirror().answers().size() - before;
    const std::uint32_t probe = fw.mirror().next_tick();
    if (b % 2 == 0) fw.send_all(frames_of(make_set(probe)));
    fw.send(sync_frame(probe));
    const Answer a = fw.answer(probe);
    ASSERT_TRUE(a.ok) << "batch " << b << ": no answer to probe " << probe;
    EXPECT_EQ(fw.echoes_pending(), 0u) << "batch " << b;
    const auto& want = fw.mirror().answers();
    ASSERT_EQ(a.commands.size(), want.size() - before) << "batch " << b;
    for (std::size_t k = 0; k < a.commands.size(); ++k) {
      EXPECT_EQ(a.commands[k].tick, want[before + k].cmd.tick) << "batch " << b;
      expect_command(a.commands[k], want[before + k].cmd, "batch " + std::to_string(b));
    }
    EXPECT_EQ(a.status.state, want.back().state) << "batch " << b;
    EXPECT_EQ(a.status.faults, want.back().faults) << "batch " << b;
    EXPECT_EQ(want.back().cmd.tick, probe) << "batch " << b;
  }
  const fw::DecoderCounters& g = fw.mirror().counters();
  const std::uint32_t garbage_rejected = g.rejected() - x.rejected;
  EXPECT_GT(garbage_rejected, static_cast<std::uint32_t>(kBatches * kPerBatch / 4))
      << "the garbage must reach the decoder";
  if (fw.carries_error_frames()) {
    EXPECT_GT(fw.mirror().bus_errors(), 0u) << "error frames among the garbage";
  }
  std::cout << "garbage: " << garbage_rejected << " frames rejected; decoder totals: unknown " << g.unknown_id
            << ", dlc " << g.wrong_dlc << ", range " << g.out_of_range << ", foreign " << g.foreign << ", late "
            << g.late << ", duplicate " << g.duplicate << ", out of sequence " << g.out_of_sequence << ", mixed sets "
            << g.mixed_sets << "; " << garbage_syncs << " valid garbage SYNCs answered, " << fw.mirror().bus_errors()
            << " error frames\n";

  // Whatever the garbage left pending, the next tick's own frames start a new
  // set: a fresh tick opening an episode is flown exactly as by a controller
  // that never saw garbage.
  const std::uint32_t resync = fw.mirror().next_tick() - 1;
  Reference ref(blob);
  for (std::uint32_t k = 1; k <= 2; ++k) {
    const std::uint32_t tick = resync + k;
    fw.send_all(frames_of(make_set(tick)));
    fw.send(sync_frame(tick, k == 1 ? proto::kSyncNewEpisode : 0));
    const fw::Command want = ref.fresh(make_set(tick), k == 1);
    EXPECT_EQ(want.mode, fw::FwState::kActive);
    check(fw.answer(tick), want, ref.faults(), false, "fresh tick after the garbage");
    ASSERT_FALSE(testing::Test::HasFatalFailure());
    EXPECT_TRUE(fw.mirror().answers().back().fresh);
  }
  const auto d = fw.diag(proto::tick16(resync + 2));
  ASSERT_TRUE(d.has_value()) << "no Diag after the garbage";
  EXPECT_EQ(d->frames_rejected, static_cast<std::uint16_t>(g.rejected()));
  EXPECT_EQ(d->syncs_stale, static_cast<std::uint16_t>(g.syncs_stale));
  EXPECT_EQ(d->bus_errors, static_cast<std::uint16_t>(fw.mirror().bus_errors()));
}

// ---------------------------------------------------------------- tests

TEST(SilFaults, FirmwareProcessOnUnixBus) {
  TempDir tmp;
  const Bytes blob = tools::make_random_blob(21, fw::NumberType::kFixed, arch::Algorithm::kArc);
  ProcessFirmware fwp(blob, tmp.path());
  std::string error;
  ASSERT_TRUE(fwp.start(error)) << error;

  Tally x;
  run_script(fwp, blob, 1000, x);
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_EQ(fwp.mirror().counters().rejected(), x.rejected) << "the mirror counts what was counted by hand";
  EXPECT_EQ(fwp.mirror().counters().syncs_stale, x.stale);
  ASSERT_FALSE(fwp.ended().has_value());
  ASSERT_TRUE(fwp.open_raw(error)) << error;

  run_garbage(fwp, blob, x, 0xFA17);
  ASSERT_FALSE(HasFatalFailure());
  const fw::DecoderCounters& g = fwp.mirror().counters();
  EXPECT_EQ(fwp.hub_counters().dropped, 0u) << "the hub relayed every record";

  // Still alive, and a clean exit on SIGTERM with the mirror's totals in the log.
  EXPECT_FALSE(fwp.ended().has_value()) << *fwp.ended();
  EXPECT_EQ(fwp.stop(), 0);
  const std::string log = fwp.log_text();
  const std::string bye = "stopping on SIGTERM after " + std::to_string(fwp.mirror().answers().size()) + " SYNCs (" +
                          std::to_string(g.syncs_stale) + " stale), " + std::to_string(g.rejected()) +
                          " frames rejected";
  EXPECT_NE(log.find(bye), std::string::npos) << bye << "\n" << log.substr(log.size() > 4000 ? log.size() - 4000 : 0);
}

TEST(SilFaults, InProcessFlightAppOnLoopback) {
  const Bytes blob = tools::make_random_blob(22, fw::NumberType::kF32, arch::Algorithm::kArc);
  InProcessFlightApp app(blob);
  ASSERT_EQ(app.init_error(), fw::BlobError::kOk);
  Tally x;
  run_script(app, blob, 65530, x);  // the 16-bit tick wraps inside the script
  ASSERT_FALSE(HasFatalFailure());
  // The rejections by kind, as injected (no filter: extended, remote and the
  // out-of-window ID reach the decoder as unknown).
  const fw::DecoderCounters& c = app.app().decoder().counters();
  EXPECT_EQ(c.unknown_id, 4u);
  EXPECT_EQ(c.wrong_dlc, 3u);
  EXPECT_EQ(c.foreign, 2u);
  EXPECT_EQ(c.out_of_range, 8u);
  EXPECT_EQ(c.duplicate, 5u);
  EXPECT_EQ(c.late, 12u);
  EXPECT_EQ(c.out_of_sequence, 1u);
  EXPECT_EQ(c.mixed_sets, 1u);
  EXPECT_EQ(c.rejected(), x.rejected);
  EXPECT_EQ(c.frames, c.accepted + c.rejected());
  EXPECT_EQ(app.app().counters().syncs, c.syncs_fresh + c.syncs_stale);

  run_garbage(app, blob, x, 0xFA18);
  ASSERT_FALSE(HasFatalFailure());
  // The mirror replayed what this decoder was given: every counter agrees.
  const fw::DecoderCounters& m = app.mirror().counters();
  EXPECT_EQ(c.frames, m.frames);
  EXPECT_EQ(c.accepted, m.accepted);
  EXPECT_EQ(c.unknown_id, m.unknown_id);
  EXPECT_EQ(c.wrong_dlc, m.wrong_dlc);
  EXPECT_EQ(c.out_of_range, m.out_of_range);
  EXPECT_EQ(c.foreign, m.foreign);
  EXPECT_EQ(c.late, m.late);
  EXPECT_EQ(c.duplicate, m.duplicate);
  EXPECT_EQ(c.out_of_sequence, m.out_of_sequence);
  EXPECT_EQ(c.mixed_sets, m.mixed_sets);
  EXPECT_EQ(c.syncs_fresh, m.syncs_fresh);
  EXPECT_EQ(c.syncs_stale, m.syncs_stale);
  EXPECT_EQ(app.app().counters().syncs, app.mirror().answers().size());
}

}  // namespace
}  // namespace arcpilot::sil
