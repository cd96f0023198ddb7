// The Cortex-M4F image under qemu-system-arm against the host's own Controller:
// the same golden sensor sequence through both, bit-exact in both number types
// (the f32 kernels fix every rounding, kernels/scalar_f32.hpp); blobs swapped in by
// patching the image, a corrupt blob never arms.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "arcpilot/cli/budget_cmd.hpp"
#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/target/budget.hpp"
#include "arcpilot/target/golden_writer.hpp"
#include "arcpilot/target/qemu_run.hpp"
#include "arcpilot/target/selftest_log.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/elf_image.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/image_flash.hpp"
#include "support/temp_dir.hpp"

namespace arcpilot::target {
namespace {

namespace fs = std::filesystem;
using fw::NumberType;
using testing::HasSubstr;
using testing::ThrowsMessage;
using tools::ElfImage;

constexpr std::size_t kTicks = 300;
constexpr std::size_t kTrackTicks = 200;  // the capture and orbit after them (TRACK)

// A scratch directory per test, removed afterwards.
class TargetTest : public ::testing::Test {
 public:
  fs::path path(const std::string& name) const { return dir_ / name; }

  // Image with `blob` flashed (validated) and `golden` patched in.
  fs::path flashed(const std::string& name, const std::vector<std::uint8_t>& blob,
                   const std::vector<std::uint8_t>& golden, const fs::path& base = ARCPILOT_TARGET_IMAGE) {
    const auto out = path(name);
    EXPECT_NO_THROW(tools::flash_blob_into_image(base, blob, out));
    EXPECT_NO_THROW(tools::patch_image_section(out, ".golden", "__golden_window_size", golden, out));
    return out;
  }

  SelftestLog run(const fs::path& elf, int expected_exit) {
    QemuOptions opt;
    opt.qemu = ARCPILOT_QEMU;
    QemuResult r;
    EXPECT_NO_THROW(r = run_image(elf, opt));
    EXPECT_EQ(r.exit_code, expected_exit) << r.output << r.diagnostics;
    SelftestLog log;
    EXPECT_NO_THROW(log = parse_selftest_log(r.output)) << r.output;
    return log;
  }

 private:
  test::TempDir dir_{"arcpilot-target"};
};

// How often the host Controller was in TRACK, and the orbit tracker flew.
struct TrackCounts {
  std::size_t track = 0, tracker_flew = 0, escaped = 0, arc = 0;
};

// The host Controller over the same records: what the image must print.
std::vector<TickLine> expected_lines(const std::vector<std::uint8_t>& blob, const std::vector<GoldenRecord>& recs,
                                     TrackCounts* counts = nullptr) {
  const auto controller = std::make_unique<fw::Controller>();  // large: off the stack
  auto& c = *controller;
  EXPECT_EQ(c.init(blob), fw::BlobError::kOk);
  std::vector<TickLine> out;
  for (const auto& r : recs) {
    if (r.kind == golden::Kind::kRearm) {
      c.reset_episode();
      continue;
    }
    const auto cmd = r.kind == golden::Kind::kFresh ? c.step(r.set) : c.step_stale(r.set.tick);
    if (counts != nullptr && r.kind == golden::Kind::kFresh && c.status().flight_mode == fw::FlightMode::kTrack) {
      ++counts->track;
      counts->tracker_flew += c.status().tracker_flew ? 1u : 0u;
      counts->escaped += c.status().track_escaped ? 1u : 0u;
      counts->arc += c.orbit().arc_model() ? 1u : 0u;
    }
    out.push_back({cmd.tick, std::bit_cast<std::uint32_t>(c.status().last_action),
                   std::bit_cast<std::uint32_t>(cmd.a_lat_mps2), static_cast<std::uint32_t>(cmd.mode),
                   c.status().faults});
  }
  return out;
}

void expect_match(const std::vector<TickLine>& want, const std::vector<TickLine>& got) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("line " + std::to_string(i) + ", tick " + std::to_string(want[i].tick));
    EXPECT_EQ(got[i].tick, want[i].tick);
    EXPECT_EQ(got[i].mode, want[i].mode);
    EXPECT_EQ(got[i].faults, want[i].faults);
    EXPECT_EQ(got[i].a_n_bits, want[i].a_n_bits);
    EXPECT_EQ(got[i].a_lat_bits, want[i].a_lat_bits);
  }
}

