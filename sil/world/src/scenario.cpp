#include "arcpilot/world/scenario.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/toml_read.hpp"

#ifndef ARCPILOT_SCENARIO_DIR_DEFAULT
#define ARCPILOT_SCENARIO_DIR_DEFAULT "sil/scenarios"
#endif

namespace arcpilot::world {
namespace {

constexpr std::string_view kFormat = "arcpilot-scenario";

using toml_read::check_keys;
using toml_read::fail;
using toml_read::require;
using toml_read::require_table;
using toml_read::text_value;

std::string fmt_g(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string fmt_point(Vec2 p) {
  std::ostringstream s;
  s << "(" << p.x << ", " << p.y << ")";
  return s.str();
}

double number(const toml::node& n, std::string_view what) {
  if (!n.is_number()) fail(n, std::string(what) + " must be a number");
  const double v = n.value<double>().value_or(std::nan(""));
  if (!std::isfinite(v)) fail(n, std::string(what) + " must be finite");
  return v;
}

double positive(const toml::node& n, std::string_view what) {
  const double v = number(n, what);
  if (!(v > 0)) fail(n, std::string(what) + " must be > 0 (got " + fmt_g(v) + ")");
  return v;
}

// A number in [lo, hi] (the ranges of docs/SCENARIO_FORMAT.md).
double number_in(const toml::node& n, std::string_view what, double lo, double hi, std::string_view unit) {
  const double v = number(n, what);
  if (!(v >= lo && v <= hi)) {
    fail(n, std::string(what) + " must be in [" + fmt_g(lo) + ", " + fmt_g(hi) + "] " + std::string(unit) + " (got " +
                fmt_g(v) + ")");
  }
  return v;
}

Vec2 point(const toml::node& n, std::string_view what) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != 2) fail(n, std::string(what) + " must be a [x, y] pair of numbers");
  return {number(*a->get(0), what), number(*a->get(1), what)};
}

Layout parse(const toml::table& root) {
  toml_read::check_header(root, kFormat, kScenarioVersion);
  check_keys(root,
             {"format", "version", "name", "description", "seed", "arena", "target", "start", "circle", "polygon"},
             "the file");
  Layout l;
  l.name = text_value(require(root, "name", "the file"), "name", kScenarioNameMaxBytes, true);
  if (const toml::node* d = root.get("description")) {
    l.description = text_value(*d, "description", kScenarioDescriptionMaxBytes, false);
  }
  const toml::node& seed = require(root, "seed", "the file");
  if (!seed.is_integer() || seed.as_integer()->get() < 0 || seed.as_integer()->get() > kScenarioSeedMax) {
    fail(seed, "seed must be an integer in [0, " + std::to_string(kScenarioSeedMax) + "]");
  }
  l.seed = static_cast<std::uint64_t>(seed.as_integer()->get());

  const toml::table& arena = require_table(root, "arena");
  check_keys(arena, {"size"}, "[arena]");
  l.size = number_in(require(arena, "size", "[arena]"), "arena size", kArenaSizeMin, kArenaSizeMax, "m");
  const auto in_arena = [&](Vec2 p) { return p.x >= 0 && p.x <= l.size && p.y >= 0 && p.y <= l.size; };
  const auto count_obstacle = [&](const toml::node& at) {
    if (l.obstacle_count() >= kScenarioMaxObstacles) {
      fail(at, "too many obstacles (at most " + std::to_string(kScenarioMaxObstacles) + " circles and polygons)");
    }
  };

  // Each table of the [[key]] array, counted against the obstacle limit; the key
  // may be absent, but not anything other than an array of tables.
  const auto each_obstacle = [&](const std::string& key, std::initializer_list<std::string_view> keys,
                                 const auto& body) {
    const toml::node* n = root.get(key);
    if (!n) return;
    const std::string brackets = "[[" + key + "]]";
    const toml::array* arr = n->as_array();
    if (!arr || !arr->is_array_of_tables()) fail(*n, "'" + key + "' must be an array of tables (" + brackets + ")");
    for (const toml::node& e : *arr) {
      const toml::table& t = *e.as_table();
      count_obstacle(t);
      check_keys(t, keys, brackets);
      body(t, brackets);
    }
  };
  each_obstacle("circle", {"center", "radius"}, [&](const toml::table& t, const std::string& where) {
    Circle c;
    c.c = point(require(t, "center", where), "circle center");
    const toml::node& r = require(t, "radius", where);
    c.r = positive(r, "circle radius");
    if (c.c.x - c.r < 0 || c.c.x + c.r > l.size || c.c.y - c.r < 0 || c.c.y + c.r > l.size) {
      fail(t, "circle at " + fmt_point(c.c) + " with radius " + fmt_g(c.r) + " extends outside the arena [0, " +
                  fmt_g(l.size) + "]");
    }
    l.circles.push_back(c);
  });
  each_obstacle("polygon", {"vertices"}, [&](const toml::table& t, const std::string& where) {
    const toml::node& vn = require(t, "vertices", where);
    const toml::array* va = vn.as_array();
    if (!va) fail(vn, "polygon vertices must be an array of [x, y] pairs");
    if (va->size() < static_cast<std::size_t>(kPolygonMinVertices) ||
        va->size() > static_cast<std::size_t>(kPolygonMaxVertices)) {
      fail(vn, "polygon has " + std::to_string(va->size()) + " vertices (" + std::to_string(kPolygonMinVertices) +
                   " to " + std::to_string(kPolygonMaxVertices) + " allowed)");
    }
    Polygon p;
    for (const toml::node& v : *va) {
      const Vec2 q = point(v, "polygon vertex");
      if (!in_arena(q)) fail(v, "polygon vertex " + fmt_point(q) + " is outside the arena");
      p.v.push_back(q);
    }
    if (std::string err = normalise_polygon(p); !err.empty()) fail(vn, err);
    l.polygons.push_back(std::move(p));
  });

  const toml::table& target = require_table(root, "target");
  check_keys(target, {"position", "speed", "heading"}, "[target]");
  const toml::node& pos = require(target, "position", "[target]");
  l.target.start = point(pos, "target position");
  const Vec2 tp = l.target.start;
  if (!(tp.x > 0 && tp.x < l.size && tp.y > 0 && tp.y < l.size)) {
    fail(pos, "target position " + fmt_point(tp) + " is not inside the arena");
  }
  for (std::size_t i = 0; i < l.circles.size(); ++i) {
    if (norm(l.target.start - l.circles[i].c) <= l.circles[i].r) {
      fail(pos, "target position " + fmt_point(l.target.start) + " is inside circle " + std::to_string(i + 1));
    }
  }
  for (std::size_t i = 0; i < l.polygons.size(); ++i) {
    if (inside_polygon(l.polygons[i], l.target.start)) {
      fail(pos, "target position " + fmt_point(l.target.start) + " is inside polygon " + std::to_string(i + 1));
    }
  }
  l.target.speed = number_in(require(target, "speed", "[target]"), "target speed", 0, kTargetSpeedMax, "m/s");
  const toml::node& heading = require(target, "heading", "[target]");
  if (heading.is_string()) {
    if (heading.as_string()->get() != "random") fail(heading, "target heading must be a number (rad) or \"random\"");
    l.target.random_heading = true;
  } else {
    l.target.heading = number_in(heading, "target heading", -kTargetHeadingMax, kTargetHeadingMax, "rad");
  }

  const toml::table& start = require_table(root, "start");
  check_keys(start, {"min_clearance", "min_target_distance", "region"}, "[start]");
  // No point is farther than size / 2 from every wall, or than the diagonal from the target.
  l.start_rule.min_clearance =
      number_in(require(start, "min_clearance", "[start]"), "start min_clearance", 0, l.size / 2, "m");
  l.start_rule.min_target_distance = number_in(require(start, "min_target_distance", "[start]"),
                                               "start min_target_distance", 0, l.size * std::sqrt(2.0), "m");
  l.start_rule.region_min = {0, 0};
  l.start_rule.region_max = {l.size, l.size};
  if (const toml::node* rn = start.get("region")) {
    const toml::array* ra = rn->as_array();
    if (!ra || ra->size() != 4) fail(*rn, "start region must be [x_min, y_min, x_max, y_max]");
    std::array<double, 4> r{};
    for (std::size_t i = 0; i < 4; ++i) r[i] = number(*ra->get(i), "start region");
    const Vec2 lo{r[0], r[1]}, hi{r[2], r[3]};
    if (!(lo.x < hi.x && lo.y < hi.y)) fail(*rn, "start region must have x_min < x_max and y_min < y_max");
    if (!in_arena(lo) || !in_arena(hi)) fail(*rn, "start region must lie inside the arena");
    l.start_rule.region_min = lo;
    l.start_rule.region_max = hi;
  }
  return l;
}

std::string fmt_num(double v) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  std::string s(buf.data(), res.ptr);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string fmt_pair(Vec2 p) {
  std::string s = "[";
  s.append(fmt_num(p.x)).append(", ").append(fmt_num(p.y)).append("]");
  return s;
}

// toml++'s own serialiser: a basic string with every quote, backslash and
// control character escaped (non-ASCII text is kept as UTF-8).
std::string toml_string(std::string_view s) {
  const toml::value<std::string> v{std::string(s)};
  std::ostringstream out;
  out << toml::toml_formatter{v, toml::format_flags::allow_unicode_strings};
  return out.str();
}

}  // namespace

