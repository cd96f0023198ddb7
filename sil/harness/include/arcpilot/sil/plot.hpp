// Runs the plotting scripts (matplotlib, under the Python that imports Debian's
// python3-* packages) and turns every failure into one clear line.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace arcpilot::sil {

// Folder holding the plot scripts (sil/plot); $ARCPILOT_PLOT_DIR overrides.
std::filesystem::path plot_dir();

// Runs `python script args...`; false with a reason (missing interpreter or
// script, matplotlib not importable, the script's failure).
bool run_plot(const std::string& script, const std::vector<std::string>& args, std::string& error);

}  // namespace arcpilot::sil
