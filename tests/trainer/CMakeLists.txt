arcpilot_no_coverage()  # outside the coverage report (toolchain/coverage)
add_executable(trainer-tests
  test_nets.cpp
  test_export.cpp)
target_link_libraries(trainer-tests PRIVATE arcpilot_trainer GTest::gtest_main arcpilot_warnings arcpilot_trainer_opt)
gtest_discover_tests(trainer-tests TEST_PREFIX "trainer." PROPERTIES LABELS unit)
