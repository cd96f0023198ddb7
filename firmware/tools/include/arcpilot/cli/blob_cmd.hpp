// `arcpilot blob ...`: new, verify, info, quantize (and room for more).
#pragma once

#include <CLI/CLI.hpp>

namespace arcpilot::cli {

void add_blob_commands(CLI::App& app);
// The `blob` subcommand (created on first call), for components adding their own
// blob subcommands (e.g. `flash`).
CLI::App* blob_subcommand(CLI::App& app);

}  // namespace arcpilot::cli
