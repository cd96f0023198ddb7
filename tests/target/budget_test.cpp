// The budget checker's and self-test parser's handling of their inputs: each bad
// input gets its own error, good input gives exact figures.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "arcpilot/target/budget.hpp"
#include "arcpilot/target/qemu_run.hpp"
#include "arcpilot/target/selftest_log.hpp"
#include "arcpilot/tools/elf_image.hpp"
#include "arcpilot/tools/error.hpp"
#include "support/temp_dir.hpp"

namespace arcpilot::target {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::ThrowsMessage;
using tools::ElfImage;

// One scratch folder for the file's tests, removed when the test program ends.
const test::TempDir& scratch() {
  static const test::TempDir dir("arcpilot-budget-test");
  return dir;
}

fs::path write_temp(const std::string& name, const std::string& text) {
  const auto p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(SelftestLogTest, ParsesEveryLineKind) {
  const std::string text =
      "ARCPILOT 0.1.0 mps2-an386\n"
      "BOOT blob=ok crc=deadbeef state=STANDBY\n"
      "SELFTEST records=3\n"
      "T 1 3f800000 bf000000 2 0010\n"
      "R 2\n"
      "T 3 00000000 00000000 3 0004\n"
      "CYCLES steps=2 total=100 max=60\n"
      "STACK used=512 size=4096\n"
      "[warn] something\n";
  const SelftestLog log = parse_selftest_log(text);
  EXPECT_EQ(log.boot_blob, "ok");
  EXPECT_EQ(log.boot_crc, 0xdeadbeefu);
  EXPECT_EQ(log.boot_state, "STANDBY");
  ASSERT_EQ(log.ticks.size(), 2u);
  EXPECT_EQ(log.ticks[0].a_n_bits, 0x3f800000u);
  EXPECT_EQ(log.ticks[0].a_lat_bits, 0xbf000000u);
  EXPECT_EQ(log.ticks[0].faults, 0x10u);
  EXPECT_EQ(log.ticks[1].mode, 3u);
  EXPECT_EQ(log.rearms, std::vector<std::uint32_t>{2});
  EXPECT_EQ(*log.max_cycles, 60u);
  EXPECT_EQ(*log.stack_used, 512u);
  ASSERT_EQ(log.other.size(), 1u);

  const SelftestFigures f = selftest_figures(log);
  EXPECT_DOUBLE_EQ(f.max_step_instructions, 60 * kInstructionsPerSysTickCount);
  EXPECT_DOUBLE_EQ(f.mean_step_instructions, 50 * kInstructionsPerSysTickCount);
}

TEST(SelftestLogTest, MalformedLineIsNamedWithItsNumber) {
  EXPECT_THAT([] { (void)parse_selftest_log("ARCPILOT x\nT 1 zz 0 2 0\n"); },
              ThrowsMessage<tools::Error>(HasSubstr("line 2")));
  EXPECT_THAT([] { (void)parse_selftest_log("BOOT blob=ok crc=0 state=BOOT\n"); },
              ThrowsMessage<tools::Error>(HasSubstr("no ARCPILOT banner")));
}

TEST(SelftestLogTest, FiguresNeedTheCyclesAndStackLines) {
  const SelftestLog log = parse_selftest_log("ARCPILOT x\n");
  EXPECT_THAT([&] { (void)selftest_figures(log); }, ThrowsMessage<tools::Error>(HasSubstr("CYCLES")));
}

TEST(BudgetFileTest, TheShippedFileDeclaresEverySpecBudget) {
  const BudgetFile b = load_budgets(ARCPILOT_BUDGETS_FILE);
  EXPECT_EQ(b.target_clock_hz, 168e6);
  for (const char* id :
       {"host.control_step.f32", "host.control_step.fixed", "m4.flash.f32", "m4.flash.fixed", "m4.static_ram",
        "m4.stack", "m4.heap", "m4.control_step", "m4.step_instructions.f32", "m4.step_instructions.fixed",
        "trainer.updates_per_s", "trainer.arc_300_episodes", "sil.ode_loopback", "sil.socket_process"})
    EXPECT_NE(b.find(id), nullptr) << id;
  EXPECT_EQ(*b.find("m4.flash.f32")->max, 256);
  EXPECT_EQ(*b.find("m4.flash.fixed")->max, 160);
  EXPECT_EQ(*b.find("m4.heap")->max, 0);
  EXPECT_EQ(*b.find("m4.step_instructions.f32")->max, 130000);
  EXPECT_EQ(*b.find("m4.step_instructions.fixed")->max, 80000);
  EXPECT_EQ(*b.find("sil.ode_loopback")->min, 2000);
}

TEST(BudgetFileTest, BadFilesAreRejectedWithTheReason) {
  const auto rejects = [](const fs::path& p, const char* why) {
    EXPECT_THAT([&] { (void)load_budgets(p); }, ThrowsMessage<tools::Error>(HasSubstr(why))) << p;
  };
  rejects("/nonexistent/budgets.json", "cannot open");
  const auto dup = write_temp("dup.json",
                              R"({"format":"arcpilot-budgets","version":1,"target_clock_hz":1,"budgets":[
      {"id":"a","what":"x","unit":"s","max":1},{"id":"a","what":"y","unit":"s","max":2}]})");
  rejects(dup, "declared twice");
  const auto nolimit = write_temp("nolimit.json",
                                  R"({"format":"arcpilot-budgets","version":1,"target_clock_hz":1,"budgets":[
      {"id":"a","what":"x","unit":"s"}]})");
  rejects(nolimit, "neither max nor min");
  const auto wrong = write_temp("wrong.json", R"({"format":"other","version":1})");
  rejects(wrong, "not an arcpilot-budgets");
  for (const auto& p : {dup, nolimit, wrong}) fs::remove(p);
}

