// The host commands as a user runs them (integration): every integer flag and
// every file input refuses bad values with a clear message, bad input creates no
// output, a run stopped by a signal ends in order and leaves nothing behind,
// and the scenario a run writes back loads and plots (docs/SIL.md, "Outputs and
// failures"; docs/SCENARIO_FORMAT.md).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/temp_dir.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using arcpilot::test::TempDir;
using Clock = std::chrono::steady_clock;

const std::string kCli = ARCPILOT_CLI;
const std::string kFw = ARCPILOT_FW_BINARY;
const std::string kBlob = std::string(ARCPILOT_SOURCE_DIR) + "/firmware/weights/arc-f32.bin";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child process with stdout and stderr in files of `dir` and TMPDIR set to
// `tmpdir` (when given), so that anything it leaves in its temp directory shows.
struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

Child spawn(const std::vector<std::string>& argv, const TempDir& dir, const fs::path& tmpdir = {}) {
  static int n = 0;
  Child c;
  c.out = dir / ("out-" + std::to_string(n) + ".txt");
  c.err = dir / ("err-" + std::to_string(n++) + ".txt");
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (!tmpdir.empty() && std::strncmp(*e, "TMPDIR=", 7) == 0) continue;
    env.emplace_back(*e);
  }
  if (!tmpdir.empty()) env.push_back("TMPDIR=" + tmpdir.string());
  std::vector<char*> args, envp;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (posix_spawn(&c.pid, args[0], &fa, nullptr, args.data(), envp.data()) != 0) c.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return c;
}

