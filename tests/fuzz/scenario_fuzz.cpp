// The scenario loader on arbitrary text: either a FILE:LINE error naming the
// file, or a layout that round-trips (world::scenario_round_trip_error: written
// back as `eval --trajectories` and `sil --out` keep it, it loads equal and
// writes the same text again). A rejected input is a tools::Error; any other
// exception escapes and is a finding.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "arcpilot/tools/error.hpp"
#include "arcpilot/world/scenario.hpp"
#include "fuzz_check.hpp"

namespace world = arcpilot::world;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)world::load_scenario_text(text, "fuzz.toml");
  } catch (const arcpilot::tools::Error& e) {
    FUZZ_CHECK(std::string_view(e.what()).rfind("fuzz.toml", 0) == 0);
    return 0;
  }
  const std::string broken = world::scenario_round_trip_error(text);
  if (!broken.empty()) std::fprintf(stderr, "%s\n", broken.c_str());
  FUZZ_CHECK(broken.empty());
  return 0;
}
