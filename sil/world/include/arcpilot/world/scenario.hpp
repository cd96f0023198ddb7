// Scenario files: the versioned TOML format of docs/SCENARIO_FORMAT.md.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "arcpilot/tools/error.hpp"
#include "arcpilot/world/layout.hpp"

namespace arcpilot::world {

// A fully checked layout; what is wrong throws tools::Error "file:line: what".
Layout load_scenario(const std::filesystem::path& file);
// `name` is what error messages call the text (usually its file name).
Layout load_scenario_text(std::string_view text, std::string_view name);

// The layout as a version-1 scenario file; load_scenario_text reads it back equal.
std::string scenario_to_toml(const Layout& layout);

// The round-trip property, for tests and fuzzers: when `text` loads, the file
// scenario_to_toml writes from it loads to an equal layout, and writing that
// again gives the same text. Empty when the property holds (or `text` does not
// load at all); otherwise what broke.
std::string scenario_round_trip_error(std::string_view text);

// Folder of the shipped scenarios: $ARCPILOT_SCENARIO_DIR, else sil/scenarios of
// the source tree this was built from.
std::filesystem::path scenario_dir();
// Shipped scenario names (file stems in scenario_dir()), sorted.
std::vector<std::string> shipped_scenarios();
// An existing file path, or a shipped name ("env7" -> scenario_dir()/env7.toml);
// any other existing path (a directory, a FIFO) too, so that loading it says why.
std::optional<std::filesystem::path> find_scenario(std::string_view name_or_path);
// find_scenario then load_scenario; an unknown name is an error too.
Layout resolve_scenario(std::string_view name_or_path);

}  // namespace arcpilot::world
