# HAL Linux backends: frame conversion, loopback, Unix-socket bus, SLCAN line, acceptance filter, flash file.
add_executable(test_hal frame_linux_test.cpp loopback_test.cpp unix_bus_test.cpp can_filter_test.cpp weight_storage_test.cpp
  slcan_bus_test.cpp)
target_link_libraries(test_hal PRIVATE arcpilot_hal_linux GTest::gtest_main Threads::Threads arcpilot_warnings)
gtest_discover_tests(test_hal PROPERTIES LABELS unit)

# SLCAN codec and adapter side (hal/slcan), on their own: no Linux backend needed.
add_executable(test_hal_slcan slcan_codec_test.cpp slcan_device_test.cpp)
target_link_libraries(test_hal_slcan PRIVATE arcpilot_hal_slcan GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(test_hal_slcan PROPERTIES LABELS unit)