Layout load_scenario_text(std::string_view text, std::string_view name) {
  return toml_read::parse_text(text, name, kScenarioMaxFileBytes, "scenario file", parse);
}

Layout load_scenario(const std::filesystem::path& file) {
  const auto fail_on = [&file](const std::string& what) { throw tools::Error(file.string() + ": " + what); };
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) fail_on("is a directory, not a scenario file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail_on(std::string("cannot open scenario file (") + std::strerror(errno) + ")");
  // Read at most one byte more than a scenario may have (a FIFO or device need not end).
  std::string text(kScenarioMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) fail_on(std::string("cannot read scenario file (") + std::strerror(errno) + ")");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kScenarioMaxFileBytes) {
    fail_on("more than " + std::to_string(kScenarioMaxFileBytes) + " bytes, larger than a scenario file may be");
  }
  return load_scenario_text(text, file.string());
}

std::string scenario_round_trip_error(std::string_view text) {
  Layout a, b;
  try {
    a = load_scenario_text(text, "input");
  } catch (const tools::Error&) {
    return {};
  }
  const std::string written = scenario_to_toml(a);
  try {
    b = load_scenario_text(written, "written");
  } catch (const tools::Error& e) {
    return std::string("the written form does not load: ") + e.what();
  }
  if (!(b == a)) return "the written form loads to a different layout";
  if (scenario_to_toml(b) != written) return "writing the reloaded layout gives different text";
  return {};
}

