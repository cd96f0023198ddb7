#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <toml++/toml.h>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "arcpilot/tools/rng.hpp"
#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/scenario.hpp"

namespace arcpilot::world {
namespace {

using testing::AllOf;
using testing::Eq;
using testing::HasSubstr;
using testing::StartsWith;
using testing::ThrowsMessage;

// Line numbers matter: the error tests below name them.
const std::string kBase =
    "format = \"arcpilot-scenario\"\n"                                                // 1
    "version = 1\n"                                                                   // 2
    "name = \"t\"\n"                                                                  // 3
    "seed = 1\n"                                                                      // 4
    "\n"                                                                              // 5
    "[arena]\n"                                                                       // 6
    "size = 500.0\n"                                                                  // 7
    "\n"                                                                              // 8
    "[target]\n"                                                                      // 9
    "position = [300.0, 300.0]\n"                                                     // 10
    "speed = 0.0\n"                                                                   // 11
    "heading = 0.0\n"                                                                 // 12
    "\n"                                                                              // 13
    "[start]\n"                                                                       // 14
    "min_clearance = 10.0\n"                                                          // 15
    "min_target_distance = 100.0\n"                                                   // 16
    "\n"                                                                              // 17
    "[[circle]]\n"                                                                    // 18
    "center = [100.0, 100.0]\n"                                                       // 19
    "radius = 20.0\n"                                                                 // 20
    "\n"                                                                              // 21
    "[[polygon]]\n"                                                                   // 22
    "vertices = [[200.0, 200.0], [240.0, 200.0], [240.0, 240.0], [200.0, 240.0]]\n";  // 23

std::string replaced(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Loads `text`, expects it refused with exactly "t.toml:line: ..." containing `what`.
void expect_error(const std::string& text, int line, const std::string& what) {
  const std::string prefix = "t.toml:" + std::to_string(line) + ": ";
  EXPECT_THAT([&] { (void)load_scenario_text(text, "t.toml"); },
              ThrowsMessage<tools::Error>(AllOf(StartsWith(prefix), HasSubstr(what))));
}

bool loads(const std::string& text) {
  try {
    (void)load_scenario_text(text, "m.toml");
    return true;
  } catch (const tools::Error&) {
    return false;
  }
}

TEST(Scenario, BaseLoads) {
  const Layout l = load_scenario_text(kBase, "t.toml");
  EXPECT_EQ(l.name, "t");
  EXPECT_EQ(l.seed, 1u);
  EXPECT_EQ(l.circles.size(), 1u);
  ASSERT_EQ(l.polygons.size(), 1u);
  EXPECT_GT(polygon_area(l.polygons[0]), 0);  // CCW
  EXPECT_EQ(l.target.start, (Vec2{300, 300}));
  EXPECT_EQ(l.start_rule.region_max, (Vec2{500, 500}));
}

TEST(Scenario, ClockwisePolygonIsStoredCounterClockwise) {
  const Layout l = load_scenario_text(replaced("[[200.0, 200.0], [240.0, 200.0], [240.0, 240.0], [200.0, 240.0]]",
                                               "[[200.0, 200.0], [200.0, 240.0], [240.0, 240.0], [240.0, 200.0]]"),
                                      "t.toml");
  EXPECT_GT(polygon_area(l.polygons[0]), 0);
}

TEST(ScenarioErrors, Syntax) { expect_error(replaced("size = 500.0", "size = = 500"), 7, "TOML syntax error"); }

TEST(ScenarioErrors, UnknownKeys) {
  expect_error(replaced("\n[arena]", "colour = \"red\"\n[arena]"), 5, "unknown key 'colour' in the file");
  expect_error(replaced("radius = 20.0\n", "radius = 20.0\ncolour = 1\n"), 21, "unknown key 'colour' in [[circle]]");
  expect_error(replaced("speed = 0.0\n", "speed = 0.0\nsped = 1.0\n"), 12, "unknown key 'sped' in [target]");
  expect_error(replaced("size = 500.0\n", "size = 500.0\nwalls = true\n"), 8, "unknown key 'walls' in [arena]");
  expect_error(replaced("min_clearance = 10.0\n", "min_clearance = 10.0\nx = 1\n"), 16, "unknown key 'x' in [start]");
  expect_error(kBase + "holes = 2\n", 24, "unknown key 'holes' in [[polygon]]");
}

TEST(ScenarioErrors, MissingKeys) {
  expect_error(replaced("speed = 0.0\n", ""), 9, "missing key 'speed' in [target]");
  expect_error(replaced("radius = 20.0\n", ""), 18, "missing key 'radius' in [[circle]]");
  expect_error(replaced("name = \"t\"\n", ""), 1, "missing key 'name'");
  expect_error(replaced("seed = 1\n", ""), 1, "missing key 'seed'");
  expect_error(replaced("[start]\nmin_clearance = 10.0\nmin_target_distance = 100.0\n", ""), 1,
               "missing table [start]");
  expect_error(replaced("version = 1\n", ""), 1, "missing key 'version'");
}

TEST(ScenarioErrors, FormatAndVersion) {
  expect_error(replaced("version = 1", "version = 2"), 2, "unsupported version 2 (this build reads version 1)");
  expect_error(replaced("version = 1", "version = \"1\""), 2, "version must be an integer");
  expect_error(replaced("\"arcpilot-scenario\"", "\"other\""), 1, "format must be \"arcpilot-scenario\"");
  // A newer file's new keys are reported as a version problem, not unknown keys.
  expect_error(replaced("version = 1", "version = 2\nwind = 3.0"), 2, "unsupported version 2");
}

TEST(ScenarioErrors, Polygons) {
  const std::string square = "[[200.0, 200.0], [240.0, 200.0], [240.0, 240.0], [200.0, 240.0]]";
  expect_error(replaced(square, "[[200.0, 200.0], [240.0, 200.0], [220.0, 210.0], [240.0, 240.0], [200.0, 240.0]]"), 23,
               "non-convex polygon");
  expect_error(replaced(square, "[[200.0, 200.0], [240.0, 240.0], [240.0, 200.0], [200.0, 240.0]]"), 23,
               "self-intersecting polygon");
  expect_error(replaced(square, "[[200.0, 200.0], [240.0, 200.0]]"), 23, "polygon has 2 vertices (3 to 8 allowed)");
  expect_error(replaced(square,
                        "[[210, 200], [220, 200], [228, 205], [232, 215], [230, 225], [220, 232], [210, 232], "
                        "[202, 225], [200, 212]]"),
               23, "polygon has 9 vertices");
  expect_error(replaced(square, "[[200.0, 200.0], [220.0, 200.0], [240.0, 200.0], [220.0, 240.0]]"), 23, "collinear");
  expect_error(replaced(square, "[[510.0, 10.0], [520.0, 10.0], [515.0, 20.0]]"), 23,
               "polygon vertex (510, 10) is outside the arena");
  expect_error(replaced(square, "[[200.0, 200.0], [240.0], [240.0, 240.0]]"), 23, "must be a [x, y] pair");
}

TEST(ScenarioErrors, Circles) {
  expect_error(replaced("radius = 20.0", "radius = -5.0"), 20, "circle radius must be > 0");
  expect_error(replaced("radius = 20.0", "radius = 0"), 20, "circle radius must be > 0");
  expect_error(replaced("radius = 20.0", "radius = \"big\""), 20, "circle radius must be a number");
  expect_error(replaced("radius = 20.0", "radius = nan"), 20, "circle radius must be finite");
  expect_error(replaced("center = [100.0, 100.0]", "center = [490.0, 250.0]"), 18, "extends outside the arena");
  expect_error(replaced("[[circle]]\ncenter", "[circle]\ncenter"), 18, "'circle' must be an array of tables");
}

TEST(ScenarioErrors, Target) {
  expect_error(replaced("position = [300.0, 300.0]", "position = [100.0, 110.0]"), 10,
               "target position (100, 110) is inside circle 1");
  expect_error(replaced("position = [300.0, 300.0]", "position = [220.0, 220.0]"), 10,
               "target position (220, 220) is inside polygon 1");
  expect_error(replaced("position = [300.0, 300.0]", "position = [600.0, 10.0]"), 10, "is not inside the arena");
  expect_error(replaced("speed = 0.0", "speed = -1.0"), 11, "target speed must be in [0, 10] m/s (got -1)");
  expect_error(replaced("heading = 0.0", "heading = \"north\""), 12, "\"random\"");
  expect_error(replaced("size = 500.0", "size = -500.0"), 7, "arena size must be in [50, 1000] m (got -500)");
}

TEST(ScenarioErrors, StartRegion) {
  expect_error(replaced("min_target_distance = 100.0\n", "min_target_distance = 100.0\nregion = [10, 10, 5, 50]\n"), 17,
               "x_min < x_max");
  expect_error(replaced("min_target_distance = 100.0\n", "min_target_distance = 100.0\nregion = [10, 10, 600, 50]\n"),
               17, "inside the arena");
  expect_error(replaced("min_target_distance = 100.0\n", "min_target_distance = 100.0\nregion = [10, 10]\n"), 17,
               "[x_min, y_min, x_max, y_max]");
  const Layout ok = load_scenario_text(
      replaced("min_target_distance = 100.0\n", "min_target_distance = 100.0\nregion = [10, 20, 30, 40]\n"), "t.toml");
  EXPECT_EQ(ok.start_rule.region_min, (Vec2{10, 20}));
  EXPECT_EQ(ok.start_rule.region_max, (Vec2{30, 40}));
}

TEST(ScenarioErrors, UnreadableFile) {
  EXPECT_THAT([] { (void)load_scenario("/nonexistent/dir/x.toml"); },
              ThrowsMessage<tools::Error>(StartsWith("/nonexistent/dir/x.toml: cannot open scenario file")));
  EXPECT_THAT([] { (void)resolve_scenario("env99"); }, ThrowsMessage<tools::Error>(HasSubstr("no shipped scenario")));
}

TEST(Scenario, WriteThenReadGivesTheSameLayout) {
  for (const std::string& name : shipped_scenarios()) {
    const Layout a = resolve_scenario(name);
    const std::string text = scenario_to_toml(a);
    const Layout b = load_scenario_text(text, name + "-rewritten");
    EXPECT_EQ(scenario_to_toml(b), text);
    ASSERT_EQ(b.polygons.size(), a.polygons.size());
    for (std::size_t i = 0; i < a.polygons.size(); ++i) {
      ASSERT_EQ(b.polygons[i].v.size(), a.polygons[i].v.size());
      for (std::size_t k = 0; k < a.polygons[i].v.size(); ++k) {
        EXPECT_EQ(b.polygons[i].v[k], a.polygons[i].v[k]);
      }
    }
  }
}

// Names and descriptions reach terminals, plot titles and JSON: a control
// character is refused where it is written, not after the file was copied.
TEST(ScenarioErrors, ControlCharactersInNameOrDescription) {
  expect_error(replaced("name = \"t\"", "name = \"a\\bb\""), 3,
               "name must not contain control characters (U+0008 at byte 2)");
  expect_error(replaced("name = \"t\"", "name = \"t\\u0000\""), 3, "name must not contain control characters (U+0000");
  expect_error(replaced("name = \"t\"", "name = \"t\\u007f\""), 3, "(U+007F at byte 2)");
  expect_error(replaced("name = \"t\"", "name = \"t\\u0085\""), 3, "(U+0085 at byte 2)");
  expect_error(replaced("name = \"t\"", "name = \"t\"\ndescription = \"two\\nlines\""), 4,
               "description must not contain control characters (U+000A at byte 4)");
  expect_error(replaced("name = \"t\"", "name = \"t\"\ndescription = \"tab\\there\""), 4, "(U+0009 at byte 4)");
  expect_error(replaced("name = \"t\"", "name = \"t\"\ndescription = \"\"\"\nx\ny\"\"\""), 4,
               "description must not contain control characters (U+000A at byte 2)");
  // Printable text of any script is fine.
  const Layout ok = load_scenario_text(replaced("name = \"t\"", "name = \"Zürich \\\"☃\\\" \\\\ 'q' $x$\""), "t.toml");
  EXPECT_EQ(ok.name, "Zürich \"☃\" \\ 'q' $x$");
}

// Every number has a range (docs/SCENARIO_FORMAT.md, "Valid ranges"); a value
// outside it is a FILE:LINE error, never a layout that breaks later.
TEST(ScenarioErrors, NumbersOutOfRange) {
  expect_error(replaced("size = 500.0", "size = 1e308"), 7, "arena size must be in [50, 1000] m (got 1e+308)");
  expect_error(replaced("size = 500.0", "size = 49.9"), 7, "arena size must be in [50, 1000] m (got 49.9)");
  expect_error(replaced("size = 500.0", "size = 1001"), 7, "arena size must be in [50, 1000] m (got 1001)");
  expect_error(replaced("size = 500.0", "size = 1e400"), 7, "");  // toml++: out of range, or infinite
  expect_error(replaced("speed = 0.0", "speed = 10.5"), 11, "target speed must be in [0, 10] m/s (got 10.5)");
  expect_error(replaced("speed = 0.0", "speed = 1e300"), 11, "target speed must be in [0, 10] m/s");
  expect_error(replaced("heading = 0.0", "heading = 90"), 12,
               "target heading must be in [-6.28319, 6.28319] rad (got 90)");
  expect_error(replaced("heading = 0.0", "heading = -1e300"), 12, "target heading must be in");
  expect_error(replaced("min_clearance = 10.0", "min_clearance = 250.5"), 15,
               "start min_clearance must be in [0, 250] m (got 250.5)");
  expect_error(replaced("min_clearance = 10.0", "min_clearance = -1"), 15, "start min_clearance must be in [0, 250] m");
  expect_error(replaced("min_target_distance = 100.0", "min_target_distance = 1e9"), 16,
               "start min_target_distance must be in [0, 707.107] m (got 1e+09)");
  expect_error(replaced("seed = 1", "seed = -5"), 4, "seed must be an integer in [0, 9223372036854775807]");
  expect_error(replaced("seed = 1", "seed = 18446744073709551616"), 4, "TOML syntax error");
  expect_error(replaced("seed = 1", "seed = 1.5"), 4, "seed must be an integer");
  expect_error(replaced("name = \"t\"", "name = \"" + std::string(kScenarioNameMaxBytes + 1, 'n') + "\""), 3,
               "name is 65 bytes long (at most 64)");
  expect_error(replaced("name = \"t\"",
                        "name = \"t\"\ndescription = \"" + std::string(kScenarioDescriptionMaxBytes + 1, 'd') + "\""),
               4, "description is 257 bytes long (at most 256)");
  // A vertex list is counted before it is read.
  std::string many = "[";
  for (int i = 0; i < 10000; ++i) many += (i ? ", " : "") + std::string("[1.0, 1.0]");
  many += "]";
  expect_error(replaced("[[200.0, 200.0], [240.0, 200.0], [240.0, 240.0], [200.0, 240.0]]", many), 23,
               "polygon has 10000 vertices (3 to 8 allowed)");
  // Obstacles: at most kScenarioMaxObstacles; the first one too many is named.
  std::string circles = kBase;
  for (std::size_t i = 2; i <= kScenarioMaxObstacles + 1; ++i) {
    circles += "\n[[circle]]\ncenter = [400.0, 400.0]\nradius = 1.0\n";
  }
  EXPECT_THAT([&] { (void)load_scenario_text(circles, "t.toml"); },
              ThrowsMessage<tools::Error>(HasSubstr("too many obstacles (at most 256 circles and polygons)")));
  // The bounds themselves are valid.
  std::string edge = replaced("size = 500.0", "size = 1000");
  edge.replace(edge.find("speed = 0.0"), 11, "speed = 10");
  edge.replace(edge.find("heading = 0.0"), 13, "heading = -6.283185307179586");
  EXPECT_EQ(load_scenario_text(edge, "t.toml").size, kArenaSizeMax);
  EXPECT_NO_THROW((void)load_scenario_text(
      "format = \"arcpilot-scenario\"\nversion = 1\nname = \"s\"\nseed = 0\n[arena]\nsize = 50\n[target]\n"
      "position = [25.0, 25.0]\nspeed = 0\nheading = 0\n[start]\nmin_clearance = 25\nmin_target_distance = 70.7\n",
      "s.toml"));
}

TEST(ScenarioErrors, FileThatIsNotAScenario) {
  const std::string dir = std::string(ARCPILOT_SOURCE_DIR) + "/sil/scenarios";
  EXPECT_THAT([&] { (void)load_scenario(dir); },
              ThrowsMessage<tools::Error>(Eq(dir + ": is a directory, not a scenario file")));
  EXPECT_THAT([&] { (void)resolve_scenario(dir); },
              ThrowsMessage<tools::Error>(Eq(dir + ": is a directory, not a scenario file")));
  const std::string huge = kBase + std::string(kScenarioMaxFileBytes, '#') + "\n";
  EXPECT_THAT([&] { (void)load_scenario_text(huge, "big.toml"); },
              ThrowsMessage<tools::Error>(Eq("big.toml: " + std::to_string(huge.size()) +
                                             " bytes is larger than a scenario file may be (at most 1048576)")));
}

// The writer escapes what TOML requires, whatever a layout built in code holds;
// toml++ (and the plot script's tomllib) read the text back exactly.
TEST(Scenario, WriterEscapesEveryString) {
  Layout l;
  l.name =
      std::string("a\bb \"q\" back\\slash 'lit' Zürich ☃ \x01\x1f\x7f tab\t nl\n cr\r ") + std::string(1, '\0') + "end";
  l.description = "\"\"\" ''' # [x] = 1";
  l.target.start = {300, 300};
  const std::string text = scenario_to_toml(l);
  toml::table t;
  try {
    t = toml::parse(text);
  } catch (const toml::parse_error& e) {
    FAIL() << "written scenario is not TOML: " << e.description() << "\n" << text;
  }
  EXPECT_EQ(t["name"].value<std::string>(), l.name);
  EXPECT_EQ(t["description"].value<std::string>(), l.description);
  // The loader's verdict on it is about the name, not about the syntax.
  EXPECT_THAT([&] { (void)load_scenario_text(text, "w.toml"); },
              ThrowsMessage<tools::Error>(Eq("w.toml:3: name must not contain control characters (U+0008 at byte 2)")));
  l.name = "Zürich \"☃\" \\ 'q' $x$";
  EXPECT_TRUE(load_scenario_text(scenario_to_toml(l), "w.toml") == l);
}

// load -> write -> load gives the same layout: the shipped files, generated
// layouts of every family, and files that say the same thing in other TOML
// spellings; then random edits of the shipped files.
TEST(Scenario, RoundTripHoldsForEveryLoadableFile) {
  std::vector<std::string> texts;
  for (const std::string& name : shipped_scenarios()) {
    std::ifstream in(scenario_dir() / (name + ".toml"), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    texts.push_back(ss.str());
  }
  ASSERT_EQ(texts.size(), 8u);
  for (Family f : kAllFamilies) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      Rng rng(seed);
      texts.push_back(scenario_to_toml(generate_layout(f, seed % 2 == 0, rng)));
    }
  }
  Rng rng(7);
  for (int i = 0; i < 5; ++i) texts.push_back(scenario_to_toml(random_training_layout(rng)));
  texts.push_back(kBase);
  texts.push_back(
      replaced("name = \"t\"", "name = 'lit\\eral \"q\"'\ndescription = \"\"\"\\\n  Zürich ☃ $\\\\ \"\"\""));
  texts.push_back(replaced("seed = 1", "seed = 0x7fff_ffff_ffff_ffff"));
  texts.push_back(replaced("size = 500.0", "size = 5_00"));
  texts.push_back(replaced("center = [100.0, 100.0]", "center = [1e2, 0.1e3]"));
  texts.push_back(replaced("position = [300.0, 300.0]", "position = [300.00000000000006, 1e-300]"));
  texts.push_back(replaced("heading = 0.0", "heading = -0.0"));
  texts.push_back(replaced("heading = 0.0", "heading = \"random\""));
  texts.push_back(replaced("[[200.0, 200.0], [240.0, 200.0], [240.0, 240.0], [200.0, 240.0]]",
                           "[[200.0, 200.0], [200.0, 240.0], [240.0, 240.0], [240.0, 200.0]]"));
  texts.push_back(
      replaced("min_target_distance = 100.0\n", "min_target_distance = 100.0\nregion = [0, 0, 500, 500]\n"));
  texts.push_back(replaced("min_target_distance = 100.0\n",
                           "min_target_distance = 0.1\nregion = [0.1, 0.2, 0.30000000000000004, 499.99]\n"));
  for (std::size_t i = 0; i < texts.size(); ++i) {
    SCOPED_TRACE("text " + std::to_string(i) + ":\n" + texts[i]);
    ASSERT_NO_THROW((void)load_scenario_text(texts[i], "t.toml"));
    EXPECT_EQ(scenario_round_trip_error(texts[i]), "");
  }
  // Random byte edits of the shipped files: every mutant that loads round-trips.
  Rng mutate(2026);
  int loaded = 0;
  const std::string alphabet = "0123456789.-+eE_x\"'\\ \n[]=,#abnrtu";
  for (int i = 0; i < 3000; ++i) {
    std::string t = texts[static_cast<std::size_t>(mutate.uniform_int(0, 7))];
    for (int k = 0; k < 1 + i % 3; ++k) {
      const auto at = static_cast<std::size_t>(mutate.uniform_int(0, static_cast<std::int64_t>(t.size()) - 1));
      t[at] = alphabet[static_cast<std::size_t>(mutate.uniform_int(0, static_cast<std::int64_t>(alphabet.size()) - 1))];
    }
    if (loads(t)) ++loaded;
    ASSERT_EQ(scenario_round_trip_error(t), "") << t;
  }
  EXPECT_GT(loaded, 100);
}

TEST(ScenarioDoc, ExampleLoads) {
  std::ifstream in(std::string(ARCPILOT_SOURCE_DIR) + "/docs/SCENARIO_FORMAT.md");
  ASSERT_TRUE(in) << "docs/SCENARIO_FORMAT.md missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const auto begin = doc.find("<!-- example:begin -->\n```toml\n");
  const auto end = doc.find("```\n<!-- example:end -->");
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const auto from = begin + std::string("<!-- example:begin -->\n```toml\n").size();
  const std::string text = doc.substr(from, end - from);
  const Layout l = load_scenario_text(text, "SCENARIO_FORMAT.md example");
  EXPECT_EQ(l.name, "example");
  EXPECT_EQ(l.seed, 42u);
  EXPECT_EQ(l.circles.size(), 1u);
  EXPECT_EQ(l.polygons.size(), 1u);
  EXPECT_EQ(l.polygons[0].v.size(), 5u);
  EXPECT_DOUBLE_EQ(l.target.speed, 0.8);
  EXPECT_TRUE(l.target.random_heading);
  EXPECT_EQ(l.start_rule.region_max, (Vec2{250, 250}));
  // The written form of the example is byte-identical to the documented text.
  EXPECT_EQ(scenario_to_toml(l), text);
}

}  // namespace
}  // namespace arcpilot::world
