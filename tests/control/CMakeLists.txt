# Control core unit tests: observation, history, limiter, state machine.
add_executable(control_unit_tests
  observation_test.cpp
  history_test.cpp
  limiter_test.cpp
  state_machine_test.cpp)
target_link_libraries(control_unit_tests PRIVATE arcpilot_firmware GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(control_unit_tests PROPERTIES LABELS unit)
