cmake_minimum_required(VERSION 3.25)
project(arcpilot VERSION 0.1.0 LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every executable lands in build/<preset>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(toolchain/warnings.cmake)

option(ARCPILOT_BENCHMARKS "build the benchmarks (Google Benchmark; measure-budgets needs them)" ON)
# gcov counters where toolchain/coverage reports: firmware/, hal/ and the tests
# and tools that reach them. sil/, trainer/ and their tests call
# arcpilot_no_coverage(): instrumenting them doubles their build and adds
# nothing to that report.
option(ARCPILOT_COVERAGE "instrument for gcov (the debug preset)" OFF)
option(ARCPILOT_FUZZ "link the tests/fuzz targets with libFuzzer (clang; the fuzz preset)" OFF)

# A cross build (Cortex-M4F) has no host libraries: it builds hal/ and firmware/ only.
if(CMAKE_CROSSCOMPILING)
  set(ARCPILOT_HOST OFF)
else()
  set(ARCPILOT_HOST ON)
endif()

# Host builds: one instruction set for every target, so an inline firmware
# kernel has one definition in every object (ODR) and the benchmark measures
# the code the SIL runs. x86-64-v3 (AVX2, FMA) selects the host SIMD kernels.
# Contraction stays off: firmware arithmetic is exactly as written, so host and
# Cortex-M4F round the same way (the trainer's own math opts back in).
if(ARCPILOT_HOST)
  set(ARCPILOT_HOST_ARCH "x86-64-v3" CACHE STRING "-march of every host target (x86-64-v3: the AVX2/FMA kernels)")
  add_compile_options(-march=${ARCPILOT_HOST_ARCH} -ffp-contract=off)
  include(toolchain/host-deps.cmake)
  enable_testing()
endif()

# The layers, bottom up (docs/ARCHITECTURE.md): each folder includes only the
# ones before it, which toolchain/check-layering enforces.
function(arcpilot_no_coverage)
  get_directory_property(opts COMPILE_OPTIONS)
  list(REMOVE_ITEM opts --coverage)
  set_directory_properties(PROPERTIES COMPILE_OPTIONS "${opts}")
endfunction()
if(ARCPILOT_COVERAGE)
  add_compile_options(--coverage)
endif()

add_subdirectory(hal)
add_subdirectory(firmware)
if(ARCPILOT_HOST)
  add_subdirectory(sil)
  add_subdirectory(trainer)
  add_subdirectory(toolchain)
  add_subdirectory(tests)
endif()