std::string scenario_to_toml(const Layout& l) {
  std::ostringstream o;
  o << "format = \"" << kFormat << "\"\n";
  o << "version = " << kScenarioVersion << "\n";
  o << "name = " << toml_string(l.name) << "\n";
  if (!l.description.empty()) o << "description = " << toml_string(l.description) << "\n";
  o << "seed = " << l.seed << "\n\n";
  o << "[arena]\nsize = " << fmt_num(l.size) << "\n\n";
  o << "[target]\nposition = " << fmt_pair(l.target.start) << "\n";
  o << "speed = " << fmt_num(l.target.speed) << "\n";
  o << "heading = " << (l.target.random_heading ? std::string("\"random\"") : fmt_num(l.target.heading)) << "\n\n";
  const StartRule& r = l.start_rule;
  o << "[start]\nmin_clearance = " << fmt_num(r.min_clearance) << "\n";
  o << "min_target_distance = " << fmt_num(r.min_target_distance) << "\n";
  if (!(r.region_min == Vec2{0, 0} && r.region_max == Vec2{l.size, l.size})) {
    o << "region = [" << fmt_num(r.region_min.x) << ", " << fmt_num(r.region_min.y) << ", " << fmt_num(r.region_max.x)
      << ", " << fmt_num(r.region_max.y) << "]\n";
  }
  for (const Circle& c : l.circles) {
    o << "\n[[circle]]\ncenter = " << fmt_pair(c.c) << "\nradius = " << fmt_num(c.r) << "\n";
  }
  for (const Polygon& p : l.polygons) {
    o << "\n[[polygon]]\nvertices = [";
    for (std::size_t i = 0; i < p.v.size(); ++i) o << (i ? ", " : "") << fmt_pair(p.v[i]);
    o << "]\n";
  }
  return o.str();
}

std::filesystem::path scenario_dir() {
  if (const char* env = std::getenv("ARCPILOT_SCENARIO_DIR"); env && *env) return env;
  return ARCPILOT_SCENARIO_DIR_DEFAULT;
}

std::vector<std::string> shipped_scenarios() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(scenario_dir(), ec)) {
    if (e.is_regular_file() && e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::optional<std::filesystem::path> find_scenario(std::string_view name_or_path) {
  std::error_code ec;
  const std::filesystem::path given(name_or_path);
  if (std::filesystem::is_regular_file(given, ec)) return given;
  const bool plain_name =
      !name_or_path.empty() && name_or_path.find('/') == std::string_view::npos && given.extension().empty();
  if (plain_name) {
    const std::filesystem::path shipped = scenario_dir() / (std::string(name_or_path) + ".toml");
    if (std::filesystem::is_regular_file(shipped, ec)) return shipped;
  }
  if (std::filesystem::exists(given, ec)) return given;
  return std::nullopt;
}

Layout resolve_scenario(std::string_view name_or_path) {
  if (const auto path = find_scenario(name_or_path)) return load_scenario(*path);
  throw tools::Error(std::string(name_or_path) + ": no such scenario file and no shipped scenario of that name in " +
                     scenario_dir().string());
}

}  // namespace arcpilot::world
