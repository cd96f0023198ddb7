# The shared test helpers (tests/support) have their own tests.
add_executable(support_tests temp_dir_test.cpp)
target_link_libraries(support_tests PRIVATE GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(support_tests PROPERTIES LABELS unit)
