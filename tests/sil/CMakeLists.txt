add_executable(sil_tests ode_dynamics_test.cpp)
target_link_libraries(sil_tests PRIVATE arcpilot_sil GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(sil_tests PROPERTIES LABELS unit)

add_executable(sil_campaign_tests sil_campaign_test.cpp)
target_link_libraries(sil_campaign_tests PRIVATE arcpilot_sil arcpilot_blob_tools GTest::gtest_main arcpilot_warnings)
target_compile_definitions(sil_campaign_tests PRIVATE ARCPILOT_FW_BINARY="$<TARGET_FILE:arcpilot-fw>")
add_dependencies(sil_campaign_tests arcpilot-fw)
gtest_discover_tests(sil_campaign_tests PROPERTIES LABELS integration)
include(${CMAKE_CURRENT_LIST_DIR}/faults.cmake OPTIONAL)

# can-utils and python3-canmatrix read the SIL's candump log with our DBC.
find_program(ARCPILOT_LOG2ASC log2asc REQUIRED)
add_test(NAME SilBusLog.ReadByCanUtilsAndCanmatrix
  COMMAND sh -c "rm -rf \"$1\" && \"$2\" blob new --random --seed 3 --type f32 --out \"$1.blob\" >/dev/null && \"$2\" sil --blob \"$1.blob\" --scenario env7 --episodes 2 --seed 4 --bus unix:\"$1.sock\" --out \"$1\" --quiet && ${ARCPILOT_PYTHON} \"$3\" \"$1\" \"$4\" \"$5\""
    sh ${CMAKE_CURRENT_BINARY_DIR}/interop-run $<TARGET_FILE:arcpilot>
    ${CMAKE_CURRENT_SOURCE_DIR}/bus_log_interop.py ${PROJECT_SOURCE_DIR}/firmware/protocol/arcpilot.dbc
    ${ARCPILOT_LOG2ASC})
set_tests_properties(SilBusLog.ReadByCanUtilsAndCanmatrix PROPERTIES LABELS integration)
