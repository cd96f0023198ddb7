# The SIL harness: dynamics (kinematic, ODE), how an episode reaches the firmware
# (in process or over CAN in lockstep), the episode loop, campaigns and plots.
add_library(arcpilot_sil STATIC
  src/dynamics.cpp
  src/kinematic_dynamics.cpp
  src/ode_dynamics.cpp
  src/candump_log.cpp
  src/lockstep.cpp
  src/flight_computer.cpp
  src/episode.cpp
  src/summary.cpp
  src/plot.cpp
  src/firmware_process.cpp
  src/target_image.cpp
  src/campaign.cpp
  src/campaign_file.cpp
  src/campaign_shard.cpp
  src/campaign_slurm.cpp
  src/fault_bus.cpp
  src/map_shield.cpp
  src/hostile_pilot.cpp)
target_include_directories(arcpilot_sil PUBLIC include)
target_link_libraries(arcpilot_sil
  PUBLIC arcpilot_host_error arcpilot_world arcpilot_firmware arcpilot_blob_tools arcpilot_hal_api arcpilot_hal_linux PkgConfig::ODE
         nlohmann_json::nlohmann_json
  PRIVATE arcpilot_host_io arcpilot_image_flash arcpilot_warnings)
target_compile_definitions(arcpilot_sil PRIVATE
  ARCPILOT_DEFAULT_TARGET_IMAGE="${ARCPILOT_TARGET_IMAGE}"
  ARCPILOT_PYTHON="${ARCPILOT_PYTHON}"
  ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(ARCPILOT_BENCHMARKS)
  add_executable(sil-bench ${PROJECT_SOURCE_DIR}/sil/bench/sil_bench.cpp)
  target_link_libraries(sil-bench PRIVATE arcpilot_sil arcpilot_blob_tools benchmark::benchmark arcpilot_warnings)
  target_compile_definitions(sil-bench PRIVATE ARCPILOT_FW_BINARY="$<TARGET_FILE:arcpilot-fw>")
  add_dependencies(sil-bench arcpilot-fw)
endif()
