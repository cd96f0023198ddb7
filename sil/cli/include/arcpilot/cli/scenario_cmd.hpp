// `arcpilot scenario show|list|render`: inspect and plot scenario files.
#pragma once

#include <CLI/CLI.hpp>

namespace arcpilot::cli {

void add_scenario_commands(CLI::App& app);

}  // namespace arcpilot::cli
