# Bare-metal backend for the MPS2-AN386 board (Cortex-M4F under qemu-system-arm):
# semihosting, SysTick time base, stack painting, and the HAL implementations.
add_library(arcpilot_hal_mps2 STATIC
  src/semihost.cpp
  src/systick.cpp
  src/stack_paint.cpp
  src/flash_sections.cpp
  src/board.cpp)
target_include_directories(arcpilot_hal_mps2 PUBLIC include)
target_link_libraries(arcpilot_hal_mps2 PUBLIC arcpilot_hal_api PRIVATE arcpilot_firmware_flags)
target_compile_options(arcpilot_hal_mps2 PRIVATE -fstack-usage)
