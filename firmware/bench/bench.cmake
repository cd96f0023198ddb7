# arcpilot-bench: the control-step benchmarks (Google Benchmark). Same build
# type and flags as the firmware library; the Eigen reference gets no extra flags.
# firmware/ is configured before the top level finds host packages.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(benchmark REQUIRED)
add_executable(arcpilot-bench
  ${CMAKE_CURRENT_LIST_DIR}/control_step_bench.cpp
  ${CMAKE_CURRENT_LIST_DIR}/eigen_reference.cpp)
target_link_libraries(arcpilot-bench PRIVATE arcpilot_firmware arcpilot_blob_tools arcpilot_hal_linux
  arcpilot_world Eigen3::Eigen benchmark::benchmark arcpilot_warnings)