// The exit status as the shell reports it (128 + signal when killed).
int wait_code(pid_t pid) {
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

struct Ran {
  int code;
  std::string out, err;
};

Ran run(const std::vector<std::string>& argv, const fs::path& tmpdir = {}) {
  const TempDir dir("arcpilot-cli-run");
  const Child c = spawn(argv, dir, tmpdir);
  if (c.pid < 0) return {-1, "", "spawn failed"};
  const int code = wait_code(c.pid);
  return {code, read_text(c.out), read_text(c.err)};
}

std::vector<std::string> list(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

// Waits until `pred` holds, at most `seconds`.
template <typename P>
bool wait_for(P pred, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

// Whether any process has `needle` in its command line (the unique bus path of
// a test's firmware child).
bool process_with_arg(const std::string& needle) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = read_text(e.path() / "cmdline");
    for (char& ch : cmd) {
      if (ch == '\0') ch = ' ';
    }
    if (cmd.find(needle) != std::string::npos) return true;
  }
  return false;
}

bool has_partial(const fs::path& dir) {
  for (const auto& n : list(dir)) {
    if (n.rfind(".partial-", 0) == 0) return true;
  }
  return false;
}

// ---------------------------------------------------------------- integer flags

struct IntFlag {
  std::vector<std::string> command;  // everything but the flag
  std::string flag;
  std::string range;         // as the message prints it
  std::string below, above;  // the first values outside the range ("" if none)
};

TEST(CliFlags, EveryIntegerFlagRefusesBadValuesWithItsNameAndRange) {
  const TempDir dir("arcpilot-cli-flags");
  const std::string out = dir.file("out");
  const std::string u64 = "0..18446744073709551615";
  const std::vector<std::string> eval = {kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--episodes-out", out};
  const std::vector<std::string> sil = {kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--out", out};
  const std::vector<std::string> train = {kCli, "train", "--out", out};
  const std::vector<IntFlag> flags = {
      {eval, "--episodes", "1..1000000", "0", "1000001"},
      {eval, "--seed", u64, "", "18446744073709551616"},
      {eval, "--trajectory-episodes", "0..1000000", "", "1000001"},
      {sil, "--episodes", "1..1000000", "0", "1000001"},
      {sil, "--seed", u64, "", "18446744073709551616"},
      {sil, "--timeout-ms", "1..60000", "0", "60001"},
      {sil, "--trajectory-episodes", "0..1000000", "", "1000001"},
      {train, "--episodes", "1..1000000", "0", "1000001"},
      {train, "--seed", u64, "", "18446744073709551616"},
      {train, "--uavs", "1..64", "0", "65"},
      {train, "--threads", "1..64", "0", "65"},
      {train, "--checkpoint-every", "1..1000000", "0", "1000001"},
      {train, "--track-from", "0..1000000", "", "1000001"},
      {train, "--track-every", "1..1000000", "0", "1000001"},
      {train, "--near-starts", "0..64", "", "65"},
      {{kCli, "blob", "new", "--random", "--out", out}, "--seed", u64, "", "18446744073709551616"},
      {{kCli, "budget", "--image", ""}, "--seed", u64, "", "18446744073709551616"},
      {{kCli, "budget", "--image", ""}, "--ticks", "1..4000", "0", "4001"},
      {{kCli, "budget", "--image", ""}, "--track-ticks", "0..3999", "", "4000"},
      {{kFw, "--bus", "loopback", "--flash", out}, "--status-period-ms", "0..60000", "", "60001"},
  };
  for (const IntFlag& f : flags) {
    std::vector<std::string> bad = {"-5", "18446744073709551616", "1e23", "1.5", "abc", "0x10", "+7", " 7", ""};
    if (!f.below.empty()) bad.push_back(f.below);
    if (!f.above.empty()) bad.push_back(f.above);
    for (const std::string& v : bad) {
      std::vector<std::string> argv = f.command;
      argv.push_back(f.flag);
      argv.push_back(v);
      const Ran r = run(argv);
      const std::string what = f.command[1] + " " + f.flag + " '" + v + "'";
      EXPECT_NE(r.code, 0) << what;
      EXPECT_NE(r.err.find(f.flag + ": must be an integer in " + f.range + ", got '" + v + "'"), std::string::npos)
          << what << "\n"
          << r.err;
      EXPECT_FALSE(fs::exists(out)) << what << " created an output";
    }
  }
}

TEST(CliFlags, IntegersAreDecimalAndTheWholeRangeIsAccepted) {
  const Ran r =
      run({kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--episodes", "2", "--seed", "010", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["seed"], 10u);  // not octal 8
  const Ran m = run({kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--episodes", "1", "--seed",
                     "18446744073709551615", "--json"});
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(nlohmann::json::parse(m.out)["seed"], 18446744073709551615ull);
}

using Refusals = std::vector<std::pair<std::vector<std::string>, std::string>>;

// Each command fails with its message and creates nothing at `out`.
void expect_refused_before_any_work(const Refusals& cases, const std::string& out) {
  for (const auto& [argv, message] : cases) {
    const Ran r = run(argv);
    EXPECT_NE(r.code, 0) << joined(argv);
    EXPECT_NE(r.err.find(message), std::string::npos) << joined(argv) << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << joined(argv) << " created an output";
  }
}

TEST(CliFlags, TrainModeFlagsAreCheckedBeforeAnyWork) {
  const TempDir dir("arcpilot-cli-train-mode");
  const std::string out = dir.file("out");
  const Refusals cases = {
      {{kCli, "train", "--out", out, "--mode", "orbit"}, "unknown --mode 'orbit' (capture, tracking)"},
      {{kCli, "train", "--out", out, "--stay-reward", "5"}, "--stay-reward needs --mode tracking"},
      {{kCli, "train", "--out", out, "--mode", "tracking", "--stay-reward", "x"}, "--stay-reward"},
      {{kCli, "train", "--out", out, "--mode", "tracking", "--stay-reward", "1e7"}, "--stay-reward"},
      {{kCli, "train", "--out", out, "--stay-tangent"}, "--stay-tangent needs --mode tracking"},
      {{kCli, "train", "--out", out, "--track-from", "3"}, "--track-from needs --mode tracking"},
      {{kCli, "train", "--out", out, "--track-every", "2"}, "--track-every needs --mode tracking"},
      {{kCli, "train", "--out", out, "--near-starts", "1"}, "--near-starts needs --mode tracking"},
      {{kCli, "train", "--out", out, "--crash-reward", "-400"}, "--crash-reward needs --mode tracking"},
      {{kCli, "train", "--out", out, "--action-weight", "-0.5"}, "--action-weight needs --mode tracking"},
      {{kCli, "train", "--out", out, "--preset", "track", "--action-weight", "0.5"}, "--action-weight"},
      {{kCli, "train", "--out", out, "--preset", "track", "--episodes", "10", "--track-from", "10"},
       "--track-from 10 leaves no tracking episode of 10"},
      {{kCli, "train", "--out", out, "--preset", "track", "--near-starts", "5"},
       "--near-starts 5 is more than the 4 UAVs of an episode"},
      {{kCli, "train", "--out", out, "--preset", "bogus"}, "unknown --preset 'bogus' (paper, track)"},
  };
  expect_refused_before_any_work(cases, out);
}

// Flags the board cannot honour are refused before QEMU starts, not ignored.
TEST(CliFlags, SilRefusesWhatTheBoardImageCannotFly) {
  const TempDir dir("arcpilot-cli-board");
  const std::string out = dir.file("out");
  const Refusals cases = {
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env1", "--out", out, "--target", "mps2-an386", "--mode",
        "tracking", "--tracker", "policy"},
       "--tracker policy needs the host firmware (--bus): the mps2-an386 image flies the orbit tracker"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env1", "--out", out, "--image", out},
       "--image needs --target mps2-an386"},
  };
  expect_refused_before_any_work(cases, out);
}

TEST(CliFlags, EvalShieldAndPilotFlagsAreCheckedBeforeAnyWork) {
  const TempDir dir("arcpilot-cli-shield");
  const std::string out = dir.file("out");
  const Refusals cases = {
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--trajectories", out, "--shield", "yes"},
       "unknown --shield 'yes' (off, on, map, rays, seen)"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--trajectories", out, "--controller", "orbit"},
       "unknown --controller 'orbit' (policy, rule)"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--out", out, "--controller", "vfh"},
       "--controller must be policy or rule, not vfh"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--out", out, "--pilot", "turn", "--bus",
        "unix:" + dir.file("b.sock")},
       "--pilot turn with --shield on (the default) flies the pilot inside the firmware, which needs --bus loopback "
       "(the in-process firmware); or fly it with --shield off or map"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--out", out, "--target", "mps2-an386", "--shield", "on"},
       "--shield on needs the host firmware (--bus): the mps2-an386 image flies without it"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--trajectories", out, "--pilot", "drunk"},
       "unknown --pilot 'drunk' (policy, turn, flip, nan, random, replay)"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--trajectories", out, "--shield", "map", "--shield-turn",
        "81"},
       "--shield-turn"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--trajectories", out, "--shield", "map",
        "--shield-margin", "-1"},
       "--shield-margin"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--out", out, "--shield", "rays"},
       "--shield must be off, on or map, not rays"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--out", out, "--pilot", "drunk"},
       "--pilot must be firmware, turn, flip, nan, random or replay, not drunk"},
  };
  expect_refused_before_any_work(cases, out);
}