std::size_t count_differing(const std::vector<TickLine>& a, const std::vector<TickLine>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) n += a[i].a_n_bits != b[i].a_n_bits ? 1u : 0u;
  return n;
}

void golden_case(TargetTest& t, NumberType type, arch::Algorithm algo = arch::Algorithm::kArc) {
  const auto recs = make_budget_sequence(7, kTicks, kTrackTicks);
  const auto golden = serialise_golden(recs);
  const auto blob_a = tools::make_random_blob(101, type, algo);
  const auto blob_b = tools::make_random_blob(202, type, algo);
  TrackCounts track;
  const auto want_a = expected_lines(blob_a, recs, &track);
  const auto want_b = expected_lines(blob_b, recs);
  ASSERT_GT(count_differing(want_a, want_b), kTicks / 2) << "the two blobs must command differently";
  // The sequence exercises the state machine: ACTIVE, FAILSAFE and a fault.
  std::size_t active = 0, failsafe = 0;
  for (const auto& l : want_a) {
    active += l.mode == static_cast<std::uint32_t>(fw::FwState::kActive) ? 1u : 0u;
    failsafe += l.mode == static_cast<std::uint32_t>(fw::FwState::kFailsafe) ? 1u : 0u;
  }
  EXPECT_GT(active, kTicks / 2);
  EXPECT_GT(failsafe, 0u);
  // ... and the orbit: captured, TRACK most of it, the tracker flying it, and its
  // guard sending it to the escape rule in some steps.
  EXPECT_GT(track.track, kTrackTicks / 2);
  EXPECT_EQ(track.tracker_flew, track.track);
  EXPECT_GT(track.escaped, 0u);
  EXPECT_LT(track.escaped, track.tracker_flew);
  // Both turn models fly: eq. 14 in the first half of the orbit, the arc in the second.
  EXPECT_GT(track.arc, 0u);
  EXPECT_LT(track.arc, track.track);

  const auto img_a = t.flashed("a.elf", blob_a, golden);
  const auto log_a = t.run(img_a, golden::kExitOk);
  EXPECT_EQ(log_a.boot_blob, "ok");
  EXPECT_EQ(log_a.boot_state, "STANDBY");
  ASSERT_EQ(log_a.rearms.size(), 2u);  // mid-flight, and before the orbit
  expect_match(want_a, log_a.ticks);

  // Blob B patched into the image that already holds A: no rebuild, B's outputs.
  const auto img_b = t.flashed("b.elf", blob_b, golden, img_a);
  const auto log_b = t.run(img_b, golden::kExitOk);
  expect_match(want_b, log_b.ticks);
  fw::BlobInfo info_b;
  ASSERT_EQ(fw::parse_blob(blob_b, info_b), fw::BlobError::kOk);
  EXPECT_EQ(log_b.boot_crc, info_b.crc32);

  ASSERT_TRUE(log_b.stack_used && log_b.stack_size);
  EXPECT_GT(*log_b.stack_used, 0u);
  EXPECT_LT(*log_b.stack_used, *log_b.stack_size) << "painted stack exhausted: overflow";
  ASSERT_TRUE(log_b.steps);
  EXPECT_EQ(*log_b.steps, want_b.size());
}

TEST_F(TargetTest, FixedPointGoldenVectorsBitExactForTwoFlashedBlobs) { golden_case(*this, NumberType::kFixed); }

TEST_F(TargetTest, Float32GoldenVectorsBitExactForTwoFlashedBlobs) { golden_case(*this, NumberType::kF32); }

// DDPG's Dense 12->200 first layer and its fixed-point formats, the same way.
TEST_F(TargetTest, DdpgGoldenVectorsBitExactBothNumberTypes) {
  golden_case(*this, NumberType::kF32, arch::Algorithm::kDdpg);
  golden_case(*this, NumberType::kFixed, arch::Algorithm::kDdpg);
}

