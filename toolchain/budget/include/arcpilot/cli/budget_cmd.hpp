// `arcpilot budget`: every SPEC §6 figure beside its budget; non-zero exit when
// one is exceeded (docs/TARGET.md, "Budgets").
#pragma once

#include <CLI/CLI.hpp>

namespace arcpilot::cli {
void add_budget_commands(CLI::App& app);
}  // namespace arcpilot::cli
