# `arcpilot budget` (host): the CLI library arcpilot_cli_budget and what it needs.
# Included by tests/target/CMakeLists.txt (and safe to include again elsewhere).
include_guard(GLOBAL)
include(${CMAKE_CURRENT_LIST_DIR}/harness.cmake)
include(${PROJECT_SOURCE_DIR}/firmware/tools/image_flash.cmake)

# Where the host build's ExternalProject puts the cross build (tests/target).
set(ARCPILOT_TARGET_BINARY_DIR ${CMAKE_BINARY_DIR}/cortex-m4f)
set(ARCPILOT_TARGET_IMAGE ${ARCPILOT_TARGET_BINARY_DIR}/bin/arcpilot-fw-mps2-an386.elf)

add_library(arcpilot_cli_budget STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/budget.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/budget_cmd.cpp)
target_include_directories(arcpilot_cli_budget PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(arcpilot_cli_budget
  PUBLIC CLI11::CLI11 arcpilot_target_harness
  PRIVATE arcpilot_image_flash arcpilot_blob_tools arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings)
target_compile_definitions(arcpilot_cli_budget PRIVATE
  ARCPILOT_DEFAULT_IMAGE="${ARCPILOT_TARGET_IMAGE}"
  ARCPILOT_DEFAULT_BUDGETS="${PROJECT_SOURCE_DIR}/toolchain/budgets.json"
  ARCPILOT_DEFAULT_QEMU="$<IF:$<BOOL:${ARCPILOT_QEMU_ARM}>,${ARCPILOT_QEMU_ARM},>")
