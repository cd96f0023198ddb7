# The host CLI `arcpilot`. Each component contributes its subcommands as a library
# target arcpilot_cli_<name> exporting add_<name>_commands(CLI::App&) from
# <arcpilot/cli/<name>_cmd.hpp>; the ones that exist are linked in.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenario_cmd.cpp)
  add_library(arcpilot_cli_scenario STATIC scenario_cmd.cpp)
  target_include_directories(arcpilot_cli_scenario PUBLIC include)
  target_link_libraries(arcpilot_cli_scenario PUBLIC CLI11::CLI11
    PRIVATE arcpilot_world arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings)
  target_compile_definitions(arcpilot_cli_scenario PRIVATE
    ARCPILOT_PYTHON="${ARCPILOT_PYTHON}"
    ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

add_library(arcpilot_cli_sil STATIC sil_cmd.cpp)
target_include_directories(arcpilot_cli_sil PUBLIC include)
target_link_libraries(arcpilot_cli_sil PUBLIC CLI11::CLI11 PRIVATE arcpilot_sil arcpilot_host_io arcpilot_warnings)

add_executable(arcpilot main.cpp)
target_link_libraries(arcpilot PRIVATE CLI11::CLI11 arcpilot_host_io arcpilot_warnings)
foreach(name scenario blob train sil budget)
  if(TARGET arcpilot_cli_${name})
    target_link_libraries(arcpilot PRIVATE arcpilot_cli_${name})
    string(TOUPPER ${name} upper)
    target_compile_definitions(arcpilot PRIVATE ARCPILOT_CLI_${upper}=1)
  endif()
endforeach()
