// The vcan runner seen from the host: can-utils on real vcan0 (the smoke test), and the
// runner's contract (files in, exit code, separate streams, working directory, timeout,
// bad input).
#include <stdlib.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "run_capture.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using arcpilot::test::Captured;
using arcpilot::test::read_file;
using arcpilot::test::run_capture;

constexpr int kRunnerTimeout = 124;
constexpr int kRunnerFailure = 125;
constexpr int kRunnerSkip = 77;

fs::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::path(ARCPILOT_VCAN_SCRATCH) / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Captured run_runner(const std::vector<std::string>& options, const std::vector<std::string>& command,
                    const fs::path& scratch) {
  std::vector<std::string> argv{ARCPILOT_PYTHON, ARCPILOT_VCAN_RUNNER, "--skip-if-no-qemu"};
  argv.insert(argv.end(), options.begin(), options.end());
  argv.emplace_back("--");
  argv.insert(argv.end(), command.begin(), command.end());
  return run_capture(argv, scratch / "runner");
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool any_line_matches(const std::string& text, const std::regex& pattern) {
  for (const auto& line : lines_of(text)) {
    if (std::regex_match(line, pattern)) return true;
  }
  return false;
}

// candump records in the background; cansend sends one frame once candump's receiver
// is registered on vcan0 (visible in /proc/net/can/rcvlist_all); log2asc reads the log.
constexpr const char* kSmokeScript = R"sh(set -e
log="$1"
receivers() { grep -cE '^ +vcan0 +[0-9A-Fa-f]' /proc/net/can/rcvlist_all || true; }
before=$(receivers)
candump -L -n 1 vcan0 > "$log" &
dump=$!
tries=0
while [ "$(receivers)" -le "$before" ]; do
  tries=$((tries + 1))
  if [ "$tries" -gt 400 ]; then echo "candump never registered on vcan0" >&2; exit 1; fi
  sleep 0.05
done
cansend vcan0 123#DEADBEEF
wait "$dump"
log2asc -I "$log" vcan0
)sh";

TEST(VcanSmoke, CandumpRecordsTheFrameCansendSendsAndLog2ascReadsTheLog) {
  const fs::path scratch = scratch_dir();
  const fs::path out = scratch / "out";
  const fs::path log = out / "bus.log";
  const Captured r =
      run_runner({"--timeout", "120", "--out", out.string()}, {"sh", "-c", kSmokeScript, "sh", log.string()}, scratch);
  if (r.exit_code == kRunnerSkip) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.exit_code, 0) << "stdout:\n" << r.out << "stderr:\n" << r.err;

  // The log came back to the host through the --out share, in candump -L format.
  const auto log_lines = lines_of(read_file(log));
  ASSERT_EQ(log_lines.size(), 1u) << read_file(log);
  EXPECT_TRUE(std::regex_match(log_lines[0], std::regex(R"(\(\d+\.\d{6}\) vcan0 123#DEADBEEF)"))) << log_lines[0];

  // log2asc turned it into an ASC line: channel 1, ID 123, received, 4 data bytes.
  EXPECT_TRUE(any_line_matches(r.out, std::regex(R"(\s*\d+\.\d+ 1\s+123\s+Rx\s+d 4 DE AD BE EF\s*)"))) << r.out;
  EXPECT_TRUE(any_line_matches(r.out, std::regex(R"(base hex\s+timestamps absolute)"))) << r.out;
}

TEST(Runner, CopiesFilesInReturnsTheExitCodeAndKeepsStreamsApart) {
  const fs::path scratch = scratch_dir();
  const fs::path cwd = scratch / "work dir";
  fs::create_directories(cwd);
  // One folder from the build tree, one under /tmp (the guest's /tmp must show it).
  const fs::path data = scratch / "data";
  fs::create_directories(data / "sub");
  std::ofstream(data / "sub" / "a.txt") << "from-build\n";
  const arcpilot::test::TempDir tmp_dir("arcpilot-vcan-test", "/tmp");
  const fs::path& tmp = tmp_dir.path();
  std::ofstream(tmp / "b.txt") << "from-tmp\n";

  const Captured r =
      run_runner({"--timeout", "120", "--cwd", cwd.string(), "--add", data.string(), "--add", data.string() + ":copy",
                  "--add", (tmp / "b.txt").string()},
                 {"sh", "-c", "pwd; cat \"$1\"/sub/a.txt copy/sub/a.txt \"$2\"; echo to-stderr >&2; exit 7", "sh",
                  data.string(), (tmp / "b.txt").string()},
                 scratch);
  if (r.exit_code == kRunnerSkip) GTEST_SKIP() << r.err;
  EXPECT_EQ(r.exit_code, 7) << r.err;
  EXPECT_EQ(r.out, cwd.string() + "\nfrom-build\nfrom-build\nfrom-tmp\n");
  EXPECT_EQ(r.err, "to-stderr\n");
}

TEST(Runner, StopsACommandThatOutlivesTheTimeoutWithItsOwnCode) {
  const fs::path scratch = scratch_dir();
  const Captured r = run_runner({"--timeout", "12"}, {"sleep", "600"}, scratch);
  if (r.exit_code == kRunnerSkip) GTEST_SKIP() << r.err;
  EXPECT_EQ(r.exit_code, kRunnerTimeout) << r.err;
  EXPECT_NE(r.err.find("timed out after 12 s"), std::string::npos) << r.err;
}

TEST(Runner, RejectsAMissingFileBeforeStartingAnything) {
  const fs::path scratch = scratch_dir();
  const fs::path missing = scratch / "no-such-file";
  const Captured r = run_runner({"--add", missing.string()}, {"true"}, scratch);
  EXPECT_EQ(r.exit_code, kRunnerFailure) << r.err;
  EXPECT_NE(r.err.find("no such file or directory: " + missing.string()), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// A serial socket that nobody listens on (a plain file, then a missing path) is
// refused before QEMU starts, naming the path; with --host it is a usage error.
TEST(Runner, RejectsASerialSocketWithoutAServer) {
  const fs::path scratch = scratch_dir();
  const fs::path plain = scratch / "not-a-socket";
  std::ofstream(plain) << "x";
  for (const fs::path& p : {plain, scratch / "no-such-socket"}) {
    const Captured r = run_runner({"--serial-socket", p.string()}, {"true"}, scratch);
    EXPECT_EQ(r.exit_code, kRunnerFailure) << r.err;
    EXPECT_NE(r.err.find("--serial-socket " + p.string() + ": no socket listens there"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const Captured h = run_runner({"--host", "--serial-socket", plain.string()}, {"true"}, scratch);
  EXPECT_NE(h.exit_code, 0);
  EXPECT_NE(h.err.find("--serial-socket needs the VM"), std::string::npos) << h.err;
}

}  // namespace
