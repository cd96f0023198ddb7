# Host dependencies, found once for the whole build: Debian 12 packages only
# (toolchain/bootstrap installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Threads REQUIRED)
include(GoogleTest)

# Scripts name the interpreter that imports Debian's python3-* packages (SPEC §5).
set(ARCPILOT_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with matplotlib/canmatrix")
find_program(ARCPILOT_QEMU_ARM qemu-system-arm)
find_program(ARCPILOT_ARM_GXX arm-none-eabi-g++)
find_program(ARCPILOT_ARM_OBJCOPY arm-none-eabi-objcopy)
find_program(ARCPILOT_LOG2ASC log2asc REQUIRED)

# Where the host build's ExternalProject puts the Cortex-M4F cross build (tests/target).
set(ARCPILOT_TARGET_BINARY_DIR ${CMAKE_BINARY_DIR}/cortex-m4f)
set(ARCPILOT_TARGET_IMAGE ${ARCPILOT_TARGET_BINARY_DIR}/bin/arcpilot-fw-mps2-an386.elf)
