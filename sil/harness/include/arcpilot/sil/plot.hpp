// Runs the plotting scripts (matplotlib, under the Python that imports Debian's
// python3-* packages) and turns every failure into one clear line (tools::Error).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "arcpilot/tools/error.hpp"

namespace arcpilot::sil {

// Folder holding the plot scripts (sil/plot); $ARCPILOT_PLOT_DIR overrides.
std::filesystem::path plot_dir();

// Runs `python script args...` (no shell); throws the reason (missing
// interpreter or script, matplotlib not importable, the script's failure).
void run_python_script(const std::filesystem::path& script, const std::vector<std::string>& args);
// The same for a script in plot_dir().
void run_plot(const std::string& script, const std::vector<std::string>& args);

// plot_run.py for a run folder: trajectories.png and tracking.png are drawn into
// a temporary folder inside `out_dir` and renamed into place only when the
// script succeeded, so a failed or interrupted plot leaves no half-written PNG.
void plot_run_into(const std::filesystem::path& scenario_toml, const std::filesystem::path& trajectories_csv,
                   const std::filesystem::path& out_dir);

}  // namespace arcpilot::sil
