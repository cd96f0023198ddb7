# Host library: the self-test harness for the Cortex-M4F image (golden vector
# writer, QEMU runner, output parser). Used by tests/target and `arcpilot budget`.
include_guard(GLOBAL)
include(${CMAKE_CURRENT_LIST_DIR}/elf.cmake)
add_library(arcpilot_target_harness STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/golden_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/qemu_run.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/selftest_log.cpp)
target_include_directories(arcpilot_target_harness PUBLIC
  ${CMAKE_CURRENT_LIST_DIR}/include
  ${PROJECT_SOURCE_DIR}/firmware/target/include
  ${PROJECT_SOURCE_DIR}/sil/world/include)
target_link_libraries(arcpilot_target_harness PUBLIC arcpilot_firmware arcpilot_elf_image PRIVATE arcpilot_warnings)
find_program(ARCPILOT_QEMU_ARM qemu-system-arm)
