# The `scenario`, `sil` and `campaign` subcommands of the host CLI, each a library exporting
# add_<name>_commands(CLI::App&) from <arcpilot/cli/<name>_cmd.hpp>.
add_library(arcpilot_cli_scenario STATIC scenario_cmd.cpp)
target_include_directories(arcpilot_cli_scenario PUBLIC include)
target_link_libraries(arcpilot_cli_scenario PUBLIC CLI11::CLI11
  PRIVATE arcpilot_world arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings)
target_compile_definitions(arcpilot_cli_scenario PRIVATE
  ARCPILOT_PYTHON="${ARCPILOT_PYTHON}"
  ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_library(arcpilot_cli_sil STATIC sil_cmd.cpp campaign_cmd.cpp)
target_include_directories(arcpilot_cli_sil PUBLIC include)
target_link_libraries(arcpilot_cli_sil PUBLIC CLI11::CLI11 PRIVATE arcpilot_sil arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings)
