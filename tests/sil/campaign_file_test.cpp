// Campaign files (every refusal with its FILE:LINE message), the seeds of a
// cell's episodes, shards, SHA-256, and that a result never depends on how the
// work is split (unit size, shards, worker processes).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <csignal>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "arcpilot/sil/campaign_file.hpp"
#include "arcpilot/sil/campaign_shard.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/sil/summary.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/sha256.hpp"
#include "arcpilot/world/scenario.hpp"
#include "support/temp_dir.hpp"

namespace arcpilot::sil {
namespace {

namespace fs = std::filesystem;
using testing::AllOf;
using testing::HasSubstr;
using testing::StartsWith;
using testing::ThrowsMessage;

const fs::path kWeights = fs::path(ARCPILOT_SOURCE_DIR) / "firmware" / "weights";

// Line numbers matter: the error tests name them.
const std::string kBase =
    "format = \"arcpilot-campaign\"\n"        // 1
    "version = 1\n"                           // 2
    "name = \"t\"\n"                          // 3
    "seed = 5\n"                              // 4
    "episodes = 10\n"                         // 5
    "unit_episodes = 4\n"                     // 6
    "blobs = [\"arc-f32.bin\"]\n"             // 7
    "scenarios = [\"env1\", \"env7\"]\n"      // 8
    "dynamics = [\"kinematic\", \"ode\"]\n";  // 9

std::string replaced(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

Campaign load(const std::string& text) { return load_campaign_text(text, "c.toml", kWeights); }

void expect_error(const std::string& text, int line, const std::string& what) {
  const std::string prefix = "c.toml:" + std::to_string(line) + ": ";
  EXPECT_THAT([&] { (void)load(text); }, ThrowsMessage<tools::Error>(AllOf(StartsWith(prefix), HasSubstr(what))))
      << text;
}

TEST(CampaignFile, BaseLoadsAsTheCrossProduct) {
  const Campaign c = load(kBase);
  EXPECT_EQ(c.name, "t");
  EXPECT_EQ(c.seed, 5u);
  ASSERT_EQ(c.cells.size(), 4u);  // 1 blob x 2 scenarios x 2 dynamics x 1 mode
  EXPECT_EQ(c.cell_label(0), "blob=arc-f32.bin scenario=env1 dynamics=kinematic mode=capture shield=on");
  EXPECT_EQ(c.cell_label(3), "blob=arc-f32.bin scenario=env7 dynamics=ode mode=capture shield=on");
  EXPECT_EQ(c.blobs[0].path, kWeights / "arc-f32.bin");
  EXPECT_EQ(c.total_episodes(), 40u);
  // Units of 4, 4 and 2 episodes per cell, cell-major.
  ASSERT_EQ(c.units.size(), 12u);
  EXPECT_EQ(c.units[2].cell, 0u);
  EXPECT_EQ(c.units[2].begin, 8u);
  EXPECT_EQ(c.units[2].end, 10u);
  EXPECT_EQ(c.units[3].cell, 1u);
  EXPECT_EQ(c.sha256, tools::sha256_hex(kBase));
}

TEST(CampaignFile, SingleValuesModesAndFamilies) {
  const Campaign c = load(replaced("dynamics = [\"kinematic\", \"ode\"]\n", "dynamics = \"ode\"\n") +
                          "mode = [\"capture\", \"tracking\"]\n");
  ASSERT_EQ(c.modes.size(), 2u);
  EXPECT_EQ(c.cells.size(), 4u);
  EXPECT_EQ(c.cells[1].mode, EvalMode::kTracking);

  const Campaign f = load(replaced("[\"env1\", \"env7\"]", "[\"family:dense:3..5\", \"family:none:moving:0\"]"));
  ASSERT_EQ(f.scenarios.size(), 4u);
  EXPECT_EQ(f.scenarios[0].label, "family:dense:3");
  EXPECT_EQ(f.scenarios[3].label, "family:none:moving:0");
  EXPECT_GT(f.scenarios[3].layout.target.speed, 0);
  EXPECT_GE(f.scenarios[0].layout.obstacle_count(), 25u);
  // A family layout is a function of its seed alone.
  const Campaign g = load(replaced("[\"env1\", \"env7\"]", "[\"family:dense:4\"]"));
  EXPECT_EQ(g.scenarios[0].layout, f.scenarios[1].layout);
}

TEST(CampaignFile, ScenarioFilesResolveAgainstTheCampaignFolder) {
  test::TempDir dir("campaign-file");
  std::ofstream(dir / "mine.toml") << world::scenario_to_toml(world::resolve_scenario("env2"));
  fs::copy_file(kWeights / "arc-f32.bin", dir / "b.bin");
  std::ofstream(dir / "c.toml")
      << replaced("[\"env1\", \"env7\"]", "[\"mine.toml\"]").replace(kBase.find("arc-f32.bin"), 11, "b.bin");
  const Campaign c = load_campaign(dir / "c.toml");
  EXPECT_EQ(c.scenarios[0].label, "mine.toml");
  EXPECT_EQ(c.scenarios[0].layout.name, "env2");
  EXPECT_EQ(c.blobs[0].path, dir / "b.bin");
}

TEST(CampaignFile, RefusesBadFilesWithFileAndLine) {
  expect_error("x = ", 1, "TOML syntax error");
  expect_error(replaced("arcpilot-campaign", "arcpilot-scenario"), 1, "format must be \"arcpilot-campaign\"");
  expect_error(replaced("version = 1", "version = 2"), 2, "unsupported version 2");
  expect_error(replaced("name = \"t\"\n", ""), 1, "missing key 'name' in the file");
  expect_error(replaced("name = \"t\"", "name = \"\""), 3, "name must be a non-empty string");
  expect_error(replaced("seed = 5", "seed = -1"), 4, "seed must be an integer in 0..");
  expect_error(replaced("seed = 5", "seed = 1.5"), 4, "seed must be an integer");
  expect_error(replaced("episodes = 10", "episodes = 0"), 5, "episodes must be an integer in 1..100000000");
  expect_error(replaced("unit_episodes = 4", "unit_episodes = \"4\""), 6, "unit_episodes must be an integer");
  expect_error(replaced("unit_episodes = 4", "unit_epsiodes = 4"), 6, "unknown key 'unit_epsiodes' in the file");
  expect_error(replaced("[\"arc-f32.bin\"]", "[]"), 7, "'blobs' must not be empty");
  expect_error(replaced("[\"arc-f32.bin\"]", "3"), 7, "'blobs' must be a string or an array of strings");
  expect_error(replaced("[\"arc-f32.bin\"]", "[\"arc-f32.bin\", \"arc-f32.bin\"]"), 7,
               "'blobs' lists \"arc-f32.bin\" twice");
  expect_error(replaced("[\"arc-f32.bin\"]", "[\"nope.bin\"]"), 7, "nope.bin: cannot open weight blob");
  expect_error(replaced("[\"arc-f32.bin\"]", "[\"../../sil/scenarios/env1.toml\"]"), 7, "rejected");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"env9\"]"), 8,
               "scenario \"env9\": no shipped scenario of that name (env1, env2");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"x/none.toml\"]"), 8, "scenario \"x/none.toml\": ");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:bumpy:0..3\"]"), 8,
               "unknown family 'bumpy' (families: none, simple, complex, sparse, dense)");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:dense\"]"), 8, "expected family:NAME:FIRST..LAST");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:dense:fast:0..1\"]"), 8, "expected family:NAME");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:dense:1..x\"]"), 8, "non-negative integers");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:dense:-1..2\"]"), 8, "non-negative integers");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:dense:5..2\"]"), 8, "the seed range is empty (5..2)");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:dense:0..10000\"]"), 8,
               "10001 layouts (at most 10000 per entry)");
  expect_error(replaced("[\"env1\", \"env7\"]", "[\"family:none:2\", \"family:none:0..3\"]"), 8,
               "gives the layout \"family:none:2\" twice");
  std::string many = replaced("unit_episodes = 4", "unit_episodes = 1");
  many.replace(many.find("episodes = 10"), 13, "episodes = 3000000");
  expect_error(many, 6, "12000000 work units (at most 10000000): raise unit_episodes");
  expect_error(replaced("[\"kinematic\", \"ode\"]", "[\"kinematic\", \"rigid\"]"), 9,
               "dynamics must be kinematic or ode, not \"rigid\"");
  expect_error(kBase + "mode = \"orbit\"\n", 10, "mode must be capture or tracking, not \"orbit\"");
  expect_error(kBase + "shield = [\"on\", \"map\"]\n", 10, "shield must be on or off, not \"map\"");
  expect_error(kBase + "shield = []\n", 10, "'shield' must not be empty");
  expect_error(kBase + "tracker = \"orbit\"\ntracker = \"policy\"\n", 11, "");  // TOML: a key twice
  expect_error(kBase + "tracker = [\"orbit\", \"ring\"]\n", 10, "tracker must be orbit or policy, not \"ring\"");
  expect_error(kBase + "\nfaults = [\"bus-drop\"]\n", 11,
               "faults \"bus-drop\": 'bus-drop' is not KEY=VALUE (keys: drop, corrupt, delay, duplicate, reorder)");
  expect_error(kBase + "faults = [\"none\",\n  \"drop=1.5\"]\n", 11,
               "faults \"drop=1.5\": drop must be a probability in 0..1");
  expect_error(kBase + "faults = [\"jitter=0.1\"]\n", 10, "faults \"jitter=0.1\": unknown key 'jitter'");
  expect_error(kBase + "faults = [\"delay=101\"]\n", 10, "delay must be a whole number of ticks in 0..100");
  expect_error(kBase + "faults = [\"drop=0.1,drop=0.2\"]\n", 10, "'drop' given twice");
  expect_error(kBase + "faults = [\"none\", \"drop=0\"]\n", 10, "faults \"drop=0\" is the same as \"none\" (none)");
  expect_error(kBase + "faults = []\n", 10, "'faults' must not be empty");
  EXPECT_THAT([] { (void)load(std::string(kCampaignMaxFileBytes + 1, ' ')); },
              ThrowsMessage<tools::Error>(HasSubstr("c.toml: 1048577 bytes is larger than a campaign file may be")));
  EXPECT_THAT([] { (void)load_campaign("/nonexistent/c.toml"); },
              ThrowsMessage<tools::Error>(StartsWith("/nonexistent/c.toml: cannot open campaign file")));
}

