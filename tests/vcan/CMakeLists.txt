# vcan tests (label vcan): real SocketCAN on vcan0. Where the host kernel has no CAN
# they run in the QEMU VM of toolchain/vcan-vm (docs/VCAN.md); where it has, directly.
set(ARCPILOT_VCAN_RUNNER ${PROJECT_SOURCE_DIR}/toolchain/vcan-vm/run-in-vcan-vm)
# Test binaries that must run where vcan0 exists get the runner as their emulator:
# listing their tests needs no CAN, running one boots the VM (77 = no QEMU: skipped).
set(ARCPILOT_VCAN_EMULATOR
  ${ARCPILOT_PYTHON} ${ARCPILOT_VCAN_RUNNER} --timeout 150 --list-on-host --skip-if-no-qemu --)
# One VM uses both cores: run one at a time.
set(ARCPILOT_VCAN_TEST_PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 300 PROCESSORS 2)

# Host side: drives the runner and checks what comes back (can-utils smoke, runner contract).
add_executable(vcan_runner_tests runner_test.cpp)
target_link_libraries(vcan_runner_tests PRIVATE GTest::gtest_main arcpilot_warnings)
target_compile_definitions(vcan_runner_tests PRIVATE
  ARCPILOT_PYTHON="${ARCPILOT_PYTHON}"
  ARCPILOT_VCAN_RUNNER="${ARCPILOT_VCAN_RUNNER}"
  ARCPILOT_VCAN_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/scratch")
gtest_discover_tests(vcan_runner_tests TEST_PREFIX "vcan."
  PROPERTIES ${ARCPILOT_VCAN_TEST_PROPERTIES})

# Guest side: raw AF_CAN sockets on vcan0.
add_executable(vcan_socket_tests socketcan_test.cpp)
target_link_libraries(vcan_socket_tests PRIVATE GTest::gtest_main arcpilot_warnings)
set_target_properties(vcan_socket_tests PROPERTIES CROSSCOMPILING_EMULATOR "${ARCPILOT_VCAN_EMULATOR}")
gtest_discover_tests(vcan_socket_tests TEST_PREFIX "vcan."
  PROPERTIES ${ARCPILOT_VCAN_TEST_PROPERTIES})

# Guest side: the HAL's SocketCAN backend on vcan0.
add_executable(vcan_hal_tests hal_socketcan_test.cpp)
target_link_libraries(vcan_hal_tests PRIVATE arcpilot_hal_linux GTest::gtest_main arcpilot_warnings)
set_target_properties(vcan_hal_tests PROPERTIES CROSSCOMPILING_EMULATOR "${ARCPILOT_VCAN_EMULATOR}")
gtest_discover_tests(vcan_hal_tests TEST_PREFIX "vcan."
  PROPERTIES ${ARCPILOT_VCAN_TEST_PROPERTIES})

# Guest side: the acceptance-filter contract on SocketCAN, the body tests/hal runs
# on the loopback and the unix bus. One ctest entry, so one VM boot for all of it
# (gtest names the failing case).
add_executable(vcan_hal_filter_tests hal_socketcan_filter_test.cpp)
target_link_libraries(vcan_hal_filter_tests PRIVATE arcpilot_hal_linux GTest::gtest_main arcpilot_warnings)
set_target_properties(vcan_hal_filter_tests PROPERTIES CROSSCOMPILING_EMULATOR "${ARCPILOT_VCAN_EMULATOR}")
add_test(NAME vcan.HalCanFilter.SocketCanContract COMMAND vcan_hal_filter_tests)
set_tests_properties(vcan.HalCanFilter.SocketCanContract PROPERTIES ${ARCPILOT_VCAN_TEST_PROPERTIES})

# The SIL on real vcan0 with arcpilot-fw as its own process, candump recording.
add_test(NAME vcan.SilOverSocketCanEqualsLoopback
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sil_vcan.sh ${ARCPILOT_PYTHON} ${ARCPILOT_VCAN_RUNNER}
    $<TARGET_FILE:arcpilot> $<TARGET_FILE:arcpilot-fw> ${PROJECT_SOURCE_DIR}/sil/scenarios
    ${CMAKE_CURRENT_BINARY_DIR}/scratch/sil)
set_tests_properties(vcan.SilOverSocketCanEqualsLoopback PROPERTIES ${ARCPILOT_VCAN_TEST_PROPERTIES})

# The board image flies the SIL over Linux's own slcan driver: qemu-system-arm on the
# host, its UART0 the VM's ttyS1, slcand makes it slcan0 (sil_slcan.py, docs/VCAN.md).
add_test(NAME vcan.SilOverSlcanEqualsLoopback
  COMMAND ${ARCPILOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sil_slcan.py ${ARCPILOT_VCAN_RUNNER}
    $<TARGET_FILE:arcpilot> ${ARCPILOT_TARGET_IMAGE} ${PROJECT_SOURCE_DIR}/firmware/weights/arc-fixed.bin
    ${PROJECT_SOURCE_DIR}/sil/scenarios ${ARCPILOT_QEMU_ARM} ${CMAKE_CURRENT_BINARY_DIR}/scratch/slcan)
set_tests_properties(vcan.SilOverSlcanEqualsLoopback PROPERTIES ${ARCPILOT_VCAN_TEST_PROPERTIES} TIMEOUT 480)
