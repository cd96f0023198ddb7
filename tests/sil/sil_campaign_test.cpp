// The SIL end to end: the real firmware (in process on the loopback bus, and as
// arcpilot-fw on a Unix-socket bus) against the world, compared with the same
// episodes flown with the controller called directly.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "arcpilot/sil/campaign.hpp"
#include "arcpilot/sil/kinematic_dynamics.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "support/temp_dir.hpp"

namespace arcpilot::sil {
namespace {

namespace fs = std::filesystem;

struct TempDir : test::TempDir {
  TempDir() : test::TempDir("arcpilot-sil-test") {}
};

fs::path write_blob(const fs::path& dir, std::uint64_t seed, fw::NumberType type) {
  const auto bytes = tools::make_random_blob(seed, type, arch::Algorithm::kArc);
  const fs::path p = dir / ("blob-" + std::to_string(seed) + ".bin");
  tools::write_file(p.string(), bytes);
  return p;
}

CampaignOptions options(const fs::path& blob, const std::string& bus) {
  CampaignOptions o;
  o.scenario = "env7";
  o.blob = blob;
  o.episodes = 8;
  o.seed = 11;
  o.bus = bus;
  o.fw_binary = ARCPILOT_FW_BINARY;
  o.plots = false;
  return o;
}

void expect_same_episodes(const CampaignResult& a, const CampaignResult& b) {
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i].outcome, b.episodes[i].outcome) << "episode " << i;
    EXPECT_EQ(a.episodes[i].steps, b.episodes[i].steps) << "episode " << i;
    EXPECT_DOUBLE_EQ(a.episodes[i].total_reward, b.episodes[i].total_reward) << "episode " << i;
  }
}

// Over the loopback bus, the firmware decodes exactly what the in-process path
// rounds through the codec: the same episodes, tick for tick.
TEST(SilCampaign, KinematicLoopbackEqualsInProcessController) {
  TempDir tmp;
  const fs::path blob = write_blob(tmp.path(), 5, fw::NumberType::kF32);
  const CampaignResult bus = run_campaign(options(blob, "loopback"), nullptr);
  EXPECT_EQ(bus.missed_deadlines, 0u);

  const world::Layout layout = world::resolve_scenario("env7");
  const auto bytes = tools::read_blob_file(blob.string());
  InProcessFirmware fc(bytes);
  ASSERT_EQ(fc.error(), fw::BlobError::kOk);
  KinematicDynamics dyn(layout, fw::FlightParams{});
  EpisodeOptions eo;
  eo.seed = 11;
  CampaignResult direct;
  for (std::uint64_t ep = 0; ep < 8; ++ep) direct.episodes.push_back(run_episode(layout, dyn, fc, ep, eo));
  expect_same_episodes(bus, direct);
  std::uint32_t ticks = 0;
  for (const auto& e : direct.episodes) ticks += e.steps;
  EXPECT_GT(ticks, 8u * 5) << "episodes must run long enough to compare something";
}

// arcpilot-fw as its own process on a Unix-socket bus flies the same episodes as
// the in-process firmware on the loopback bus, for both number types.
TEST(SilCampaign, UnixSocketBusEqualsLoopback) {
  TempDir tmp;
  for (const auto type : {fw::NumberType::kF32, fw::NumberType::kFixed}) {
    const fs::path blob = write_blob(tmp.path(), 9, type);
    const CampaignResult loop = run_campaign(options(blob, "loopback"), nullptr);
    CampaignOptions uo = options(blob, "unix:" + (tmp.path() / "bus.sock").string());
    uo.out_dir = tmp.path() / "unix-run";
    const CampaignResult unix_bus = run_campaign(uo, nullptr);
    EXPECT_EQ(unix_bus.missed_deadlines, 0u);
    expect_same_episodes(loop, unix_bus);
    for (const char* f : {"episodes.jsonl", "summary.json", "trajectories.csv", "bus.log", "scenario.toml"}) {
      EXPECT_TRUE(fs::exists(*uo.out_dir / f)) << f;
    }
  }
}

TEST(SilCampaign, OdeDynamicsIsDeterministic) {
  TempDir tmp;
  const fs::path blob = write_blob(tmp.path(), 5, fw::NumberType::kFixed);
  CampaignOptions o = options(blob, "loopback");
  o.dynamics = DynamicsKind::kOde;
  expect_same_episodes(run_campaign(o, nullptr), run_campaign(o, nullptr));
}

