# The world model (SPEC §1-§2): host C++, linked by the trainer, the SIL and the CLI.
add_library(arcpilot_world STATIC
  src/geometry.cpp
  src/kinematics.cpp
  src/target.cpp
  src/sensors.cpp
  src/episode.cpp
  src/start.cpp
  src/scenario.cpp
  src/toml_read.cpp
  src/generator.cpp)
target_include_directories(arcpilot_world PUBLIC include)
target_link_libraries(arcpilot_world PUBLIC arcpilot_firmware arcpilot_rng arcpilot_host_error PkgConfig::TOMLPP PRIVATE arcpilot_warnings)
target_compile_definitions(arcpilot_world PRIVATE
  ARCPILOT_SCENARIO_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/sil/scenarios")

# Writes the shipped sil/scenarios/env*.toml (run by hand; the files are committed).
add_executable(arcpilot-make-envs tools/make_envs.cpp)
target_link_libraries(arcpilot-make-envs PRIVATE arcpilot_world arcpilot_warnings)
