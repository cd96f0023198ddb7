#pragma once

#include <CLI/CLI.hpp>

namespace arcpilot::cli {
// `arcpilot campaign plan|run|merge|status|submit`: campaign files, sharded
// runs, merging, and Slurm job arrays (docs/CAMPAIGN_FORMAT.md).
void add_campaign_commands(CLI::App& app);
}  // namespace arcpilot::cli
