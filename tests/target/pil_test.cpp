// Processor in the loop: the board image under qemu-system-arm flies SIL
// episodes over SLCAN on its UART, and must fly them exactly as the host
// firmware does (the fixed-point kernels are bit-exact on both). Also: garbage
// poured into the UART never crashes or hangs the image.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "arcpilot/fw/protocol.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/sil/campaign.hpp"
#include "arcpilot/sil/dynamics.hpp"
#include "arcpilot/sil/firmware_process.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/sil/lockstep.hpp"
#include "arcpilot/sil/target_image.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/world/scenario.hpp"
#include "support/temp_dir.hpp"

namespace arcpilot::sil {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

CampaignOptions flight(const fs::path& out, const std::string& blob, DynamicsKind dyn) {
  CampaignOptions o;
  o.scenario = "env7";
  o.blob = blob;
  o.episodes = 3;
  o.seed = 2026;
  o.dynamics = dyn;
  o.out_dir = out;
  o.plots = false;
  o.trajectory_episodes = 3;
  o.timeout_ms = kTargetTimeoutMs;  // as arcpilot sil --target: a loaded host must not miss a command
  return o;
}

int connect_unix(const fs::path& p) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", p.c_str());
  if (connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

class PilTest : public ::testing::Test {
 protected:
  test::TempDir dir_{"arcpilot-pil"};
};

// Outcome, steps and every trajectory row (positions, commands, rewards) equal.
TEST_F(PilTest, FixedImageFliesTheHostFirmwaresEpisodes) {
  for (const DynamicsKind dyn : {DynamicsKind::kKinematic, DynamicsKind::kOde}) {
    const std::string name = dynamics_name(dyn);
    auto host = flight(dir_.path() / ("host-" + name), ARCPILOT_FIXED_BLOB, dyn);
    auto pil = flight(dir_.path() / ("pil-" + name), ARCPILOT_FIXED_BLOB, dyn);
    pil.target = kTargetBoard;
    pil.image = ARCPILOT_TARGET_IMAGE;
    const CampaignResult h = run_campaign(host, nullptr);
    const CampaignResult p = run_campaign(pil, nullptr);
    EXPECT_EQ(p.bus, "slcan:mps2-an386");
    ASSERT_EQ(p.episodes.size(), h.episodes.size());
    for (std::size_t i = 0; i < h.episodes.size(); ++i) {
      EXPECT_EQ(p.episodes[i].outcome, h.episodes[i].outcome) << name << " episode " << i;
      EXPECT_EQ(p.episodes[i].steps, h.episodes[i].steps) << name << " episode " << i;
    }
    EXPECT_EQ(p.missed_deadlines, 0u);
    const std::string ht = slurp(*host.out_dir / "trajectories.csv");
    EXPECT_GT(ht.size(), 1000u);
    EXPECT_EQ(slurp(*pil.out_dir / "trajectories.csv"), ht) << name;
    EXPECT_EQ(slurp(*pil.out_dir / "episodes.jsonl"), slurp(*host.out_dir / "episodes.jsonl")) << name;
    // The bus log is written as for every other bus.
    EXPECT_THAT(slurp(*pil.out_dir / "bus.log"), testing::HasSubstr(" 11F#"));
  }
}

TEST_F(PilTest, ARefusedBlobIsReportedNotFlown) {
  auto blob = tools::make_random_blob(5, fw::NumberType::kFixed, arch::Algorithm::kArc);
  blob[blob.size() / 2] ^= 0x10;  // the CRC no longer matches: the flasher refuses it
  const fs::path bad = dir_.path() / "bad.bin";
  std::ofstream(bad, std::ios::binary)
      .write(reinterpret_cast<const char*>(blob.data()), static_cast<std::streamsize>(blob.size()));
  auto o = flight(dir_.path() / "bad", bad.string(), DynamicsKind::kKinematic);
  o.target = kTargetBoard;
  o.image = ARCPILOT_TARGET_IMAGE;
  EXPECT_THROW(run_campaign(o, nullptr), CampaignError);
}

TEST_F(PilTest, TargetOptionsAreChecked) {
  auto o = flight(dir_.path() / "x", ARCPILOT_FIXED_BLOB, DynamicsKind::kKinematic);
  o.target = "stm32";
  EXPECT_THAT([&] { run_campaign(o, nullptr); },
              testing::ThrowsMessage<CampaignError>(testing::HasSubstr("--target must be mps2-an386")));
  o.target = kTargetBoard;
  o.bus = "unix:/tmp/x";
  EXPECT_THAT([&] { run_campaign(o, nullptr); },
              testing::ThrowsMessage<CampaignError>(testing::HasSubstr("brings its own bus")));
  o.target.clear();
  o.bus = "slcan:/dev/ttyACM0";
  EXPECT_THAT([&] { run_campaign(o, nullptr); },
              testing::ThrowsMessage<CampaignError>(testing::HasSubstr("a serial line has two ends")));
  o.target = kTargetBoard;
  o.bus = "loopback";
  o.image = dir_.path() / "missing.elf";
  EXPECT_THAT([&] { run_campaign(o, nullptr); },
              testing::ThrowsMessage<CampaignError>(testing::HasSubstr("not found")));
}

void write_all(int fd, const std::string& bytes) {
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    ASSERT_GT(n, 0);
    done += static_cast<std::size_t>(n);
  }
}

// Without a valid blob the image never arms but still answers: heartbeat
// Status frames (0x180) with state BOOT and the blob error.
TEST_F(PilTest, UnflashedImageAnswersInBoot) {
  const fs::path sock = dir_.path() / "u.sock";
  const fs::path log = dir_.path() / "qemu.log";
  FirmwareProcess qemu;
  qemu.start_command(qemu_command("qemu-system-arm", ARCPILOT_TARGET_IMAGE, sock), log);
  int fd = -1;
  for (int i = 0; i < 500 && fd < 0; ++i) {
    fd = connect_unix(sock);
    if (fd < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(fd, 0) << slurp(log);
  std::string text;
  std::smatch m;
  // "t1808" + tick (8 hex digits) + state + blob error + faults (4), then CR.
  const std::regex status("t1808[0-9A-F]{8}([0-9A-F]{2})([0-9A-F]{2})[0-9A-F]{4}\r");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!std::regex_search(text, m, status) && std::chrono::steady_clock::now() < end) {
    char buf[256];
    timeval tv{0, 100'000};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n > 0) text.append(buf, static_cast<std::size_t>(n));
  }
  close(fd);
  qemu.stop();
  ASSERT_FALSE(m.empty()) << text;
  EXPECT_EQ(m[1].str(), "00") << text;  // FwState::kBoot
  EXPECT_NE(m[2].str(), "00") << text;  // a blob error
  const std::string said = slurp(log);
  EXPECT_THAT(said, testing::HasSubstr("BOOT blob="));
  EXPECT_THAT(said, testing::HasSubstr("state=BOOT"));
  EXPECT_THAT(said, testing::Not(testing::HasSubstr("FAULT")));
}

// A host that stops reading backs the UART up until the TX ring is full; the
// frames that no longer fit are refused whole, so what arrives later is whole lines.
TEST_F(PilTest, ABackedUpLinkNeverCutsALine) {
  const fs::path sock = dir_.path() / "u.sock";
  const fs::path log = dir_.path() / "qemu.log";
  FirmwareProcess qemu;
  qemu.start_command(qemu_command("qemu-system-arm", ARCPILOT_TARGET_IMAGE, sock), log);
  int fd = -1;
  for (int i = 0; i < 500 && fd < 0; ++i) {
    fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int small = 1024;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", sock.c_str());
    if (connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      close(fd);
      fd = -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ASSERT_GE(fd, 0) << slurp(log);
  std::this_thread::sleep_for(std::chrono::seconds(4));  // heartbeats pile up: ~660 bytes/s
  std::string text;
  timeval tv{0, 100'000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  for (const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
       std::chrono::steady_clock::now() < end;) {
    char buf[4096];
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n > 0) text.append(buf, static_cast<std::size_t>(n));
  }
  close(fd);
  qemu.stop();
  const std::regex frame("t[0-9A-F]{3}[0-8]([0-9A-F]{2})*");
  std::size_t lines = 0;
  // QEMU drops what the UART sends while no client is connected, so the first
  // line may be the tail of one the image sent before we connected.
  for (std::size_t at = text.find('\r') + 1, cr; (cr = text.find('\r', at)) != std::string::npos;
       at = cr + 1, ++lines) {
    EXPECT_TRUE(std::regex_match(text.substr(at, cr - at), frame))
        << "line " << lines << ": " << text.substr(at, cr - at);
  }
  EXPECT_GT(lines, 20u);
}

// Random bytes, overlong and binary lines, then an ordinary SLCAN host: the
// image is still running and flies an episode as the host firmware does.
TEST_F(PilTest, GarbageOnTheUartNeverStopsTheImage) {
  const auto blob = tools::read_input_file(ARCPILOT_FIXED_BLOB, "weight blob", 1u << 20);
  TargetImage image;
  TargetOptions to;
  to.image = ARCPILOT_TARGET_IMAGE;
  const fs::path log = dir_.path() / "qemu.log";
  image.start(to, blob, log);
  ASSERT_TRUE(image.wait_listening(std::chrono::seconds(10)));
  const fs::path sock = image.bus_spec().substr(std::string("slcan:").size());

  std::mt19937 rng(17);
  std::string garbage;
  for (int i = 0; i < 16 * 1024; ++i) garbage.push_back(static_cast<char>(rng() & 0xFF));
  for (int i = 0; i < 40; ++i) garbage += "t123" + std::string(static_cast<std::size_t>(200 + i), '8') + "\r";
  garbage += std::string(
                 "t1\x00\x01\xff"
                 "2\r",
                 8) +
             "T1234567899\r" + "r8008\r" + "S9\r" + "C\r";
  // Then a version query: its answer proves the image took every byte before it.
  garbage += "\rV\r";
  const int fd = connect_unix(sock);
  ASSERT_GE(fd, 0);
  write_all(fd, garbage);
  std::string back;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  timeval tv{0, 100'000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  while (back.find("V1013\r") == std::string::npos && std::chrono::steady_clock::now() < end) {
    char buf[4096];
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n > 0) back.append(buf, static_cast<std::size_t>(n));
  }
  close(fd);
  EXPECT_NE(back.find("V1013\r"), std::string::npos) << "no answer after the garbage";
  EXPECT_NE(back.find('\a'), std::string::npos) << "garbage was not refused with BEL";
  EXPECT_FALSE(image.ended()) << slurp(log);

  std::string err;
  auto bus = hal::host::open_bus(image.bus_spec(), err);
  ASSERT_TRUE(bus) << err;
  ASSERT_TRUE(bus->set_filter(fw::proto::kIdBase, fw::proto::kIdMask));
  LockstepOptions lo;
  lo.timeout_us = kTargetTimeoutMs * 1000;
  Lockstep lockstep(*bus, lo, {}, nullptr);
  bool up = false;
  for (int i = 0; i < 50 && !up; ++i) up = lockstep.wait_for_status(100'000);
  ASSERT_TRUE(up) << slurp(log);
  BusFirmware fc(lockstep);
  const world::Layout layout = world::resolve_scenario("env7");
  auto dyn = make_dynamics(DynamicsKind::kKinematic, layout, fw::FlightParams{});
  EpisodeOptions eo;
  eo.seed = 2026;
  const EpisodeResult r = run_episode(layout, *dyn, fc, 0, eo);
  EXPECT_FALSE(image.ended()) << slurp(log);

  auto host = flight(dir_.path() / "host", ARCPILOT_FIXED_BLOB, DynamicsKind::kKinematic);
  host.episodes = 1;
  const CampaignResult h = run_campaign(host, nullptr);
  EXPECT_EQ(r.outcome, h.episodes[0].outcome);
  EXPECT_EQ(r.steps, h.episodes[0].steps);
  EXPECT_EQ(r.total_reward, h.episodes[0].total_reward);
  image.stop();
  EXPECT_THAT(slurp(log), testing::Not(testing::HasSubstr("FAULT")));
}

}  // namespace
}  // namespace arcpilot::sil
