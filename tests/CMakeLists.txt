# Each component owns a test folder; ctest runs them all (labels: unit, integration,
# target, vcan, slurm, fuzz). Helpers every folder may use live in tests/support
# (#include "support/temp_dir.hpp").
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
foreach(part support world blob policy control protocol hal trainer sil target vcan slurm fuzz)
  add_subdirectory(${part})
endforeach()
