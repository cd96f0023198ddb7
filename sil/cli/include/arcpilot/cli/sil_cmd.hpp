#pragma once

#include <CLI/CLI.hpp>

namespace arcpilot::cli {
// `arcpilot sil`: a SIL campaign with the firmware over a CAN bus.
void add_sil_commands(CLI::App& app);
}  // namespace arcpilot::cli
