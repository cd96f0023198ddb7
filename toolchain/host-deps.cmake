# Host dependencies: Debian 12 packages only (toolchain/bootstrap installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Threads REQUIRED)

# Scripts name the interpreter that imports Debian's python3-* packages (SPEC §5).
set(ARCPILOT_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with matplotlib/canmatrix")
include(GoogleTest)