TEST(SilCampaign, BadInputIsReportedBeforeAnythingRuns) {
  TempDir tmp;
  const fs::path blob = write_blob(tmp.path(), 5, fw::NumberType::kF32);
  CampaignOptions o = options(blob, "loopback");
  o.scenario = "env99";
  EXPECT_THROW(run_campaign(o, nullptr), CampaignError);
  o = options(tmp.path() / "missing.bin", "loopback");
  try {
    run_campaign(o, nullptr);
    FAIL() << "a missing blob must fail";
  } catch (const CampaignError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.bin: cannot open weight blob"), std::string::npos) << e.what();
  }
  // A corrupted blob: rejected with the reader's specific reason.
  auto bytes = tools::read_blob_file(blob.string());
  bytes[bytes.size() / 2] ^= 0x10;
  tools::write_file((tmp.path() / "bad.bin").string(), bytes);
  o = options(tmp.path() / "bad.bin", "loopback");
  try {
    run_campaign(o, nullptr);
    FAIL() << "a corrupted blob must fail";
  } catch (const CampaignError& e) {
    EXPECT_NE(std::string(e.what()).find("rejected"), std::string::npos) << e.what();
  }
  o = options(blob, "nosuchbus:x");
  EXPECT_THROW(run_campaign(o, nullptr), CampaignError);
  o = options(blob, "unix:" + (tmp.path() / "bus2.sock").string());
  o.fw_binary = tmp.path() / "no-such-firmware";
  EXPECT_THROW(run_campaign(o, nullptr), CampaignError);
}

// Nothing of a run is created before its bus and firmware are up: a bus that
// cannot be opened, or a firmware that dies before it answers, leaves no output
// (and an earlier run's files in the same folder are untouched).
TEST(SilCampaign, NoOutputBeforeTheFirmwareAnswers) {
  TempDir tmp;
  const fs::path blob = write_blob(tmp.path(), 5, fw::NumberType::kF32);
  const fs::path used = tmp.path() / "used";
  fs::create_directories(used);
  std::ofstream(used / "summary.json") << "{\"earlier\": true}\n";
  const fs::path dies = tmp.path() / "fw-exits.sh";
  std::ofstream(dies) << "#!/bin/sh\necho 'no flash for me' >&2\nexit 4\n";
  fs::permissions(dies, fs::perms::owner_all);
  for (const fs::path& out : {tmp.path() / "fresh", used}) {
    for (const std::string& bus : {std::string("unix:/nonexistent/dir/x.sock"), std::string("nosuchbus:x"),
                                   "unix:" + (tmp.path() / "b.sock").string()}) {
      CampaignOptions o = options(blob, bus);
      o.out_dir = out;
      if (bus.find("b.sock") != std::string::npos) o.fw_binary = dies;
      try {
        run_campaign(o, nullptr);
        FAIL() << bus << " must fail";
      } catch (const CampaignError& e) {
        if (o.fw_binary == dies) {
          EXPECT_NE(std::string(e.what()).find("exited with code 4 before it answered"), std::string::npos) << e.what();
          EXPECT_NE(std::string(e.what()).find("(no flash for me)"), std::string::npos) << e.what();
        }
      }
    }
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "fresh"));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(used)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"summary.json"});
}

// A firmware that hangs (SIGSTOP) or dies (SIGKILL) mid-run: a clear error naming
// what happened, and the logs written so far are kept.
TEST(SilCampaign, FirmwareThatHangsOrDiesIsReportedAndLogsKept) {
  TempDir tmp;
  const fs::path blob = write_blob(tmp.path(), 5, fw::NumberType::kF32);
  for (const std::string sig : {"STOP", "KILL"}) {
    // exec keeps the PID, so the timer signals the firmware process itself.
    const fs::path wrapper = tmp.path() / ("fw-" + sig + ".sh");
    std::ofstream(wrapper) << "#!/bin/sh\n(sleep 1; kill -" << sig << " $$) &\nexec " << ARCPILOT_FW_BINARY
                           << " \"$@\"\n";
    fs::permissions(wrapper, fs::perms::owner_all);
    CampaignOptions o = options(blob, "unix:" + (tmp.path() / ("bus-" + sig + ".sock")).string());
    o.fw_binary = wrapper;
    o.episodes = 100000;  // far longer than the firmware lives
    o.timeout_ms = 50;
    o.out_dir = tmp.path() / ("run-" + sig);
    // An earlier complete run in the same folder: its summary must not stay
    // beside this run's partial logs.
    fs::create_directories(*o.out_dir);
    std::ofstream(*o.out_dir / "summary.json") << "{}\n";
    try {
      run_campaign(o, nullptr);
      FAIL() << "a " << sig << "ped firmware must end the run";
    } catch (const CampaignError& e) {
      const std::string what = e.what();
      const char* expected = sig == "STOP" ? "deadlines in a row" : "signal 9";
      EXPECT_NE(what.find(expected), std::string::npos) << what;
      EXPECT_NE(what.find("logs so far"), std::string::npos) << what;
      EXPECT_NE(what.find("run incomplete"), std::string::npos) << what;
    }
    EXPECT_FALSE(fs::exists(*o.out_dir / "summary.json")) << "an incomplete run has no summary";
    for (const auto& e : fs::directory_iterator(*o.out_dir)) {
      EXPECT_NE(e.path().filename().string().rfind(".partial-", 0), 0u) << e.path();
    }
    std::ifstream jsonl(*o.out_dir / "episodes.jsonl");
    std::string first;
    EXPECT_TRUE(std::getline(jsonl, first) && !first.empty()) << "episodes flown before the failure are kept";
    EXPECT_GT(fs::file_size(*o.out_dir / "bus.log"), 0u);
  }
}

