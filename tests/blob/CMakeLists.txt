add_executable(blob_tests crc32_test.cpp blob_reader_test.cpp blob_golden_test.cpp shipped_blobs_test.cpp)
target_link_libraries(blob_tests PRIVATE arcpilot_blob_tools arcpilot_firmware nlohmann_json::nlohmann_json GTest::gtest_main arcpilot_warnings)
target_compile_definitions(blob_tests PRIVATE ARCPILOT_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  ARCPILOT_WEIGHTS_DIR="${PROJECT_SOURCE_DIR}/firmware/weights")
gtest_discover_tests(blob_tests PROPERTIES LABELS unit)