// The optional axes: cells as their cross product, innermost, labels that name
// them; a campaign without them keeps its labels, but for the shield: absent, it
// is on (as wherever a user flies), and every label says so.
TEST(CampaignFile, TrackerAndFaultsAxes) {
  const Campaign c = load(kBase + "tracker = [\"orbit\", \"policy\"]\nfaults = [\"none\", \"delay=2,drop=.25\"]\n");
  ASSERT_EQ(c.cells.size(), 16u);  // 4 x 2 trackers x 2 fault specs
  EXPECT_EQ(c.cell_label(0),
            "blob=arc-f32.bin scenario=env1 dynamics=kinematic mode=capture shield=on tracker=orbit faults=none");
  EXPECT_EQ(c.cell_label(3),
            "blob=arc-f32.bin scenario=env1 dynamics=kinematic mode=capture shield=on tracker=policy "
            "faults=delay=2,drop=.25");
  EXPECT_EQ(c.cells[3].tracker, fw::TrackerKind::kPolicy);
  EXPECT_EQ(c.faults[c.cells[3].faults].text(), "drop=0.25,delay=2");
  EXPECT_FALSE(c.faults[c.cells[2].faults].any());
  // A unit with faults costs more (it flies over the bus).
  EXPECT_DOUBLE_EQ(unit_cost(c, c.units[3 * 3]), 4 * kUnitCostFaults);
  EXPECT_EQ(load(kBase).cell_label(0), "blob=arc-f32.bin scenario=env1 dynamics=kinematic mode=capture shield=on");
  EXPECT_FALSE(load(kBase).faults_axis);
  EXPECT_TRUE(load(kBase).cells.at(0).shield);
  // The shield axis sits between the tracker and the faults.
  const Campaign s = load(kBase + "shield = [\"off\", \"on\"]\nfaults = [\"none\", \"drop=0.1\"]\n");
  ASSERT_EQ(s.cells.size(), 16u);  // 4 x 2 shields x 2 fault specs
  EXPECT_FALSE(s.cells[0].shield);
  EXPECT_FALSE(s.cells[1].shield);
  EXPECT_TRUE(s.cells[2].shield);
  EXPECT_EQ(s.cells[1].faults, 1u);
  EXPECT_EQ(s.cell_label(2), "blob=arc-f32.bin scenario=env1 dynamics=kinematic mode=capture shield=on faults=none");
}