// Bus faults: the same seed flies the same episodes with the same faults; the
// faults are counted, logged, and the candump log holds what reached the wire.
TEST(SilCampaign, FaultsAreSeededCountedAndLogged) {
  TempDir tmp;
  const fs::path blob = write_blob(tmp.path(), 5, fw::NumberType::kF32);
  CampaignOptions o = options(blob, "loopback");
  o.faults = parse_fault_spec("drop=0.3,corrupt=0.05,duplicate=0.05,reorder=0.05,delay=1");
  o.out_dir = tmp.path() / "a";
  const CampaignResult a = run_campaign(o, nullptr);
  o.out_dir = tmp.path() / "b";
  const CampaignResult b = run_campaign(o, nullptr);
  expect_same_episodes(a, b);
  EXPECT_EQ(a.faults, b.faults);
  EXPECT_EQ(a.missed_deadlines, b.missed_deadlines);
  const auto& tx = a.faults.at("sil_to_fw");
  const auto& rx = a.faults.at("fw_to_sil");
  EXPECT_GT(tx.at("dropped").get<std::uint64_t>(), 0u);
  EXPECT_GT(rx.at("dropped").get<std::uint64_t>(), 0u);
  EXPECT_GT(a.missed_deadlines, 0u);
  EXPECT_GT(a.late_commands, 0u);  // delay=1: every answer comes a tick late
  EXPECT_EQ(a.to_json().at("faults").at("spec"), "drop=0.3,corrupt=0.05,delay=1,duplicate=0.05,reorder=0.05");

  // faults.log: a header and one row per fault, each direction's count.
  std::ifstream log(tmp.path() / "a" / "faults.log");
  std::string line;
  ASSERT_TRUE(std::getline(log, line));
  EXPECT_EQ(line, "tick,direction,fault,id,detail");
  std::uint64_t tx_drops = 0;
  while (std::getline(log, line)) tx_drops += line.find(",sil_to_fw,drop,") != std::string::npos ? 1u : 0u;
  EXPECT_EQ(tx_drops, tx.at("dropped").get<std::uint64_t>());
  // bus.log: the SIL's frames as they went on the wire: sent minus dropped plus duplicated.
  std::ifstream bus(tmp.path() / "a" / "bus.log");
  std::uint64_t sil_frames = 0;
  while (std::getline(bus, line)) {
    for (const char* id : {" 110#", " 111#", " 112#", " 113#", " 114#", " 11F#"}) {
      sil_frames += line.find(id) != std::string::npos ? 1u : 0u;
    }
  }
  const std::uint64_t on_wire = tx.at("frames").get<std::uint64_t>() - tx.at("dropped").get<std::uint64_t>() +
                                tx.at("duplicated").get<std::uint64_t>();
  // Up to one tick's frames are still in the delay line at the end.
  EXPECT_LE(sil_frames, on_wire);
  EXPECT_GE(sil_frames + 12, on_wire);

  // Another seed, other faults.
  o.seed = 12;
  o.out_dir.reset();
  EXPECT_NE(run_campaign(o, nullptr).faults, a.faults);
}

// "none" is no fault bus at all: the run of today, byte for byte.
TEST(SilCampaign, NoFaultsIsTheRunWithoutTheFlag) {
  TempDir tmp;
  const fs::path blob = write_blob(tmp.path(), 5, fw::NumberType::kF32);
  CampaignOptions o = options(blob, "loopback");
  const CampaignResult plain = run_campaign(o, nullptr);
  o.faults = parse_fault_spec("none");
  const CampaignResult none = run_campaign(o, nullptr);
  expect_same_episodes(plain, none);
  EXPECT_TRUE(none.faults.is_null());
  EXPECT_FALSE(none.to_json().contains("faults"));
}

}  // namespace
}  // namespace arcpilot::sil
