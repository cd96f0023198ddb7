# arcpilot-bench: the control-step benchmarks (Google Benchmark). Same build
# type and flags as the firmware library; the Eigen reference gets no extra flags.
add_executable(arcpilot-bench control_step_bench.cpp eigen_reference.cpp)
target_link_libraries(arcpilot-bench PRIVATE arcpilot_firmware arcpilot_blob_tools arcpilot_hal_linux
  Eigen3::Eigen benchmark::benchmark arcpilot_warnings)
