add_executable(world_tests
  geometry_test.cpp
  motion_test.cpp
  episode_test.cpp
  start_test.cpp
  scenario_test.cpp
  generator_test.cpp
  envs_test.cpp)
target_link_libraries(world_tests PRIVATE arcpilot_world GTest::gtest_main arcpilot_warnings)
target_compile_definitions(world_tests PRIVATE ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(world_tests PROPERTIES LABELS unit)
