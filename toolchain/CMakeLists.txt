# Host tools at the top of the layering: the budget checker, and `arcpilot`, the
# command line that assembles every component's subcommands.
add_subdirectory(budget)

add_executable(arcpilot cli/main.cpp)
target_link_libraries(arcpilot PRIVATE CLI11::CLI11 arcpilot_host_io arcpilot_cli_scenario arcpilot_cli_blob
  arcpilot_cli_train arcpilot_cli_sil arcpilot_cli_budget arcpilot_warnings)
