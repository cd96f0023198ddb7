// arcpilot-fw as a child process on a unix bus: lockstep ticks, stale data,
// a corrupted blob, command-line errors, and SIGTERM.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "arcpilot/fw/bus_decoder.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "frames.hpp"
#include "support/temp_dir.hpp"

namespace fw = arcpilot::fw;
namespace proto = arcpilot::fw::proto;
namespace hal = arcpilot::hal;
namespace host = arcpilot::hal::host;

namespace {

struct TempDir : arcpilot::test::TempDir {
  TempDir() : arcpilot::test::TempDir("arcpilot-fw") {}
};

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs arcpilot-fw with stderr to a file; returns the pid.
pid_t spawn(const std::vector<std::string>& args, const std::string& stderr_path) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  const int fd = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, 2);
  std::vector<char*> argv;
  std::string exe = ARCPILOT_FW_EXE;
  argv.push_back(exe.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(exe.c_str(), argv.data());
  ::_exit(127);
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The SIL's side of the bus for one test.
class Sil {
 public:
  explicit Sil(std::unique_ptr<host::LinuxCanBus> bus) : bus_(std::move(bus)) {}

  void send_tick(std::uint32_t tick, const fw::SensorSet& s, std::uint8_t flags) {
    for (const auto& f : arcpilot::test::sensor_frames(s)) ASSERT_TRUE(bus_->send(f));
    ASSERT_TRUE(bus_->send(arcpilot::test::sync_frame(tick, flags)));
  }
  void send_sync_only(std::uint32_t tick) { ASSERT_TRUE(bus_->send(arcpilot::test::sync_frame(tick))); }
  void send(const hal::CanFrame& f) { ASSERT_TRUE(bus_->send(f)); }

  // The next frame with `id`, other frames noted; false after 10 s.
  bool next(std::uint32_t id, hal::CanFrame& out) {
    for (int i = 0; i < 10000; ++i) {
      hal::CanFrame f;
      if (bus_->receive(f, 1000) != hal::RxStatus::kFrame) continue;
      if (f.id == id) {
        out = f;
        return true;
      }
    }
    return false;
  }
  bool command_for(std::uint32_t tick, proto::CommandMsg& cmd) {
    hal::CanFrame f;
    while (next(proto::id::kCommand, f)) {
      if (proto::decode(f, cmd) != proto::DecodeStatus::kOk) return false;
      if (cmd.tick == tick) return true;
    }
    return false;
  }
  bool status_for(std::uint32_t tick, proto::StatusMsg& st) {
    hal::CanFrame f;
    while (next(proto::id::kStatus, f)) {
      if (proto::decode(f, st) != proto::DecodeStatus::kOk) return false;
      if (st.tick == tick) return true;
    }
    return false;
  }

 private:
  std::unique_ptr<host::LinuxCanBus> bus_;
};

class FwProcess : public ::testing::Test {
 protected:
  void start(const std::vector<std::uint8_t>& blob) {
    write_bytes(dir_.file("flash.bin"), blob);
    std::string error;
    auto bus = host::open_bus("unix:" + dir_.file("bus.sock"), error);  // the test is the hub
    ASSERT_NE(bus, nullptr) << error;
    sil_ = std::make_unique<Sil>(std::move(bus));
    pid_ = spawn({"--bus", "unix:" + dir_.file("bus.sock"), "--flash", dir_.file("flash.bin"), "--status-period-ms",
                  "20", "--log-level", "debug"},
                 dir_.file("stderr.txt"));
    ASSERT_GT(pid_, 0);
  }
  int stop() {
    ::kill(pid_, SIGTERM);
    const int code = wait_exit(pid_);
    pid_ = -1;
    return code;
  }
  void TearDown() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait_exit(pid_);
    }
  }
  std::string log() const { return read_text(dir_.file("stderr.txt")); }

  TempDir dir_;
  std::unique_ptr<Sil> sil_;
  pid_t pid_ = -1;
};

}  // namespace

