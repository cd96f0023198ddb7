# CAN protocol: codec, decoder, DBC, FlightApp, and arcpilot-fw as a process.
add_executable(test_protocol codec_test.cpp decoder_test.cpp decoder_fuzz_test.cpp dbc_test.cpp)
target_link_libraries(test_protocol PRIVATE arcpilot_firmware arcpilot_rng GTest::gtest_main arcpilot_warnings)
target_compile_definitions(test_protocol PRIVATE
  ARCPILOT_PROTOCOL_TOOL="$<TARGET_FILE:arcpilot-protocol>"
  ARCPILOT_DBC_FILE="${PROJECT_SOURCE_DIR}/firmware/protocol/arcpilot.dbc"
  ARCPILOT_CHECK_DBC="${CMAKE_CURRENT_SOURCE_DIR}/check_dbc.py"
  ARCPILOT_PYTHON="${ARCPILOT_PYTHON}")
add_dependencies(test_protocol arcpilot-protocol)
gtest_discover_tests(test_protocol PROPERTIES LABELS unit)

add_executable(test_protocol_fw fw_process_test.cpp)
target_link_libraries(test_protocol_fw PRIVATE arcpilot_firmware arcpilot_blob_tools arcpilot_hal_linux
  GTest::gtest_main arcpilot_warnings)
target_compile_definitions(test_protocol_fw PRIVATE ARCPILOT_FW_EXE="$<TARGET_FILE:arcpilot-fw>")
add_dependencies(test_protocol_fw arcpilot-fw)
gtest_discover_tests(test_protocol_fw PROPERTIES LABELS integration)

add_executable(test_protocol_app flight_app_test.cpp)
target_link_libraries(test_protocol_app PRIVATE arcpilot_firmware arcpilot_blob_tools arcpilot_hal_linux arcpilot_rng
  GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(test_protocol_app PROPERTIES LABELS unit)
