# The Cortex-M4F image's self-test harness (golden vector writer, QEMU runner,
# output parser), used by tests/target and `arcpilot budget`; and the budget
# checker itself, the `arcpilot budget` subcommand.
add_library(arcpilot_target_harness STATIC src/golden_writer.cpp src/qemu_run.cpp src/selftest_log.cpp)
target_include_directories(arcpilot_target_harness PUBLIC include)
target_link_libraries(arcpilot_target_harness
  PUBLIC arcpilot_firmware arcpilot_target_format arcpilot_image_flash arcpilot_host_error
  PRIVATE arcpilot_rng arcpilot_host_io arcpilot_warnings)

add_library(arcpilot_cli_budget STATIC src/budget.cpp src/budget_cmd.cpp)
target_include_directories(arcpilot_cli_budget PUBLIC include)
target_link_libraries(arcpilot_cli_budget
  PUBLIC CLI11::CLI11 arcpilot_target_harness
  PRIVATE arcpilot_image_flash arcpilot_blob_tools arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings)
target_compile_definitions(arcpilot_cli_budget PRIVATE
  ARCPILOT_DEFAULT_IMAGE="${ARCPILOT_TARGET_IMAGE}"
  ARCPILOT_DEFAULT_BUDGETS="${PROJECT_SOURCE_DIR}/toolchain/budgets.json"
  ARCPILOT_DEFAULT_QEMU="$<IF:$<BOOL:${ARCPILOT_QEMU_ARM}>,${ARCPILOT_QEMU_ARM},>")