TEST_F(TargetTest, CorruptBlobFlashedRawNeverArms) {
  const auto recs = make_flight_sequence(9, 40);
  auto blob = tools::make_random_blob(303, NumberType::kF32, arch::Algorithm::kArc);
  blob[blob.size() / 2] ^= 0x01;  // one payload bit: only the CRC can see it
  // The checked flasher refuses it and leaves no output behind...
  EXPECT_THAT([&] { tools::flash_blob_into_image(ARCPILOT_TARGET_IMAGE, blob, path("refused.elf")); },
              ThrowsMessage<tools::Error>(HasSubstr("CRC")));
  EXPECT_FALSE(fs::exists(path("refused.elf")));
  // ...so write it raw, as a failing flash part would leave it.
  const auto img = path("bad.elf");
  ASSERT_NO_THROW(tools::patch_image_section(ARCPILOT_TARGET_IMAGE, ".weights", "__weights_window_size", blob, img));
  ASSERT_NO_THROW(tools::patch_image_section(img, ".golden", "__golden_window_size", serialise_golden(recs), img));
  const auto log = run(img, golden::kExitBlobRejected);
  EXPECT_EQ(log.boot_blob, fw::blob_error_name(fw::BlobError::kBadCrc));
  EXPECT_EQ(log.boot_state, "BOOT");
  ASSERT_FALSE(log.ticks.empty());
  for (const auto& l : log.ticks) {
    EXPECT_EQ(l.mode, static_cast<std::uint32_t>(fw::FwState::kBoot)) << "tick " << l.tick;
    EXPECT_NE(l.faults & fw::kFaultBlob, 0u) << "tick " << l.tick;
  }
}

TEST_F(TargetTest, MalformedGoldenVectorsAreReported) {
  auto golden = serialise_golden(make_flight_sequence(3, 20));
  golden[golden::kHeaderSize + 5] ^= 0x40;  // a record byte: the CRC no longer matches
  const auto blob = tools::make_random_blob(1, NumberType::kFixed, arch::Algorithm::kArc);
  const auto img = flashed("g.elf", blob, golden);
  const auto log = run(img, golden::kExitBadGolden);
  EXPECT_TRUE(log.ticks.empty());
  ASSERT_FALSE(log.other.empty());
  EXPECT_EQ(log.other.back(), "GOLDEN bad: crc");
}

TEST_F(TargetTest, ImageLinksNoHeap) {
  const ImageFigures f = measure_image(ElfImage::load(ARCPILOT_TARGET_IMAGE));
  EXPECT_TRUE(f.heap_symbols.empty()) << f.heap_symbols.front();
  // The link map names every archive member pulled in: no allocator among them.
  std::ifstream map(ARCPILOT_TARGET_MAP);
  ASSERT_TRUE(map) << ARCPILOT_TARGET_MAP;
  const std::string text{std::istreambuf_iterator<char>(map), std::istreambuf_iterator<char>()};
  ASSERT_NE(text.find("Memory Configuration"), std::string::npos);
  for (const char* member :
       {"(lib_a-malloc", "(lib_a-mallocr", "(lib_a-freer", "(lib_a-sbrkr", "(lib_a-nano-mallocr", "(lib_a-nano-freer",
        "(lib_a-nano-callocr", "(lib_a-nano-reallocr", "(new_op.o)", "(new_opv.o)", "(new_opnt.o)"})
    EXPECT_EQ(text.find(member), std::string::npos) << member;
}

TEST_F(TargetTest, WeightsSectionAtItsFixedSectorAlignedAddress) {
  const auto image = ElfImage::load(ARCPILOT_TARGET_IMAGE);
  const auto* w = image.section(".weights");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->addr, image.symbol_value("__weights_window_start").value());
  EXPECT_EQ(w->addr % 0x20000u, 0u);
  EXPECT_EQ(w->load_addr, w->addr);
  EXPECT_GE(image.symbol_value("__weights_window_size").value(), fw::blob::kMaxBlobSize);
}