TEST_F(FwProcess, FliesLockstepTicksLikeTheInProcessController) {
  const auto blob = arcpilot::tools::make_random_blob(11, fw::NumberType::kF32, arcpilot::arch::Algorithm::kArc);
  start(blob);
  ASSERT_FALSE(HasFatalFailure());

  // Before any SYNC: heartbeat in STANDBY with the blob's CRC.
  hal::CanFrame f;
  proto::StatusMsg st;
  ASSERT_TRUE(sil_->next(proto::id::kStatus, f));
  ASSERT_EQ(proto::decode(f, st), proto::DecodeStatus::kOk);
  EXPECT_EQ(st.state, fw::FwState::kStandby);
  EXPECT_EQ(st.blob_error, 0);
  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(blob, info), fw::BlobError::kOk);
  proto::HealthMsg health;
  ASSERT_TRUE(sil_->next(proto::id::kHealth, f));
  ASSERT_EQ(proto::decode(f, health), proto::DecodeStatus::kOk);
  EXPECT_EQ(health.blob_crc, info.crc32);

  // The same frames through an in-process decoder and controller.
  fw::BusDecoder ref_decoder;
  static fw::Controller ref;
  ref.set_shield(true);  // arcpilot-fw's default
  ASSERT_EQ(ref.init(blob), fw::BlobError::kOk);
  auto reference = [&](std::uint32_t tick, const std::vector<hal::CanFrame>& frames, std::uint8_t flags) {
    for (const auto& fr : frames) (void)ref_decoder.feed(fr);
    const auto r = ref_decoder.feed(arcpilot::test::sync_frame(tick, flags));
    if ((flags & proto::kSyncNewEpisode) != 0) ref.reset_episode();
    return r == fw::FeedResult::kFresh ? ref.step(ref_decoder.sensor_set()) : ref.step_stale(tick);
  };
  auto expect_same = [&](const proto::CommandMsg& got, const fw::Command& want) {
    hal::CanFrame a, b;
    (void)proto::encode(got, a);
    (void)proto::encode(proto::CommandMsg{want.tick, want.a_lat_mps2, want.mode}, b);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(a.data[i], b.data[i]) << "tick " << got.tick << " byte " << i;
  };

  std::uint32_t tick = 100;
  for (int i = 0; i < 30; ++i, ++tick) {
    const auto set = arcpilot::test::make_set(tick);
    const std::uint8_t flags = i == 0 ? proto::kSyncNewEpisode : 0;
    sil_->send_tick(tick, set, flags);
    const fw::Command want = reference(tick, arcpilot::test::sensor_frames(set), flags);
    proto::CommandMsg cmd;
    ASSERT_TRUE(sil_->command_for(tick, cmd)) << tick;
    EXPECT_EQ(cmd.mode, fw::FwState::kActive);
    EXPECT_TRUE(std::isfinite(cmd.a_lat_mps2));
    EXPECT_LE(std::fabs(cmd.a_lat_mps2), 0.5f);
    expect_same(cmd, want);
    ASSERT_TRUE(sil_->status_for(tick, st));
    EXPECT_EQ(st.state, fw::FwState::kActive);
  }

  // Three SYNCs without sensor data: hold, hold, then FAILSAFE with the stale fault.
  for (int i = 0; i < 3; ++i, ++tick) {
    sil_->send_sync_only(tick);
    const fw::Command want = reference(tick, {}, 0);
    proto::CommandMsg cmd;
    ASSERT_TRUE(sil_->command_for(tick, cmd));
    expect_same(cmd, want);
    ASSERT_TRUE(sil_->status_for(tick, st));
    if (i < 2) {
      EXPECT_EQ(cmd.mode, fw::FwState::kActive);
    } else {
      EXPECT_EQ(cmd.mode, fw::FwState::kFailsafe);
      EXPECT_NE(st.faults & fw::kFaultStale, 0);
    }
  }
  // Fresh data again: back to ACTIVE.
  sil_->send_tick(tick, arcpilot::test::make_set(tick), 0);
  proto::CommandMsg cmd;
  ASSERT_TRUE(sil_->command_for(tick, cmd));
  EXPECT_EQ(cmd.mode, fw::FwState::kActive);

  // A malformed frame is counted and reported, and changes nothing else.
  hal::CanFrame bad = arcpilot::test::sensor_frames(arcpilot::test::make_set(tick + 1))[0];
  bad.dlc = 5;
  sil_->send(bad);
  proto::DiagMsg diag;
  bool seen = false;
  for (int i = 0; i < 50 && !seen; ++i) {
    ASSERT_TRUE(sil_->next(proto::id::kDiag, f));
    ASSERT_EQ(proto::decode(f, diag), proto::DecodeStatus::kOk);
    seen = diag.frames_rejected == 1;
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(diag.syncs_stale, 3);

  EXPECT_EQ(stop(), 0);
  const std::string text = log();
  EXPECT_NE(text.find("weight blob valid"), std::string::npos) << text;
  EXPECT_NE(text.find("state ACTIVE -> FAILSAFE"), std::string::npos) << text;
  EXPECT_NE(text.find("stopping on SIGTERM after 34 SYNCs (3 stale), 1 frames rejected"), std::string::npos) << text;
}

