# The offline trainer: nets, ARC/DDPG, exploration, evaluation,
# export, and the `train`/`eval` subcommands.
arcpilot_no_coverage()  # outside the coverage report (toolchain/coverage)
add_library(arcpilot_trainer_opt INTERFACE)
# The trainer's hot loop is dense float algebra, at the build's one host
# instruction set (x86-64-v3 by default: AVX2/FMA; not native, so one binary
# also runs under the vcan VM's CPU model). Unlike firmware code, the trainer
# lets GCC contract a*b+c into FMA (GCC's C++ default): the shipped blobs were
# trained so at x86-64-v3 and reproduce byte for byte there.
# GCC 12 reports false maybe-uninitialized warnings inside vector intrinsics
# when they are inlined into Eigen's kernels. The sanitized Debug build keeps
# -O1: at -O3, ASan and coverage make the Eigen files a third of CI's build.
target_compile_options(arcpilot_trainer_opt INTERFACE $<IF:$<CONFIG:Debug>,-O1,-O3> -march=${ARCPILOT_HOST_ARCH} -ffp-contract=fast
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

add_library(arcpilot_trainer STATIC
  src/hparams.cpp
  src/replay.cpp
  src/sensor_path.cpp
  src/trainer.cpp
  src/export.cpp
  src/evaluate.cpp)
target_include_directories(arcpilot_trainer PUBLIC include)
target_link_libraries(arcpilot_trainer
  PUBLIC Eigen3::Eigen arcpilot_world arcpilot_firmware arcpilot_sil
  PRIVATE arcpilot_host_io arcpilot_warnings arcpilot_trainer_opt)

# These define firmware functions (inline ones the compiler emitted): each copy
# must round as the firmware's own objects do, whichever the linker keeps. None
# does float work of the trainer's own. toolchain/check-fp-contract (ctest
# trainer.ContractedObjectsDefineNoFirmwareCode) fails when another file needs to
# be here, so the list cannot drift.
set_source_files_properties(src/evaluate.cpp src/export.cpp cli/train_cmd.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

add_library(arcpilot_cli_train STATIC cli/train_cmd.cpp)
target_include_directories(arcpilot_cli_train PUBLIC cli/include)
target_link_libraries(arcpilot_cli_train PUBLIC CLI11::CLI11
  PRIVATE arcpilot_trainer arcpilot_blob_tools arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings arcpilot_trainer_opt)
target_compile_definitions(arcpilot_cli_train PRIVATE
  ARCPILOT_PYTHON="${ARCPILOT_PYTHON}"
  ARCPILOT_TRAINER_PLOT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plot")

if(ARCPILOT_BENCHMARKS)
  add_executable(trainer-bench bench/bench_update.cpp)
  target_link_libraries(trainer-bench PRIVATE arcpilot_trainer benchmark::benchmark arcpilot_warnings arcpilot_trainer_opt)
endif()
