// `arcpilot train` and `arcpilot eval`.
#pragma once

#include <CLI/CLI.hpp>

namespace arcpilot::cli {

void add_train_commands(CLI::App& app);

}  // namespace arcpilot::cli
