# The offline trainer (trainer issue): nets, ARC/DDPG, exploration, evaluation,
# export, and the `train`/`eval` subcommands.
add_library(arcpilot_trainer_opt INTERFACE)
# The trainer's hot loop is dense float algebra: let the compiler use the host's
# vector units on these targets only.
# GCC 12 reports false maybe-uninitialized warnings inside its AVX-512 intrinsics
# when they are inlined into Eigen's kernels.
target_compile_options(arcpilot_trainer_opt INTERFACE -O3 -march=native -Wno-maybe-uninitialized)

add_library(arcpilot_trainer STATIC
  src/hparams.cpp)
target_include_directories(arcpilot_trainer PUBLIC include)
target_link_libraries(arcpilot_trainer
  PUBLIC Eigen3::Eigen arcpilot_world arcpilot_firmware
  PRIVATE arcpilot_warnings arcpilot_trainer_opt)
