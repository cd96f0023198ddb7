# Control core unit tests: observation, history, limiter, state machine, orbit tracker, rule controller and shield, its math, controller.
add_executable(control_unit_tests
  observation_test.cpp
  history_test.cpp
  limiter_test.cpp
  state_machine_test.cpp
  controller_test.cpp
  orbit_tracker_test.cpp
  rule_controller_test.cpp
  det_math_test.cpp)
target_link_libraries(control_unit_tests PRIVATE arcpilot_firmware arcpilot_blob_tools GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(control_unit_tests PROPERTIES LABELS unit)

# The allocation-free proof: global operator new replaced, the malloc family
# wrapped at link time for every object in the executable (firmware library included).
add_executable(control_alloc_free_test alloc_free_test.cpp alloc_hook.cpp)
target_link_libraries(control_alloc_free_test PRIVATE arcpilot_firmware arcpilot_blob_tools arcpilot_rng GTest::gtest_main arcpilot_warnings)
target_link_options(control_alloc_free_test PRIVATE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=aligned_alloc -Wl,--wrap=posix_memalign)
gtest_discover_tests(control_alloc_free_test PROPERTIES LABELS unit)