TEST(BenchmarkJsonTest, PrefersTheMedianAndConvertsUnits) {
  const auto p = write_temp("bench.json", R"({"benchmarks":[
    {"name":"ControlStep/f32","run_name":"ControlStep/f32","run_type":"iteration","cpu_time":2100,"time_unit":"ns"},
    {"name":"ControlStep/f32_median","run_name":"ControlStep/f32","run_type":"aggregate","aggregate_name":"median","cpu_time":2000,"time_unit":"ns"},
    {"name":"ControlStep/fixed","run_type":"iteration","cpu_time":4.5,"time_unit":"us"}]})");
  const std::map<std::string, double> us = read_benchmark_json(p);
  EXPECT_DOUBLE_EQ(us.at("ControlStep/f32"), 2.0);
  EXPECT_DOUBLE_EQ(us.at("ControlStep/fixed"), 4.5);
  const auto bad = write_temp("bad.json", R"({"benchmarks":[{"name":"x","cpu_time":1,"time_unit":"fortnight"}]})");
  EXPECT_THAT([&] { (void)read_benchmark_json(bad); }, ThrowsMessage<tools::Error>(HasSubstr("fortnight")));
  fs::remove(p);
  fs::remove(bad);
}

// Throughput budgets read a benchmark's user counter; the median aggregate wins.
TEST(BudgetTest, BenchmarkCountersAreReadPerRun) {
  const auto p = write_temp("counters.json", R"({"benchmarks":[
    {"name":"Update/arc","run_name":"Update/arc","run_type":"iteration","cpu_time":450,"time_unit":"us","updates_per_s":2100.5},
    {"name":"SilTicks/ode_loopback/real_time","run_name":"SilTicks/ode_loopback/real_time","run_type":"iteration","iterations":3,"cpu_time":80,"time_unit":"ms","ticks_per_second":15000},
    {"name":"SilTicks/ode_loopback/real_time_median","run_name":"SilTicks/ode_loopback/real_time","run_type":"aggregate","aggregate_name":"median","cpu_time":81,"time_unit":"ms","ticks_per_second":16000},
    {"name":"SilTicks/ode_loopback/real_time_stddev","run_name":"SilTicks/ode_loopback/real_time","run_type":"aggregate","aggregate_name":"stddev","cpu_time":1,"time_unit":"ms","ticks_per_second":10}]})");
  const std::map<std::string, double> c = read_benchmark_counters(p);
  EXPECT_DOUBLE_EQ(c.at("Update/arc/updates_per_s"), 2100.5);
  EXPECT_DOUBLE_EQ(c.at("SilTicks/ode_loopback/real_time/ticks_per_second"), 16000);
  EXPECT_FALSE(c.contains("Update/arc/cpu_time"));
  EXPECT_FALSE(c.contains("SilTicks/ode_loopback/real_time/iterations"));
  const auto bad = write_temp("bad-counters.json", "{not json");
  EXPECT_THROW((void)read_benchmark_counters(bad), tools::Error);
  fs::remove(p);
  fs::remove(bad);
}

TEST(ElfImageTest, RejectsWhatIsNotAnArmElf) {
  const auto text = write_temp("notelf", "hello");
  EXPECT_THAT([&] { (void)ElfImage::load(text); }, ThrowsMessage<tools::Error>(HasSubstr("not an ELF")));
  // The host's own test binary: an ELF, but not ARM and not 32-bit.
  EXPECT_THAT([] { (void)ElfImage::load("/proc/self/exe"); }, ThrowsMessage<tools::Error>(HasSubstr("32-bit")));
  fs::remove(text);
}

}  // namespace
}  // namespace arcpilot::target