// The map shield reports what it did, and holds a hostile pilot.
TEST(CliFlags, EvalUnderTheMapShieldReportsInterventions) {
  const Ran r = run({kCli, "eval", "--blob", kBlob, "--scenario", "env8", "--episodes", "20", "--seed", "3", "--shield",
                     "map", "--pilot", "flip", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["shield"], "map");
  EXPECT_EQ(j["pilot"], "flip");
  EXPECT_EQ(j["collision_rate"], 0.0);
  EXPECT_GT(j["interventions"].get<std::uint64_t>(), 0u);
  EXPECT_GT(j["intervention_rate"].get<double>(), 0.0);
}

// The rule controller flies alone, and the firmware's shield (on by default)
// counts its overrides; the JSON says who flew.
TEST(CliFlags, EvalFliesTheRuleControllerAndTheFirmwareShield) {
  const Ran rule = run({kCli, "eval", "--blob", kBlob, "--scenario", "env8", "--episodes", "20", "--seed", "3",
                        "--controller", "rule", "--shield", "off", "--json"});
  ASSERT_EQ(rule.code, 0) << rule.err;
  const auto jr = nlohmann::json::parse(rule.out);
  EXPECT_EQ(jr["controller"], "rule");
  EXPECT_EQ(jr["shield"], "off");
  EXPECT_EQ(jr["interventions"], 0u);
  const Ran policy = run({kCli, "eval", "--blob", kBlob, "--scenario", "env8", "--episodes", "20", "--seed", "3",
                          "--shield", "off", "--json"});
  ASSERT_EQ(policy.code, 0) << policy.err;
  const auto jp = nlohmann::json::parse(policy.out);
  EXPECT_EQ(jp["controller"], "policy");
  EXPECT_EQ(jp["shield"], "off");
  EXPECT_NE(jr["mean_steps"], jp["mean_steps"]);  // a different pilot flew
  const TempDir dir("arcpilot-cli-fw-shield");
  const std::string traj = dir.file("traj");
  const Ran shielded = run({kCli, "eval", "--blob", kBlob, "--scenario", "env8", "--episodes", "20", "--seed", "3",
                            "--trajectories", traj, "--trajectory-episodes", "20", "--json"});
  ASSERT_EQ(shielded.code, 0) << shielded.err;
  const auto js = nlohmann::json::parse(shielded.out);
  EXPECT_EQ(js["shield"], "on");
  EXPECT_EQ(js["controller"], "policy");
  EXPECT_GT(js["interventions"].get<std::uint64_t>(), 0u);
  EXPECT_GT(js["intervention_rate"].get<double>(), 0.0);
  EXPECT_FALSE(js.contains("unprotected_starts"));  // the reference monitor's alone
  // The trajectory rows say which ticks were overridden: as many as the JSON counts.
  std::ifstream csv(traj + "/trajectories.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_TRUE(line.ends_with(",outcome,shield")) << line;
  std::uint64_t overridden = 0, passed = 0;
  while (std::getline(csv, line)) {
    overridden += line.ends_with(",override") ? 1u : 0u;
    passed += line.ends_with(",pass") ? 1u : 0u;
  }
  EXPECT_EQ(overridden, js["interventions"].get<std::uint64_t>());
  EXPECT_EQ(overridden + passed, js["ticks"].get<std::uint64_t>());
  // Why, by reason: they add up to the overrides.
  std::uint64_t by_reason = 0;
  for (const auto& [why, n] : js["override_reasons"].items()) by_reason += n.get<std::uint64_t>();
  EXPECT_EQ(by_reason, js["interventions"].get<std::uint64_t>());
  EXPECT_GT(js["override_reasons"]["hold"].get<std::uint64_t>(), 0u);
}

// Over the bus the SIL counts the firmware's Shield frames; they tell what eval
// reads from the controller, reason by reason. The frames of a tick are read
// during the next one, so the run's very last tick is not counted: at most one
// override less, and only if that tick was one.
// A hostile pilot behind the firmware's shield flies inside the in-process
// firmware on the SIL's loopback bus as inside eval's: the same episodes.
TEST(CliFlags, SilFliesAHostilePilotInsideTheFirmwareAsEvalDoes) {
  const std::vector<std::string> common = {"--blob", kBlob, "--scenario", "env8", "--episodes", "20",
                                           "--seed", "3",   "--pilot",    "flip", "--json"};
  std::vector<std::string> e = {kCli, "eval"}, s = {kCli, "sil", "--bus", "loopback", "--quiet"};
  e.insert(e.end(), common.begin(), common.end());
  s.insert(s.end(), common.begin(), common.end());
  const Ran ev = run(e), sv = run(s);
  ASSERT_EQ(ev.code, 0) << ev.err;
  ASSERT_EQ(sv.code, 0) << sv.err;
  const auto je = nlohmann::json::parse(ev.out), js = nlohmann::json::parse(sv.out);
  for (const char* k : {"success_rate", "collision_rate", "timeout_rate", "ticks"}) EXPECT_EQ(js[k], je[k]) << k;
  EXPECT_GT(je["interventions"].get<std::uint64_t>(), 0u);
  EXPECT_LE(je["interventions"].get<std::uint64_t>() - js["interventions"].get<std::uint64_t>(), 1u);
}

TEST(CliFlags, SilCountsTheShieldFramesAsEvalCountsTheController) {
  const std::vector<std::string> common = {"--blob", kBlob,    "--scenario", "env8",  "--episodes",
                                           "20",     "--seed", "3",          "--json"};
  std::vector<std::string> e = {kCli, "eval"}, s = {kCli, "sil", "--bus", "loopback", "--quiet"};
  e.insert(e.end(), common.begin(), common.end());
  s.insert(s.end(), common.begin(), common.end());
  const Ran ev = run(e), sv = run(s);
  ASSERT_EQ(ev.code, 0) << ev.err;
  ASSERT_EQ(sv.code, 0) << sv.err;
  const auto je = nlohmann::json::parse(ev.out), js = nlohmann::json::parse(sv.out);
  EXPECT_EQ(js["shield"], "on");
  EXPECT_EQ(js["success_rate"], je["success_rate"]);
  const auto ne = je["interventions"].get<std::uint64_t>(), ns = js["interventions"].get<std::uint64_t>();
  EXPECT_GT(ne, 0u);
  EXPECT_LE(ns, ne);
  EXPECT_LE(ne - ns, 1u);
  std::uint64_t differ = 0;
  for (const auto& [why, n] : je["override_reasons"].items())
    differ += n.get<std::uint64_t>() - js["override_reasons"][why].get<std::uint64_t>();
  EXPECT_EQ(differ, ne - ns);
}

TEST(CliFlags, EpisodesZeroGetsAHumanRange) {
  const Ran r = run({kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--episodes", "0"});
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err.rfind("--episodes: must be an integer in 1..1000000, got '0'\n", 0), 0u) << r.err;
  EXPECT_LT(r.err.size(), 120u) << r.err;
}

TEST(CliFlags, FirmwareLogLevelIsListedAsText) {
  const Ran h = run({kFw, "--help"});
  EXPECT_EQ(h.code, 0);
  for (const char c : h.out)
    EXPECT_TRUE(c == '\n' || static_cast<unsigned char>(c) >= 0x20) << "control byte in --help";
  EXPECT_NE(h.out.find("--log-level TEXT:{error,warn,info,debug}"), std::string::npos) << h.out;
  const Ran bad = run({kFw, "--bus", "loopback", "--flash", "/nonexistent", "--log-level", "loud"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err.find('\0'), std::string::npos);
  EXPECT_NE(bad.err.find("--log-level: loud not in {error,warn,info,debug}"), std::string::npos) << bad.err;
}

// ---------------------------------------------------------------- file inputs

TEST(CliFiles, ADirectoryGivenAsAnInputSaysWhatItShouldHaveBeen) {
  const TempDir dir("arcpilot-cli-files");
  const std::string d = dir.file("folder");
  fs::create_directory(d);
  const std::string out = dir.file("out.bin");
  struct Case {
    std::vector<std::string> argv;
    std::string kind;
  };
  const std::vector<Case> cases = {
      {{kCli, "eval", "--blob", d, "--scenario", "env7"}, "a weight blob"},
      {{kCli, "sil", "--blob", d, "--scenario", "env7"}, "a weight blob"},
      {{kCli, "blob", "verify", d}, "a weight blob"},
      {{kCli, "blob", "info", d}, "a weight blob"},
      {{kCli, "blob", "quantize", d, "--out", out}, "a weight blob"},
      {{kCli, "blob", "quantize", kBlob, "--calib", d, "--out", out}, "a calibration file"},
      {{kCli, "blob", "flash", "--image", d, "--blob", kBlob, "--out", out}, "an ELF image"},
      {{kCli, "blob", "flash", "--image", d, "--blob", d, "--out", out}, "a weight blob"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", d}, "a scenario file"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", d}, "a scenario file"},
      {{kCli, "scenario", "show", d}, "a scenario file"},
      {{kCli, "budget", "--image", d, "--qemu", ""}, "an ELF image"},
      {{kCli, "budget", "--image", "", "--budgets", d}, "a budgets file"},
      {{kCli, "budget", "--image", "", "--bench-json", d}, "a benchmark JSON file"},
      {{kCli, "budget", "--image", "", "--selftest-log", d}, "a self-test log"},
      {{kFw, "--bus", "loopback", "--flash", d}, "a flash file"},
  };
  for (const Case& c : cases) {
    const Ran r = run(c.argv);
    const std::string what = joined(c.argv);
    EXPECT_NE(r.code, 0) << what;
    EXPECT_NE(r.err.find(d + ": is a directory, not " + c.kind), std::string::npos) << what << "\n" << r.err;
    EXPECT_EQ(r.err.find("basic_filebuf"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << what;
  }
}

// ---------------------------------------------------------------- outputs

TEST(CliOutputs, ABusThatCannotBeOpenedLeavesNoOutput) {
  const TempDir dir("arcpilot-cli-bus");
  const fs::path fresh = dir / "fresh";
  const fs::path used = dir / "used";
  fs::create_directory(used);
  std::ofstream(used / "episodes.jsonl") << "an earlier run\n";
  for (const std::string bus : {"unix:/nonexistent/dir/x.sock", "socketcan:nosuch0"}) {
    for (const fs::path& out : {fresh, used}) {
      const Ran r = run({kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--episodes", "2", "--bus", bus, "--out",
                         out.string(), "--quiet"},
                        dir.path());
      EXPECT_EQ(r.code, 1) << r.err;
      EXPECT_NE(r.err.find("bus " + bus + ": "), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(fresh)) << bus << ": " << joined(list(fresh));
    EXPECT_EQ(list(used), std::vector<std::string>{"episodes.jsonl"}) << bus;
    EXPECT_EQ(read_text(used / "episodes.jsonl"), "an earlier run\n");
  }
}

TEST(CliOutputs, AFailingEvalWritesNothing) {
  const TempDir dir("arcpilot-cli-eval");
  // Valid, but no start can satisfy it: the evaluation fails in its first episode.
  const fs::path scenario = dir / "nostart.toml";
  std::ofstream(scenario) << "format = \"arcpilot-scenario\"\nversion = 1\nname = \"nostart\"\nseed = 1\n"
                             "[arena]\nsize = 500\n[target]\nposition = [250.0, 250.0]\nspeed = 0\nheading = 0\n"
                             "[start]\nmin_clearance = 250\nmin_target_distance = 0\n";
  const fs::path traj = dir / "traj";
  const fs::path eps = dir / "eps.jsonl";
  const Ran r = run({kCli, "eval", "--blob", kBlob, "--scenario", scenario.string(), "--episodes", "3",
                     "--trajectories", traj.string(), "--episodes-out", eps.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no start state satisfies the start rule"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(traj)) << joined(list(traj));
  EXPECT_FALSE(fs::exists(eps));
  EXPECT_EQ(list(dir.path()), std::vector<std::string>{"nostart.toml"});
}

TEST(CliOutputs, ASocketBusRunLeavesNoFileInTheTempDirectory) {
  const TempDir dir("arcpilot-cli-tmp");
  const fs::path tmp = dir / "tmp";
  fs::create_directory(tmp);
  const Ran r = run({kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--episodes", "2", "--bus",
                     "unix:" + dir.file("bus.sock"), "--quiet"},
                    tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(list(tmp), std::vector<std::string>{});
  const fs::path out = dir / "run";
  const Ran o = run({kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--episodes", "2", "--bus",
                     "unix:" + dir.file("bus.sock"), "--out", out.string(), "--no-plots", "--quiet"},
                    tmp);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(list(tmp), std::vector<std::string>{});
  const std::vector<std::string> expected{"bus.log",       "episodes.jsonl", "firmware.log",
                                          "scenario.toml", "summary.json",   "trajectories.csv"};
  EXPECT_EQ(list(out), expected);
}

// SIGINT or SIGTERM in the middle of a socket-bus run: the firmware child is
// stopped, the logs so far are kept under their names, no summary.json claims
// a complete run, and nothing is left in the temp directory or the out folder.
TEST(CliOutputs, ASignalStopsASilRunInOrder) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    const TempDir dir("arcpilot-cli-signal");
    const fs::path tmp = dir / "tmp";
    fs::create_directory(tmp);
    const fs::path out = dir / "run";
    const std::string sock = dir.file("stop.sock");
    const Child c = spawn({kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--episodes", "1000000", "--bus",
                           "unix:" + sock, "--out", out.string(), "--no-plots", "--quiet"},
                          dir, tmp);
    ASSERT_GT(c.pid, 0);
    // Until the first episodes are logged (the firmware is up and flying).
    const bool flying = wait_for(
        [&] {
          for (const auto& n : list(out)) {
            if (n.find("episodes.jsonl") != std::string::npos && fs::file_size(out / n) > 200) return true;
          }
          return false;
        },
        30);
    EXPECT_TRUE(flying) << read_text(c.err);
    kill(c.pid, sig);
    EXPECT_EQ(wait_code(c.pid), 128 + sig) << read_text(c.err);
    const std::string err = read_text(c.err);
    EXPECT_NE(err.find(std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM")), std::string::npos)
        << err;
    EXPECT_NE(err.find("run incomplete"), std::string::npos) << err;
    const std::vector<std::string> kept{"bus.log", "episodes.jsonl", "firmware.log", "scenario.toml",
                                        "trajectories.csv"};
    EXPECT_EQ(list(out), kept);
    EXPECT_GT(fs::file_size(out / "episodes.jsonl"), 0u);
    EXPECT_NE(read_text(out / "firmware.log").find("stopping on SIGTERM"), std::string::npos);
    EXPECT_EQ(list(tmp), std::vector<std::string>{});
    EXPECT_FALSE(process_with_arg(sock)) << "the firmware child outlived the SIL";
    EXPECT_FALSE(fs::exists(sock));
  }
}

// SIGKILL runs no cleanup in the SIL; its firmware child still goes (it gets
// SIGTERM when its parent dies) and no flash copy exists to be left behind.
TEST(CliOutputs, AKilledSilTakesItsFirmwareAlong) {
  const TempDir dir("arcpilot-cli-kill");
  const fs::path tmp = dir / "tmp";
  fs::create_directory(tmp);
  const std::string sock = dir.file("kill.sock");
  const Child c = spawn(
      {kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--episodes", "1000000", "--bus", "unix:" + sock, "--quiet"},
      dir, tmp);
  ASSERT_GT(c.pid, 0);
  EXPECT_TRUE(wait_for([&] { return process_with_arg("--bus unix:" + sock + " --flash"); }, 30));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(c.pid, SIGKILL);
  EXPECT_EQ(wait_code(c.pid), 128 + SIGKILL);
  EXPECT_TRUE(wait_for([&] { return !process_with_arg(sock); }, 5)) << "the firmware child outlived the SIL";
  EXPECT_EQ(list(tmp), std::vector<std::string>{});
}

TEST(CliOutputs, ASignalStopsAnEvalAndNothingIsWritten) {
  const TempDir dir("arcpilot-cli-eval-signal");
  const fs::path traj = dir / "traj";
  const fs::path eps = dir / "eps.jsonl";
  const Child c = spawn({kCli, "eval", "--blob", kBlob, "--scenario", "env8", "--episodes", "1000000", "--trajectories",
                         traj.string(), "--episodes-out", eps.string()},
                        dir);
  ASSERT_GT(c.pid, 0);
  EXPECT_TRUE(wait_for([&] { return has_partial(traj); }, 30));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_code(c.pid), 128 + SIGTERM);
  EXPECT_NE(read_text(c.err).find("interrupted by SIGTERM after"), std::string::npos) << read_text(c.err);
  EXPECT_FALSE(fs::exists(traj)) << joined(list(traj));
  EXPECT_FALSE(fs::exists(eps));
}

TEST(CliOutputs, AStoppedTrainingKeepsItsLogAndNothingElse) {
  const TempDir dir("arcpilot-cli-train");
  const fs::path out = dir / "train";
  const Child c = spawn({kCli, "train", "--out", out.string(), "--episodes", "100000", "--quiet"}, dir);
  ASSERT_GT(c.pid, 0);
  EXPECT_TRUE(wait_for([&] { return has_partial(out); }, 30));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(c.pid, SIGTERM);
  EXPECT_EQ(wait_code(c.pid), 128 + SIGTERM);
  EXPECT_NE(read_text(c.err).find("interrupted by SIGTERM"), std::string::npos) << read_text(c.err);
  const auto names = list(out);
  EXPECT_FALSE(has_partial(out)) << joined(names);
  EXPECT_NE(std::find(names.begin(), names.end(), "training.csv"), names.end()) << joined(names);
  EXPECT_EQ(std::find(names.begin(), names.end(), "policy-f32.bin"), names.end()) << joined(names);
  EXPECT_EQ(read_text(out / "training.csv").rfind("episode,family,", 0), 0u);
}

TEST(CliOutputs, OutputsThatCannotBeWrittenAreRefusedBeforeAnyWork) {
  const TempDir dir("arcpilot-cli-outs");
  const std::string file = dir.file("a-file");
  std::ofstream(file) << "x";
  const std::string nodir = dir.file("no/such/dir/x.bin");
  struct Case {
    std::vector<std::string> argv;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--out", file}, file + ": exists and is not a folder"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--trajectories", file},
       file + ": exists and is not a folder"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--episodes-out", dir.path().string()},
       dir.path().string() + ": is a directory, not a file to write"},
      {{kCli, "eval", "--blob", kBlob, "--scenario", "env7", "--episodes-out", nodir}, "does not exist"},
      {{kCli, "train", "--out", file, "--episodes", "1"}, file + ": exists and is not a folder"},
      {{kCli, "blob", "new", "--random", "--out", dir.path().string()},
       dir.path().string() + ": is a directory, not a file to write"},
      {{kCli, "blob", "new", "--random", "--out", nodir}, "does not exist"},
      {{kCli, "scenario", "show", "env2", "--png", nodir}, "does not exist"},
      {{kCli, "sil", "--blob", kBlob, "--scenario", "env7", "--bus", "unix:" + dir.file("b.sock"), "--fw",
        dir.path().string()},
       dir.path().string() + ": is a directory, not the arcpilot-fw binary"},
  };
  for (const Case& c : cases) {
    const Ran r = run(c.argv);
    EXPECT_NE(r.code, 0) << joined(c.argv);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << joined(c.argv) << "\n" << r.err;
    EXPECT_EQ(r.out, "") << joined(c.argv);
  }
  EXPECT_EQ(list(dir.path()), std::vector<std::string>{"a-file"});
}

// ---------------------------------------------------------------- scenario round trip

// The scenario.toml that eval and sil write back loads to the same layout and
// plots, whatever printable text the name holds.
TEST(CliScenario, TheLayoutARunWritesBackLoadsAndPlots) {
  const TempDir dir("arcpilot-cli-scenario");
  const fs::path scenario = dir / "named.toml";
  std::string text = read_text(std::string(ARCPILOT_SOURCE_DIR) + "/sil/scenarios/env7.toml");
  text.replace(text.find("name = \"env7\""), 13, "name = \"q \\\"x\\\" $\\\\frac{$ ü 'y'\"");
  std::ofstream(scenario) << text;
  const Ran shown = run({kCli, "scenario", "show", scenario.string(), "--json"});
  ASSERT_EQ(shown.code, 0) << shown.err;
  const auto original = nlohmann::json::parse(shown.out);
  EXPECT_EQ(original["name"], "q \"x\" $\\frac{$ ü 'y'");

  const fs::path traj = dir / "traj";
  const Ran e = run({kCli, "eval", "--blob", kBlob, "--scenario", scenario.string(), "--episodes", "2",
                     "--trajectories", traj.string()});
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(e.err, "") << "plots or the written scenario failed";
  const fs::path sil_out = dir / "sil";
  const Ran s = run({kCli, "sil", "--blob", kBlob, "--scenario", scenario.string(), "--episodes", "2", "--out",
                     sil_out.string(), "--quiet"});
  ASSERT_EQ(s.code, 0) << s.err;
  for (const fs::path& d : {traj, sil_out}) {
    const Ran back = run({kCli, "scenario", "show", (d / "scenario.toml").string(), "--json"});
    ASSERT_EQ(back.code, 0) << back.err;
    EXPECT_EQ(nlohmann::json::parse(back.out), original) << d;
    EXPECT_GT(fs::file_size(d / "trajectories.png"), 10000u) << d;
    EXPECT_GT(fs::file_size(d / "tracking.png"), 10000u) << d;
  }
  // A control character is refused where it was written, with its line.
  text.replace(text.find("name = \""), 8, "name = \"\\b");
  std::ofstream(scenario) << text;
  const Ran bad =
      run({kCli, "eval", "--blob", kBlob, "--scenario", scenario.string(), "--trajectories", (dir / "traj2").string()});
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find(scenario.string() + ":3: name must not contain control characters (U+0008 at byte 1)"),
            std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(dir / "traj2"));
}

// ---------------------------------------------------------------- blob subcommands

TEST(CliBlob, InfoPrintsTheHeaderTheVerifierChecked) {
  const Ran v = run({kCli, "blob", "verify", kBlob});
  ASSERT_EQ(v.code, 0) << v.err;
  const Ran j = run({kCli, "blob", "info", kBlob, "--json"});
  ASSERT_EQ(j.code, 0) << j.err;
  const auto info = nlohmann::json::parse(j.out);
  EXPECT_EQ(info["number_type"], "f32");
  EXPECT_EQ(info["algorithm"], "arc");
  EXPECT_EQ(info["total_size"].get<std::uint64_t>(), fs::file_size(kBlob));
  const std::string crc = info["crc32"];
  EXPECT_NE(v.out.find("crc32 " + crc), std::string::npos) << v.out;
  EXPECT_GT(info["params"]["speed_mps"].get<double>(), 0.0);
  EXPECT_TRUE(info["q_formats"]["weights"].is_object());
  // The text form lists the same keys, one per line.
  const Ran t = run({kCli, "blob", "info", kBlob});
  ASSERT_EQ(t.code, 0) << t.err;
  for (const auto& [k, value] : info.items()) EXPECT_NE(t.out.find(k), std::string::npos) << k;
}

TEST(CliBlob, QuantizeReadsCalibrationWindowsAndNamesTheLineOfABadOne) {
  const TempDir dir("arcpilot-cli-calib");
  const fs::path calib = dir / "calib.txt", out = dir / "fixed.bin";
  std::string window;
  for (int k = 0; k < 60; ++k) window += (k ? (k % 2 ? ", " : " ") : "") + std::to_string(0.01 * k);
  std::ofstream(calib) << "# two windows\n\n" << window << "\n" << window << "\n";
  const Ran ok = run({kCli, "blob", "quantize", kBlob, "--calib", calib.string(), "--out", out.string()});
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("2 calibration windows"), std::string::npos) << ok.out;
  const Ran v = run({kCli, "blob", "verify", out.string()});
  EXPECT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("fixed"), std::string::npos) << v.out;
  // A fixed blob is not quantized again.
  const Ran again = run({kCli, "blob", "quantize", out.string(), "--out", (dir / "again.bin").string()});
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("not an f32 blob"), std::string::npos) << again.err;

  struct Bad {
    std::string line3, message;
  };
  for (const Bad& b :
       {Bad{"1 2 3", ":3: expected 60 values, got 3"}, Bad{window + " x", ":3: not a finite number: 'x'"},
        Bad{"nan" + window.substr(window.find(',')), ":3: not a finite number: 'nan'"},
        Bad{"1e999" + window.substr(window.find(',')), ":3: not a finite number: '1e999'"}}) {
    const fs::path bad = dir / "bad.txt", none = dir / "none.bin";
    std::ofstream(bad) << "# header\n" << window << "\n" << b.line3 << "\n";
    const Ran r = run({kCli, "blob", "quantize", kBlob, "--calib", bad.string(), "--out", none.string()});
    EXPECT_EQ(r.code, 2) << b.line3;
    EXPECT_NE(r.err.find(bad.string() + b.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(none));
  }
}

// The shipped blobs are format v1: they fly the shield defaults, and `blob shield`
// writes them as v2 with other margins, which info reports and eval flies.
TEST(CliBlob, ShieldWritesAVersion2BlobWithItsParameters) {
  const TempDir dir("arcpilot-cli-blob-shield");
  const Ran v1 = run({kCli, "blob", "info", kBlob, "--json"});
  ASSERT_EQ(v1.code, 0) << v1.err;
  const auto i1 = nlohmann::json::parse(v1.out);
  EXPECT_EQ(i1["format_version"], 1);
  EXPECT_EQ(i1["params"]["shield_chord_clear_m"], 5.0);
  EXPECT_EQ(i1["params"]["shield_hold_steps"], 20);
  const std::string out = dir.file("v2.bin");
  const Ran w = run({kCli, "blob", "shield", kBlob, "--out", out, "--chord-clear", "7.5", "--hold", "4"});
  ASSERT_EQ(w.code, 0) << w.err;
  const auto i2 = nlohmann::json::parse(run({kCli, "blob", "info", out, "--json"}).out);
  EXPECT_EQ(i2["format_version"], 2);
  EXPECT_EQ(i2["params"]["shield_chord_clear_m"], 7.5);
  EXPECT_EQ(i2["params"]["shield_orbit_clear_m"], 5.0);  // not given: as the input had it
  EXPECT_EQ(i2["params"]["shield_lookahead_ticks"], 20);
  EXPECT_EQ(i2["params"]["shield_hold_steps"], 4);
  EXPECT_EQ(i2["policy_params"], i1["policy_params"]);
  // Other margins fly other flights (the same starts, seed 3).
  const auto flown = [](const std::string& blob) {
    const Ran r =
        run({kCli, "eval", "--blob", blob, "--scenario", "env8", "--episodes", "20", "--seed", "3", "--json"});
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  EXPECT_NE(flown(kBlob)["interventions"], flown(out)["interventions"]);
  // Out of range: a specific message, nothing written.
  const std::string none = dir.file("none.bin");
  for (const auto& [flag, value] : {std::pair{"--lookahead", "21"}, std::pair{"--chord-clear", "-1"},
                                    std::pair{"--orbit-clear", "nan"}, std::pair{"--hold", "1001"}}) {
    const Ran r = run({kCli, "blob", "shield", kBlob, "--out", none, flag, value});
    EXPECT_EQ(r.code, 2) << flag << " " << value;
    EXPECT_NE(r.err.find("shield parameter out of range"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(none));
  }
}

}  // namespace
