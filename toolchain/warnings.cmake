# Project warning flags. Firmware gets the strictest set; every project target
# treats warnings as errors.
add_library(arcpilot_warnings INTERFACE)
target_compile_options(arcpilot_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Werror)

add_library(arcpilot_firmware_flags INTERFACE)
target_link_libraries(arcpilot_firmware_flags INTERFACE arcpilot_warnings)
target_compile_options(arcpilot_firmware_flags INTERFACE
  -Wdouble-promotion -Wcast-align -Wnull-dereference
  -ffp-contract=off  # no implicit FMA: the f32 kernels say where they fuse
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