TEST_F(TargetTest, FlasherRejectsBadInputAndKeepsTheOutput) {
  const auto blob = tools::make_random_blob(5, NumberType::kFixed, arch::Algorithm::kArc);
  const auto out = path("out.elf");
  {
    std::ofstream keep(out);
    keep << "previous";
  }
  const auto refused = [](const auto& f, const char* why) {
    EXPECT_THAT(f, ThrowsMessage<tools::Error>(HasSubstr(why)));
  };
  refused([&] { tools::flash_blob_into_image(path("missing.elf"), blob, out); }, "cannot open");
  refused([&] { tools::flash_blob_into_image(out, blob, out); }, "not an ELF");
  refused([&] { tools::flash_blob_into_image(ARCPILOT_TARGET_IMAGE, {}, out); }, "too_small");
  refused([&] { tools::patch_image_section(ARCPILOT_TARGET_IMAGE, ".golden", "__golden_window_size", {}, out); },
          "0 bytes");
  refused([&] { tools::patch_image_section(ARCPILOT_TARGET_IMAGE, ".nosuch", "__golden_window_size", blob, out); },
          "no .nosuch section");
  const std::vector<std::uint8_t> huge(512 * 1024, 0);
  refused([&] { tools::patch_image_section(ARCPILOT_TARGET_IMAGE, ".weights", "__weights_window_size", huge, out); },
          "do not fit");
  std::ifstream in(out);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "previous");
}

TEST_F(TargetTest, FlashedSectionReadsBackExactly) {
  const auto blob = tools::make_random_blob(8, NumberType::kF32, arch::Algorithm::kArc);
  const auto out = path("f.elf");
  ASSERT_NO_THROW(tools::flash_blob_into_image(ARCPILOT_TARGET_IMAGE, blob, out));
  const auto image = ElfImage::load(out);
  const auto original = ElfImage::load(ARCPILOT_TARGET_IMAGE);
  const auto back = image.section_bytes(".weights");
  ASSERT_EQ(back.size(), blob.size());
  EXPECT_TRUE(std::equal(back.begin(), back.end(), blob.begin()));
  // Code is untouched.
  const auto t0 = original.section_bytes(".text"), t1 = image.section_bytes(".text");
  ASSERT_EQ(t0.size(), t1.size());
  EXPECT_TRUE(std::equal(t0.begin(), t0.end(), t1.begin()));
}

// Runs `arcpilot budget ARGS...` in-process; returns its exit code.
int run_budget(std::vector<std::string> args) {
  CLI::App app;
  cli::add_budget_commands(app);
  args.insert(args.begin(), {"arcpilot", "budget"});
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::Error& e) {
    return e.get_exit_code();
  }
  return 0;
}

TEST_F(TargetTest, BudgetCommandExitsNonZeroWhenABudgetIsExceeded) {
  const auto write_budgets = [&](const std::string& name, double ram_kib) {
    const auto p = path(name);
    std::ofstream(p) << R"({"format":"arcpilot-budgets","version":1,"target_clock_hz":168000000,"budgets":[
      {"id":"m4.flash.f32","what":"f","unit":"KiB","max":256},{"id":"m4.flash.fixed","what":"f","unit":"KiB","max":160},
      {"id":"m4.static_ram","what":"r","unit":"KiB","max":)"
                     << ram_kib << R"(},{"id":"m4.stack","what":"s","unit":"KiB","max":4},
      {"id":"m4.heap","what":"h","unit":"symbols","max":0},{"id":"m4.control_step","what":"c","unit":"ms","max":2}]})";
    return p.string();
  };
  // Sizes only (no QEMU runs): the image's 2.96 KiB of static RAM against 16, then 1 KiB.
  EXPECT_EQ(run_budget({"--image", ARCPILOT_TARGET_IMAGE, "--qemu", "", "--budgets", write_budgets("ok.json", 16)}), 0);
  EXPECT_EQ(run_budget({"--image", ARCPILOT_TARGET_IMAGE, "--qemu", "", "--budgets", write_budgets("tight.json", 1)}),
            1);
  // Bad input is a different exit code from an exceeded budget.
  std::ofstream(path("junk.blob")) << "not a blob";
  EXPECT_EQ(run_budget({"--image", ARCPILOT_TARGET_IMAGE, "--qemu", "", "--blob", path("junk.blob").string()}), 2);
  EXPECT_EQ(run_budget({"--image", path("missing.elf").string()}), 2);
}

}  // namespace
}  // namespace arcpilot::target
