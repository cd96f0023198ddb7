add_executable(sil_tests ode_dynamics_test.cpp)
target_link_libraries(sil_tests PRIVATE arcpilot_sil GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(sil_tests PROPERTIES LABELS unit)
