// Runs the real `arcpilot scenario` subcommands (integration).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/temp_dir.hpp"

namespace {

struct CliRun {
  int code;
  std::string out;
};

CliRun run_tool(const std::string& tool, const std::string& args) {
  const std::string cmd = tool + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

CliRun run(const std::string& args) { return run_tool(ARCPILOT_CLI, args); }

TEST(ScenarioCli, ShowJsonCoverage) {
  const CliRun r7 = run("scenario show env7 --json");
  ASSERT_EQ(r7.code, 0) << r7.out;
  const auto j7 = nlohmann::json::parse(r7.out);
  EXPECT_EQ(j7["name"], "env7");
  EXPECT_GE(j7["coverage"].get<double>(), 0.06);
  EXPECT_LE(j7["coverage"].get<double>(), 0.10);
  EXPECT_GE(j7["obstacles"].get<int>(), 8);
  EXPECT_DOUBLE_EQ(j7["target"]["x"].get<double>(), 250);
  EXPECT_DOUBLE_EQ(j7["target"]["y"].get<double>(), 250);
  EXPECT_DOUBLE_EQ(j7["target"]["speed"].get<double>(), 0);
  const auto j8 = nlohmann::json::parse(run("scenario show env8 --json").out);
  EXPECT_GE(j8["coverage"].get<double>(), 0.18);
  EXPECT_LE(j8["coverage"].get<double>(), 0.27);
  const auto j4 = nlohmann::json::parse(run("scenario show env4 --json").out);
  EXPECT_DOUBLE_EQ(j4["target"]["speed"].get<double>(), 0.8);
}

TEST(ScenarioCli, BadFileIsOneClearLine) {
  const arcpilot::test::TempDir dir("arcpilot-cli-bad");
  const auto path = dir / "bad.toml";
  std::ofstream(path) << "format = \"arcpilot-scenario\"\nversion = 3\n";
  const CliRun r = run("scenario show " + path.string() + " --json");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.out, "arcpilot scenario: " + path.string() + ":2: unsupported version 3 (this build reads version 1)\n");
  const CliRun u = run("scenario show no-such-env");
  EXPECT_NE(u.code, 0);
  EXPECT_EQ(u.out.rfind("arcpilot scenario: no-such-env: no such scenario file", 0), 0u) << u.out;
}

TEST(ScenarioCli, ListAndPng) {
  const CliRun l = run("scenario list");
  ASSERT_EQ(l.code, 0) << l.out;
  for (int i = 1; i <= 8; ++i) EXPECT_NE(l.out.find("env" + std::to_string(i) + " "), std::string::npos);
  const arcpilot::test::TempDir dir("arcpilot-cli-png");
  const auto png = dir / "env2.png";
  const CliRun r = run("scenario show env2 --png " + png.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  // Only the PNG: no temporary JSON or half-drawn image beside it.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"env2.png"});
}

// A number out of its range is the file's line, not undefined behaviour and a
// std::bad_alloc later (an arena of 1e308 m used to reach an int conversion of inf).
TEST(ScenarioCli, OutOfRangeNumbersAreALineError) {
  const arcpilot::test::TempDir dir("arcpilot-cli-range");
  const auto path = dir / "huge.toml";
  std::ofstream(path) << "format = \"arcpilot-scenario\"\nversion = 1\nname = \"huge\"\nseed = 1\n\n[arena]\n"
                         "size = 1e308\n\n[target]\nposition = [300.0, 300.0]\nspeed = 0.0\nheading = 0.0\n\n"
                         "[start]\nmin_clearance = 10.0\nmin_target_distance = 100.0\n";
  for (const std::string& cmd :
       {std::string("scenario show "), "scenario render --out " + (dir / "png").string() + " "}) {
    const CliRun r = run(cmd + path.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_EQ(r.out, "arcpilot scenario: " + path.string() + ":7: arena size must be in [50, 1000] m (got 1e+308)\n");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "png"));
}

// arcpilot-make-envs writes the shipped scenarios byte for byte, and its flags are flags.
TEST(MakeEnvs, WritesTheShippedScenariosAndHelpIsNotAFolder) {
  const arcpilot::test::TempDir dir("arcpilot-make-envs");
  const CliRun h = run_tool(ARCPILOT_MAKE_ENVS, "--help");
  EXPECT_EQ(h.code, 0) << h.out;
  EXPECT_NE(h.out.find("usage:"), std::string::npos) << h.out;
  EXPECT_FALSE(std::filesystem::exists("--help"));
  const CliRun b = run_tool(ARCPILOT_MAKE_ENVS, "--bogus");
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.out.find("unknown option '--bogus'"), std::string::npos) << b.out;
  const CliRun m = run_tool(ARCPILOT_MAKE_ENVS, (dir.path() / "missing").string());
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.out.find("is not a folder"), std::string::npos) << m.out;
  const CliRun w = run_tool(ARCPILOT_MAKE_ENVS, dir.path().string());
  ASSERT_EQ(w.code, 0) << w.out;
  for (int i = 1; i <= 8; ++i) {
    const std::string name = "env" + std::to_string(i) + ".toml";
    const auto slurp = [](const std::filesystem::path& p) {
      std::ifstream f(p, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(f), {});
    };
    EXPECT_EQ(slurp(dir.path() / name), slurp(std::filesystem::path(ARCPILOT_SOURCE_DIR) / "sil/scenarios" / name))
        << name;
  }
}

}  // namespace
