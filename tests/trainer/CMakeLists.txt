arcpilot_no_coverage()  # outside the coverage report (toolchain/coverage)
add_executable(trainer-tests
  test_nets.cpp
  test_export.cpp)
target_link_libraries(trainer-tests PRIVATE arcpilot_trainer GTest::gmock GTest::gtest_main arcpilot_warnings arcpilot_trainer_opt)
# They call firmware code (blob checks, names): no contraction, as in the trainer's
# own list (trainer/CMakeLists.txt).
set_source_files_properties(test_nets.cpp test_export.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
gtest_discover_tests(trainer-tests TEST_PREFIX "trainer." PROPERTIES LABELS unit)

# No trainer object compiled with contraction defines firmware code (the ODR
# rounding hazard of docs/ARCHITECTURE.md), and the check does catch one.
add_test(NAME trainer.ContractedObjectsDefineNoFirmwareCode
  COMMAND ${ARCPILOT_PYTHON} ${PROJECT_SOURCE_DIR}/toolchain/check-fp-contract ${CMAKE_BINARY_DIR})
add_test(NAME trainer.FpContractCheckCatchesFirmwareCode
  COMMAND ${ARCPILOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fp_contract_check_test.py
    ${PROJECT_SOURCE_DIR}/toolchain/check-fp-contract $<TARGET_FILE:arcpilot_firmware>)
set_tests_properties(trainer.ContractedObjectsDefineNoFirmwareCode trainer.FpContractCheckCatchesFirmwareCode
  PROPERTIES LABELS unit)
