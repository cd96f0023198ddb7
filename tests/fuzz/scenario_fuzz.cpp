// The scenario loader on arbitrary text. Either a FILE:LINE error, or a layout
// that, written back with scenario_to_toml, loads to the same layout and writes
// the same text again (the files `eval --trajectories` and `sil --out` keep).
#include <cstdint>
#include <string>
#include <string_view>

#include "arcpilot/world/scenario.hpp"
#include "fuzz_check.hpp"

namespace world = arcpilot::world;

namespace {

bool same(const world::Layout& a, const world::Layout& b) {
  if (a.name != b.name || a.description != b.description || a.size != b.size || a.seed != b.seed) return false;
  if (a.circles.size() != b.circles.size() || a.polygons.size() != b.polygons.size()) return false;
  for (std::size_t i = 0; i < a.circles.size(); ++i) {
    if (!(a.circles[i].c == b.circles[i].c) || a.circles[i].r != b.circles[i].r) return false;
  }
  for (std::size_t i = 0; i < a.polygons.size(); ++i) {
    if (a.polygons[i].v != b.polygons[i].v) return false;
  }
  const auto& ta = a.target;
  const auto& tb = b.target;
  if (!(ta.start == tb.start) || ta.speed != tb.speed || ta.heading != tb.heading ||
      ta.random_heading != tb.random_heading) {
    return false;
  }
  const auto& sa = a.start_rule;
  const auto& sb = b.start_rule;
  return sa.min_clearance == sb.min_clearance && sa.min_target_distance == sb.min_target_distance &&
         sa.region_min == sb.region_min && sa.region_max == sb.region_max;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const world::LoadResult r = world::load_scenario_text(text, "fuzz.toml");
  if (!r.ok()) {
    FUZZ_CHECK(r.error.rfind("fuzz.toml", 0) == 0);  // the error names the file
    return 0;
  }
  const std::string written = world::scenario_to_toml(*r.layout);
  const world::LoadResult back = world::load_scenario_text(written, "written.toml");
  if (!back.ok()) std::fprintf(stderr, "%s\n", back.error.c_str());
  FUZZ_CHECK(back.ok());
  FUZZ_CHECK(same(*r.layout, *back.layout));
  FUZZ_CHECK(world::scenario_to_toml(*back.layout) == written);
  return 0;
}
