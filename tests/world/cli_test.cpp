// Runs the real `arcpilot scenario` subcommands (integration).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct CliRun {
  int code;
  std::string out;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(ARCPILOT_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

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
  const auto path = std::filesystem::temp_directory_path() / ("arcpilot-cli-bad-" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << "format = \"arcpilot-scenario\"\nversion = 3\n";
  const CliRun r = run("scenario show " + path.string() + " --json");
  std::filesystem::remove(path);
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
  const auto png = std::filesystem::temp_directory_path() / ("arcpilot-cli-" + std::to_string(getpid()) + ".png");
  const CliRun r = run("scenario show env2 --png " + png.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  std::filesystem::remove(png);
}

}  // namespace
