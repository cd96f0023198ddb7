# Target tests (label `target`): the Cortex-M4F image, cross-built by this host
# build as an ExternalProject, run under qemu-system-arm against host golden vectors.
include(ExternalProject)

# The checker's input handling, no QEMU needed.
add_executable(target_budget_tests budget_test.cpp)
target_link_libraries(target_budget_tests PRIVATE arcpilot_cli_budget GTest::gmock GTest::gtest_main arcpilot_warnings)
target_compile_definitions(target_budget_tests PRIVATE
  ARCPILOT_BUDGETS_FILE="${PROJECT_SOURCE_DIR}/toolchain/budgets.json")
gtest_discover_tests(target_budget_tests TEST_PREFIX target. PROPERTIES LABELS unit)

if(NOT ARCPILOT_ARM_GXX OR NOT ARCPILOT_QEMU_ARM)
  message(FATAL_ERROR "arm-none-eabi-g++ or qemu-system-arm missing: run toolchain/bootstrap")
endif()

ExternalProject_Add(arcpilot_target_image
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${ARCPILOT_TARGET_BINARY_DIR}
  CMAKE_ARGS
    -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/toolchain/arm-none-eabi-cortex-m4f.cmake
    -DCMAKE_BUILD_TYPE=Release
  BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target arcpilot-fw-mps2-an386
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${ARCPILOT_TARGET_IMAGE})

add_executable(target_tests target_test.cpp)
target_link_libraries(target_tests PRIVATE arcpilot_target_harness arcpilot_image_flash arcpilot_blob_tools
  arcpilot_cli_budget GTest::gmock GTest::gtest_main arcpilot_warnings)
target_compile_definitions(target_tests PRIVATE
  ARCPILOT_TARGET_IMAGE="${ARCPILOT_TARGET_IMAGE}"
  ARCPILOT_TARGET_MAP="${ARCPILOT_TARGET_BINARY_DIR}/bin/arcpilot-fw-mps2-an386.map"
  ARCPILOT_QEMU="${ARCPILOT_QEMU_ARM}")
add_dependencies(target_tests arcpilot_target_image)
gtest_discover_tests(target_tests TEST_PREFIX target. PROPERTIES LABELS target)


# The budget checker end to end: image sections, heap symbols, self-test runs.
add_test(NAME target.budget COMMAND arcpilot budget --image ${ARCPILOT_TARGET_IMAGE})
set_tests_properties(target.budget PROPERTIES LABELS target)

# `arcpilot blob flash` end to end: the image's .weights section, read back with
# binutils, starts with exactly the blob's bytes; a bad blob leaves no output.
add_test(NAME target.BlobFlashCli
  COMMAND sh -c "set -e; rm -f \"$3\".*; \"$1\" blob new --random --seed 41 --type fixed --out \"$3.blob\" >/dev/null; \"$1\" blob flash --image \"$2\" --blob \"$3.blob\" --out \"$3.elf\"; arm-none-eabi-objcopy -O binary --only-section=.weights \"$3.elf\" \"$3.weights\"; cmp -n \$(stat -c %s \"$3.blob\") \"$3.blob\" \"$3.weights\"; printf junk > \"$3.bad\"; if \"$1\" blob flash --image \"$2\" --blob \"$3.bad\" --out \"$3.bad.elf\" 2>/dev/null; then exit 1; fi; test ! -e \"$3.bad.elf\""
    sh $<TARGET_FILE:arcpilot> ${ARCPILOT_TARGET_IMAGE} ${CMAKE_CURRENT_BINARY_DIR}/blob-flash-cli)
set_tests_properties(target.BlobFlashCli PROPERTIES LABELS target)

# Processor in the loop: SIL episodes flown by the image over SLCAN (pil_test.cpp).
add_executable(pil_tests pil_test.cpp)
target_link_libraries(pil_tests PRIVATE arcpilot_sil arcpilot_blob_tools arcpilot_host_io GTest::gmock GTest::gtest_main
  arcpilot_warnings)
target_compile_definitions(pil_tests PRIVATE
  ARCPILOT_TARGET_IMAGE="${ARCPILOT_TARGET_IMAGE}"
  ARCPILOT_FIXED_BLOB="${PROJECT_SOURCE_DIR}/firmware/weights/arc-fixed.bin")
add_dependencies(pil_tests arcpilot_target_image)
gtest_discover_tests(pil_tests TEST_PREFIX target. PROPERTIES LABELS target DISCOVERY_TIMEOUT 30)

# The watchdog resets a hung image, which boots and answers again (watchdog_test.py).
add_test(NAME target.WatchdogResetsAHungImage
  COMMAND ${ARCPILOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/watchdog_test.py ${ARCPILOT_QEMU_ARM} ${ARCPILOT_TARGET_IMAGE})
set_tests_properties(target.WatchdogResetsAHungImage PROPERTIES LABELS target TIMEOUT 60)