// The example of docs/CAMPAIGN_FORMAT.md, byte for byte, as the doc counts it.
TEST(CampaignDoc, ExampleLoads) {
  const fs::path docs = fs::path(ARCPILOT_SOURCE_DIR) / "docs";
  std::ifstream in(docs / "CAMPAIGN_FORMAT.md");
  std::stringstream all;
  all << in.rdbuf();
  const std::string md = all.str();
  const std::string begin = "<!-- example:begin -->\n```toml\n", end = "```\n<!-- example:end -->";
  const auto b = md.find(begin), e = md.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const Campaign c = load_campaign_text(md.substr(b + begin.size(), e - b - begin.size()), "example", docs);
  EXPECT_EQ(c.cells.size(), 88u);
  EXPECT_EQ(c.total_episodes(), 88'000u);
  EXPECT_EQ(c.units.size(), 352u);
}

TEST(CampaignShard, ParsesKOverN) {
  EXPECT_EQ(parse_shard("2/4").index, 2u);
  EXPECT_EQ(parse_shard("2/4").count, 4u);
  EXPECT_EQ(parse_shard("1/1").text(), "1/1");
  for (const char* bad : {"", "2", "/4", "2/", "a/4", "2/4/1", "-1/4", "2 /4", "+2/4"}) {
    EXPECT_THAT([&] { (void)parse_shard(bad); }, ThrowsMessage<tools::Error>(StartsWith("--shard: expected k/N")))
        << bad;
  }
  EXPECT_THAT([] { (void)parse_shard("0/4"); }, ThrowsMessage<tools::Error>(HasSubstr("k must be in 1..4, got '0/4'")));
  EXPECT_THAT([] { (void)parse_shard("5/4"); }, ThrowsMessage<tools::Error>(HasSubstr("k must be in 1..4, got '5/4'")));
  EXPECT_THAT([] { (void)parse_shard("1/0"); }, ThrowsMessage<tools::Error>(HasSubstr("N must be in 1..100000")));
  EXPECT_THAT([] { (void)parse_shard("1/100001"); }, ThrowsMessage<tools::Error>(HasSubstr("N must be in 1..100000")));
}

// Every unit in exactly one shard, and the shards' estimated loads within one
// unit's cost of each other, whatever N.
TEST(CampaignShard, ShardsPartitionTheUnitsByCost) {
  // 1 blob x 2 scenarios x 2 dynamics x 2 modes = 8 cells of 10 episodes in units
  // of 4, 4, 2: 24 units of costs from 2 (kinematic capture) to 4 x 48 (ODE tracking).
  const Campaign c = load(kBase + "mode = [\"capture\", \"tracking\"]\n");
  ASSERT_EQ(c.units.size(), 24u);
  double max_unit = 0;
  for (const WorkUnit& u : c.units) max_unit = std::max(max_unit, unit_cost(c, u));
  EXPECT_EQ(max_unit, 4 * kUnitCostOde * kUnitCostTracking);
  for (std::uint32_t n = 1; n <= 30; ++n) {
    std::vector<int> seen(c.units.size(), 0);
    double lo = 1e300, hi = 0;
    for (std::uint32_t k = 1; k <= n; ++k) {
      const std::vector<std::size_t> mine = shard_units(c, {k, n});
      EXPECT_TRUE(std::is_sorted(mine.begin(), mine.end()));
      double load = 0;
      for (const std::size_t u : mine) {
        ++seen[u];
        load += unit_cost(c, c.units[u]);
      }
      lo = std::min(lo, load);
      hi = std::max(hi, load);
    }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), 24) << n;
    EXPECT_LE(hi - lo, max_unit) << n;
  }
  // Alternating kinematic and ODE cells with one unit each: round robin over 2
  // shards would give one shard all the ODE units; by cost each gets half.
  const Campaign alt = load(replaced("unit_episodes = 4", "unit_episodes = 10"));
  ASSERT_EQ(alt.units.size(), 4u);
  EXPECT_EQ(shard_units(alt, {1, 2}), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(shard_units(alt, {2, 2}), (std::vector<std::size_t>{2, 3}));
  EXPECT_TRUE(shard_units(alt, {5, 5}).empty());
}

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(tools::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(tools::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(tools::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(tools::sha256_hex(std::string(1'000'000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Fed in pieces across block boundaries: the same digest.
  tools::Sha256 h;
  const std::string text(200, 'x');
  h.update(std::string_view(text).substr(0, 63));
  h.update(std::string_view(text).substr(63, 2));
  h.update(std::string_view(text).substr(65));
  std::string hex;
  for (const std::uint8_t b : h.digest()) {
    static constexpr char kHex[] = "0123456789abcdef";
    hex += kHex[b >> 4];
    hex += kHex[b & 15];
  }
  EXPECT_EQ(hex, tools::sha256_hex(text));
}

TEST(EpisodeRecord, RoundTripsEveryField) {
  EpisodeResult r;
  r.episode = 17;
  r.outcome = world::Outcome::kCollision;
  r.steps = 321;
  r.first_capture_tick = 40;
  r.ticks_after_capture = 280;
  r.near_ticks_after_capture = 123;
  r.d0_sum_after_capture = 0.1 + 0.2;
  r.d0_max_after_capture = 1.0 / 3.0;
  r.total_reward = -98.76543210987654;
  r.interventions = 29;
  r.override_reasons = {0, 1, 2, 3, 23};
  const EpisodeResult b = episode_from_record(nlohmann::json::parse(episode_record(r).dump()));
  EXPECT_EQ(b.episode, r.episode);
  EXPECT_EQ(b.outcome, r.outcome);
  EXPECT_EQ(b.steps, r.steps);
  EXPECT_EQ(b.first_capture_tick, r.first_capture_tick);
  EXPECT_EQ(b.ticks_after_capture, r.ticks_after_capture);
  EXPECT_EQ(b.near_ticks_after_capture, r.near_ticks_after_capture);
  EXPECT_EQ(b.d0_sum_after_capture, r.d0_sum_after_capture);  // bit for bit
  EXPECT_EQ(b.d0_max_after_capture, r.d0_max_after_capture);
  EXPECT_EQ(b.total_reward, r.total_reward);
  EXPECT_EQ(b.interventions, r.interventions);
  EXPECT_EQ(b.override_reasons, r.override_reasons);
  EXPECT_THAT(
      [] {
        (void)episode_from_record(nlohmann::json{{"episode", 1}});
      },
      ThrowsMessage<tools::Error>(HasSubstr("episode record without 'outcome'")));
}

// Episode e of a cell is episode e of `arcpilot eval --seed SEED` on its
// scenario (shield on, as both default to): the seeds come from (seed, cell, e) only.
TEST(CampaignSeeds, ACellsEpisodesAreEvalsEpisodes) {
  const Campaign c = load(kBase);
  const auto blob = tools::read_blob_file((kWeights / "arc-f32.bin").string());
  for (const std::size_t cell : {std::size_t{0}, std::size_t{3}}) {
    const world::Layout& layout = c.scenarios[c.cells[cell].scenario].layout;
    InProcessFirmware fc(blob);
    fc.set_shield(true);
    auto dyn = make_dynamics(c.cells[cell].dynamics, layout, fw::FlightParams{});
    EpisodeOptions eo;
    eo.seed = c.seed;
    const WorkUnit u{cell, 4, 8};
    const std::vector<EpisodeResult> got = run_work_unit(c, u);
    ASSERT_EQ(got.size(), 4u);
    for (std::uint32_t e = 0; e < 8; ++e) {
      EpisodeResult want = run_episode(layout, *dyn, fc, e, eo);
      want.interventions = fc.controller().status().overrides;
      want.override_reasons = fc.controller().status().overrides_by_reason;
      if (e < 4) continue;  // the firmware and world flew episodes 0..3 first: no effect
      EXPECT_EQ(episode_record(got[e - 4]), episode_record(want)) << "cell " << cell << " episode " << e;
    }
  }
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CampaignRun, ResultsDoNotDependOnTheSplit) {
  test::TempDir dir("campaign-run");
  const Campaign c = load(kBase);
  ShardRunOptions whole;
  whole.out = dir / "whole";
  const ShardRunResult r = run_campaign_shard(c, whole);
  EXPECT_TRUE(r.merged);
  EXPECT_EQ(r.plot_warning, "");
  EXPECT_TRUE(fs::is_regular_file(dir / "whole" / "summary.png"));
  EXPECT_EQ(r.units, 12u);
  EXPECT_EQ(r.episodes_run, 40u);

  // Three shards, one of them in two worker processes; merged in any order.
  std::vector<fs::path> shards;
  for (std::uint32_t k = 1; k <= 3; ++k) {
    ShardRunOptions o;
    o.plots = false;
    o.shard = {k, 3};
    o.jobs = k == 2 ? 2 : 1;
    o.out = dir / "s";
    o.out += std::to_string(k);
    EXPECT_FALSE(run_campaign_shard(c, o).merged);
    shards.insert(shards.begin(), o.out);
  }
  EXPECT_EQ(merge_campaign_shards(shards, dir / "merged", false), "");
  EXPECT_EQ(read_text(dir / "merged" / "summary.json"), read_text(dir / "whole" / "summary.json"));
  EXPECT_EQ(read_text(dir / "merged" / "episodes.jsonl"), read_text(dir / "whole" / "episodes.jsonl"));
  EXPECT_EQ(read_text(dir / "merged" / "summary.md"), read_text(dir / "whole" / "summary.md"));

  // Another unit size: other units, the same episodes.
  const Campaign one = load(replaced("unit_episodes = 4", "unit_episodes = 1"));
  ShardRunOptions o1;
  o1.plots = false;
  o1.out = dir / "units-of-1";
  o1.jobs = 2;
  (void)run_campaign_shard(one, o1);
  EXPECT_EQ(read_text(dir / "units-of-1" / "episodes.jsonl"), read_text(dir / "whole" / "episodes.jsonl"));
}

// A faults cell's episodes are a function of (seed, cell, episode): another
// unit size and shards give the same bytes; the counts add up in the summary.
TEST(CampaignRun, FaultCellsDoNotDependOnTheSplit) {
  test::TempDir dir("campaign-faults");
  std::string text = replaced("[\"env1\", \"env7\"]", "[\"env7\"]");
  text.replace(text.find("[\"kinematic\", \"ode\"]"), 20,
               "\"kinematic\"\nfaults = [\"none\", \"drop=0.2,reorder=0.1,corrupt=0.05,delay=1\"]");
  const Campaign c = load(text);
  ASSERT_EQ(c.cells.size(), 2u);
  ShardRunOptions whole;
  whole.plots = false;
  whole.out = dir / "whole";
  (void)run_campaign_shard(c, whole);
  std::string text3 = text;
  text3.replace(text3.find("unit_episodes = 4"), 17, "unit_episodes = 3");
  const Campaign c3 = load(text3);
  std::vector<fs::path> shards;
  for (std::uint32_t k = 1; k <= 2; ++k) {
    ShardRunOptions o;
    o.plots = false;
    o.shard = {k, 2};
    o.out = dir / "s";
    o.out += std::to_string(k);
    (void)run_campaign_shard(c3, o);
    shards.push_back(o.out);
  }
  EXPECT_EQ(merge_campaign_shards(shards, dir / "merged", false), "");
  EXPECT_EQ(read_text(dir / "merged" / "episodes.jsonl"), read_text(dir / "whole" / "episodes.jsonl"));
  const auto summary = nlohmann::json::parse(read_text(dir / "whole" / "summary.json"));
  const auto merged = nlohmann::json::parse(read_text(dir / "merged" / "summary.json"));
  // The counts too (the file hash differs with the unit size).
  EXPECT_EQ(merged.at("cells"), summary.at("cells"));
  const auto& cell = summary.at("cells").at(1);
  EXPECT_EQ(cell.at("faults").at("spec"), "drop=0.2,corrupt=0.05,delay=1,reorder=0.1");
  const auto& tx = cell.at("faults").at("sil_to_fw");
  EXPECT_GT(tx.at("dropped").get<std::uint64_t>(), 0u);
  EXPECT_GT(tx.at("corrupted").get<std::uint64_t>(), 0u);
  EXPECT_GT(tx.at("reordered").get<std::uint64_t>(), 0u);
  // Every frame is dropped or goes through the delay line, but for one an
  // episode may leave in the reorder slot.
  const std::uint64_t passed = tx.at("delayed").get<std::uint64_t>() + tx.at("dropped").get<std::uint64_t>();
  const std::uint64_t in = tx.at("frames").get<std::uint64_t>() + tx.at("duplicated").get<std::uint64_t>();
  EXPECT_LE(passed, in);
  EXPECT_GE(passed + 10, in);
  EXPECT_GT(cell.at("faults").at("fw_to_sil").at("dropped").get<std::uint64_t>(), 0u);
  EXPECT_EQ(summary.at("cells").at(0).at("faults").at("sil_to_fw").at("frames"), 0u);
  EXPECT_EQ(summary.at("cells").at(0).at("faults").at("spec"), "none");
}

// kBase on one scenario, kinematic with `axes` after it, `episodes` per cell,
// run whole into dir/run: its summary.json.
nlohmann::json run_axes(const fs::path& dir, const std::string& scenario, const std::string& axes,
                        const std::string& episodes, std::size_t cells) {
  std::string text = replaced("[\"env1\", \"env7\"]", "\"" + scenario + "\"");
  text.replace(text.find("[\"kinematic\", \"ode\"]"), 20, "\"kinematic\"\n" + axes);
  text.replace(text.find("episodes = 10"), 13, "episodes = " + episodes);
  const Campaign c = load(text);
  EXPECT_EQ(c.cells.size(), cells);
  ShardRunOptions o;
  o.plots = false;
  o.out = dir / "run";
  (void)run_campaign_shard(c, o);
  return nlohmann::json::parse(read_text(dir / "run" / "summary.json"));
}

// The tracker axis is passed to the firmware as `arcpilot sil --tracker`: in
// tracking mode the two trackers fly the same starts to other results.
TEST(CampaignRun, TrackerAxisReachesTheFirmware) {
  test::TempDir dir("campaign-tracker");
  const auto summary = run_axes(dir.path(), "env1", "mode = \"tracking\"\ntracker = [\"orbit\", \"policy\"]", "3", 2);
  const auto& cells = summary.at("cells");
  EXPECT_EQ(cells.at(0).at("tracker"), "orbit");
  EXPECT_EQ(cells.at(1).at("tracker"), "policy");
  EXPECT_NE(cells.at(0).at("tracking_ratio"), cells.at(1).at("tracking_ratio"));
  EXPECT_THAT(read_text(dir / "run" / "summary.md"), HasSubstr("| tracking | on | policy | 3 |"));
}

// The shield axis reaches the firmware, in process and over the bus (a fault
// cell): off never overrides, on does on env8, and the summary says which.
TEST(CampaignRun, ShieldAxisReachesTheFirmware) {
  test::TempDir dir("campaign-shield");
  const auto summary =
      run_axes(dir.path(), "env8", "shield = [\"off\", \"on\"]\nfaults = [\"none\", \"delay=1\"]", "8", 4);
  const auto& cells = summary.at("cells");
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE("cell " + std::to_string(i));
    const bool on = i >= 2;
    EXPECT_EQ(cells.at(i).at("shield"), on ? "on" : "off");
    if (on) {
      EXPECT_GT(cells.at(i).at("interventions").get<std::uint64_t>(), 0u);
    } else {
      EXPECT_EQ(cells.at(i).at("interventions"), 0u);
    }
  }
  EXPECT_THAT(read_text(dir / "run" / "summary.md"), HasSubstr("| capture | on | none | 8 |"));
}

TEST(CampaignRun, ResumesSkippingFinishedUnits) {
  test::TempDir dir("campaign-resume");
  const Campaign c = load(kBase);
  ShardRunOptions o;
  o.plots = false;
  o.out = dir / "run";
  (void)run_campaign_shard(c, o);
  const std::string summary = read_text(dir / "run" / "summary.json");
  // A run killed midway: some units never written, a temporary file left behind.
  fs::remove(dir / "run" / "units" / "00000003.jsonl");
  fs::remove(dir / "run" / "units" / "00000010.jsonl");
  fs::remove(dir / "run" / "summary.json");
  std::ofstream(dir / "run" / "units" / ".partial-1-0-00000003.jsonl") << "{\"unit\"";
  const ShardRunResult r = run_campaign_shard(c, o);
  EXPECT_EQ(r.units_skipped, 10u);
  EXPECT_EQ(r.episodes_run, 8u);
  EXPECT_FALSE(fs::exists(dir / "run" / "units" / ".partial-1-0-00000003.jsonl"));
  EXPECT_EQ(read_text(dir / "run" / "summary.json"), summary);
}

// A stop request ends a run in order (exit 128 + signal in the CLI) and keeps
// what is done; the folder's lock shows a run at work and refuses a second one.
TEST(CampaignRun, StopsOnRequestAndLocksItsFolder) {
  test::TempDir dir("campaign-stop");
  const Campaign c = load(kBase);
  for (const unsigned jobs : {1u, 2u}) {
    const std::atomic<int> stop{SIGTERM};
    ShardRunOptions o;
    o.plots = false;
    o.jobs = jobs;
    o.stop = &stop;
    o.out = dir / ("jobs" + std::to_string(jobs));
    try {
      (void)run_campaign_shard(c, o);
      ADD_FAILURE() << "no interruption with --jobs " << jobs;
    } catch (const CampaignShardInterrupted& e) {
      EXPECT_EQ(e.sig, SIGTERM);
      EXPECT_THAT(e.what(), HasSubstr("interrupted by SIGTERM: 0 of 12 units done in " + o.out.string() +
                                      "; run again to continue"));
    }
    EXPECT_FALSE(fs::exists(o.out / "summary.json"));
  }
  const fs::path d = dir / "jobs1";
  const int fd = ::open((d / ".lock").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const CampaignState st = campaign_state({d});
  ASSERT_EQ(st.shards.size(), 1u);
  EXPECT_TRUE(st.shards[0].running);
  ShardRunOptions o;
  o.plots = false;
  o.out = d;
  EXPECT_THAT([&] { (void)run_campaign_shard(c, o); },
              ThrowsMessage<tools::Error>(StartsWith(d.string() + ": another campaign run is working in this folder")));
  ::close(fd);
  EXPECT_FALSE(campaign_state({d}).shards[0].running);
  EXPECT_EQ(run_campaign_shard(c, o).units_skipped, 0u);  // and it runs now
}

TEST(CampaignRun, RefusesAFolderOfAnotherCampaignOrShard) {
  test::TempDir dir("campaign-refuse");
  const Campaign c = load(kBase);
  ShardRunOptions o;
  o.plots = false;
  o.shard = {1, 2};
  o.out = dir / "s1";
  (void)run_campaign_shard(c, o);
  const Campaign other = load(replaced("seed = 5", "seed = 6"));
  EXPECT_THAT([&] { (void)run_campaign_shard(other, o); },
              ThrowsMessage<tools::Error>(
                  AllOf(StartsWith(o.out.string() + ": holds a shard of another campaign file ('t', sha256 "),
                        HasSubstr("use another --out"))));
  ShardRunOptions o2 = o;
  o2.shard = {2, 2};
  EXPECT_THAT([&] { (void)run_campaign_shard(c, o2); },
              ThrowsMessage<tools::Error>(HasSubstr(": holds shard 1/2, not 2/2; use another --out")));
  ShardRunOptions bad = o;
  bad.jobs = 0;
  EXPECT_THAT([&] { (void)run_campaign_shard(c, bad); },
              ThrowsMessage<tools::Error>(HasSubstr("--jobs must be in 1..256")));
}

TEST(CampaignMerge, RefusesMissingDuplicatedForeignAndUnfinishedShards) {
  test::TempDir dir("campaign-merge");
  const Campaign c = load(kBase);
  const Campaign other = load(replaced("seed = 5", "seed = 6"));
  const auto run = [&](const Campaign& camp, Shard s, const std::string& name) {
    ShardRunOptions o;
    o.plots = false;
    o.shard = s;
    o.out = dir / name;
    (void)run_campaign_shard(camp, o);
    return o.out;
  };
  const fs::path a1 = run(c, {1, 3}, "a1"), a2 = run(c, {2, 3}, "a2"), a3 = run(c, {3, 3}, "a3");
  const fs::path b2 = run(other, {2, 3}, "b2"), a2again = run(c, {2, 3}, "a2-again");
  const fs::path out = dir / "m";
  EXPECT_THAT(
      [&] {
        (void)merge_campaign_shards({a1, a3}, out, false);
      },
      ThrowsMessage<tools::Error>(HasSubstr("shards missing: 2 of 3")));
  EXPECT_THAT(
      [&] {
        (void)merge_campaign_shards({a1, a2, a2again, a3}, out, false);
      },
      ThrowsMessage<tools::Error>(
          AllOf(StartsWith(a2again.string() + ": shard 2/3 given twice"), HasSubstr(a2.string()))));
  EXPECT_THAT(
      [&] {
        (void)merge_campaign_shards({a1, b2, a3}, out, false);
      },
      ThrowsMessage<tools::Error>(StartsWith(b2.string() + ": a shard of another campaign file")));
  const fs::path whole = run(c, {1, 1}, "whole");
  EXPECT_THAT(
      [&] {
        (void)merge_campaign_shards({a1, whole}, out, false);
      },
      ThrowsMessage<tools::Error>(HasSubstr(": shard 1/1, but ")));
  EXPECT_THAT(
      [&] {
        (void)merge_campaign_shards({a1, dir / "nowhere"}, out, false);
      },
      ThrowsMessage<tools::Error>(StartsWith((dir / "nowhere").string() + ": no such campaign output folder")));
  const std::vector<std::size_t> of3 = shard_units(c, {3, 3});
  ASSERT_GE(of3.size(), 2u);
  char lost[32];
  std::snprintf(lost, sizeof lost, "%08zu.jsonl", of3.front());
  ASSERT_TRUE(fs::remove(a3 / "units" / lost));
  const std::string progress = std::to_string(of3.size() - 1) + " of " + std::to_string(of3.size()) + " units";
  EXPECT_THAT(
      [&] {
        (void)merge_campaign_shards({a1, a2, a3}, out, false);
      },
      ThrowsMessage<tools::Error>(StartsWith(a3.string() + ": shard 3/3 is not finished (" + progress + ")")));
  EXPECT_FALSE(fs::exists(out));
  const CampaignState st = campaign_state({a1, a3});
  EXPECT_FALSE(st.complete());
  EXPECT_EQ(st.missing, (std::vector<std::uint32_t>{2}));
  ASSERT_EQ(st.shards.size(), 2u);
  EXPECT_EQ(st.shards[1].units_done, of3.size() - 1);
  EXPECT_EQ(st.shards[1].units, of3.size());
  EXPECT_FALSE(st.shards[1].running);
}

}  // namespace
}  // namespace arcpilot::sil
