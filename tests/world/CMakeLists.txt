arcpilot_no_coverage()  # outside the coverage report (toolchain/coverage)
add_executable(world_tests
  geometry_test.cpp
  motion_test.cpp
  episode_test.cpp
  start_test.cpp
  scenario_test.cpp
  generator_test.cpp
  envs_test.cpp)
target_link_libraries(world_tests PRIVATE arcpilot_world PkgConfig::TOMLPP GTest::gmock GTest::gtest_main arcpilot_warnings)
target_compile_definitions(world_tests PRIVATE ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(world_tests PROPERTIES LABELS unit)

# The CLI subcommands, run as a process (needs the whole arcpilot binary).
add_executable(world_cli_tests cli_test.cpp)
target_link_libraries(world_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json arcpilot_warnings)
target_compile_definitions(world_cli_tests PRIVATE ARCPILOT_CLI="$<TARGET_FILE:arcpilot>"
  ARCPILOT_MAKE_ENVS="$<TARGET_FILE:arcpilot-make-envs>" ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(world_cli_tests arcpilot arcpilot-make-envs)
gtest_discover_tests(world_cli_tests PROPERTIES LABELS integration)
