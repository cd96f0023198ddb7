# Host-only firmware targets: blob tools and CLI, the Linux firmware process, benchmarks.
include(${CMAKE_CURRENT_SOURCE_DIR}/tools/tools.cmake OPTIONAL)  # blob writer/quantiser/CLI
include(${CMAKE_CURRENT_SOURCE_DIR}/host/host.cmake OPTIONAL)    # arcpilot-fw
include(${CMAKE_CURRENT_SOURCE_DIR}/bench/bench.cmake OPTIONAL)  # arcpilot-bench
