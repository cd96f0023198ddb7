# Fault injection through a real bus into arcpilot-fw and the in-process FlightApp
# (issue 5, "Bad input and faults"). Included from tests/sil/CMakeLists.txt.
add_executable(sil_fault_tests ${CMAKE_CURRENT_LIST_DIR}/fault_injection_test.cpp)
target_link_libraries(sil_fault_tests PRIVATE arcpilot_sil arcpilot_blob_tools GTest::gtest_main arcpilot_warnings)
target_compile_definitions(sil_fault_tests PRIVATE ARCPILOT_FW_BINARY="$<TARGET_FILE:arcpilot-fw>")
add_dependencies(sil_fault_tests arcpilot-fw)
gtest_discover_tests(sil_fault_tests PROPERTIES LABELS integration)
