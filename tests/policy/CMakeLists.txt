add_executable(policy_tests reference_net.cpp policy_f32_test.cpp policy_fixed_test.cpp activation_test.cpp kernels_test.cpp)
target_link_libraries(policy_tests PRIVATE arcpilot_blob_tools arcpilot_firmware arcpilot_rng GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(policy_tests PROPERTIES LABELS unit)

if(ARCPILOT_BENCHMARKS)
  # Instruction counts under callgrind (not a test; see the file's header).
  add_executable(policy_count policy_count.cpp ${PROJECT_SOURCE_DIR}/firmware/bench/eigen_reference.cpp)
  target_include_directories(policy_count PRIVATE ${PROJECT_SOURCE_DIR}/firmware/bench)
  target_link_libraries(policy_count PRIVATE arcpilot_blob_tools arcpilot_firmware Eigen3::Eigen arcpilot_warnings)
  target_compile_options(policy_count PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-aggressive-loop-optimizations>)
endif()