TEST_F(FwProcess, CorruptedBlobStaysInBootAndSaysWhy) {
  auto blob = arcpilot::tools::make_random_blob(12, fw::NumberType::kFixed, arcpilot::arch::Algorithm::kArc);
  blob[blob.size() / 2] ^= 0x01;  // one bit in the payload
  fw::BlobInfo info;
  const fw::BlobError expected = fw::parse_blob(blob, info);
  ASSERT_NE(expected, fw::BlobError::kOk);
  start(blob);
  ASSERT_FALSE(HasFatalFailure());
  hal::CanFrame f;
  proto::StatusMsg st;
  ASSERT_TRUE(sil_->next(proto::id::kStatus, f));
  ASSERT_EQ(proto::decode(f, st), proto::DecodeStatus::kOk);
  EXPECT_EQ(st.state, fw::FwState::kBoot);
  EXPECT_EQ(st.blob_error, static_cast<std::uint8_t>(expected));
  EXPECT_NE(st.faults & fw::kFaultBlob, 0);
  // It still answers SYNC, with BOOT and no command.
  sil_->send_tick(5, arcpilot::test::make_set(5), proto::kSyncNewEpisode);
  proto::CommandMsg cmd;
  ASSERT_TRUE(sil_->command_for(5, cmd));
  EXPECT_EQ(cmd.mode, fw::FwState::kBoot);
  EXPECT_EQ(cmd.a_lat_mps2, 0.0f);
  ASSERT_TRUE(sil_->status_for(5, st));
  EXPECT_EQ(st.state, fw::FwState::kBoot);
  EXPECT_EQ(st.blob_error, static_cast<std::uint8_t>(expected));

  EXPECT_EQ(stop(), 0);
  const std::string text = log();
  EXPECT_NE(text.find(std::string("refusing to arm: weight blob rejected (") + fw::blob_error_name(expected) +
                      "): " + fw::blob_error_message(expected)),
            std::string::npos)
      << text;
}

TEST(FwProcessCli, ErrorsHaveTheirExitCodesAndMessages) {
  TempDir dir;
  const std::string err = dir.file("stderr.txt");
  EXPECT_EQ(wait_exit(spawn({"--flash", "x"}, err)), 2);
  EXPECT_NE(read_text(err).find("--bus"), std::string::npos) << read_text(err);
  EXPECT_EQ(wait_exit(spawn({"--bus", "loopback", "--flash", dir.file("missing.bin")}, err)), 4);
  EXPECT_NE(read_text(err).find("cannot open flash file"), std::string::npos) << read_text(err);
  write_bytes(dir.file("empty.bin"), {});
  EXPECT_EQ(wait_exit(spawn({"--bus", "bogus", "--flash", dir.file("empty.bin")}, err)), 3);
  EXPECT_NE(read_text(err).find("unknown bus 'bogus'"), std::string::npos) << read_text(err);
  EXPECT_EQ(wait_exit(spawn({"--bus", "loopback", "--flash", dir.file("empty.bin"), "--log-level", "loud"}, err)), 2);
}
