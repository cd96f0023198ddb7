add_executable(sil_tests ode_dynamics_test.cpp)
target_link_libraries(sil_tests PRIVATE arcpilot_sil GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(sil_tests PROPERTIES LABELS unit)

add_executable(sil_campaign_tests sil_campaign_test.cpp)
target_link_libraries(sil_campaign_tests PRIVATE arcpilot_sil arcpilot_blob_tools GTest::gtest_main arcpilot_warnings)
target_compile_definitions(sil_campaign_tests PRIVATE ARCPILOT_FW_BINARY="$<TARGET_FILE:arcpilot-fw>")
add_dependencies(sil_campaign_tests arcpilot-fw)
gtest_discover_tests(sil_campaign_tests PROPERTIES LABELS integration)
