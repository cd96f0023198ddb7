# Bare-metal backend for the MPS2-AN386 board (Cortex-M4F under qemu-system-arm):
# semihosting, SysTick time base, stack painting, UART0 with SLCAN on it (the
# board's CAN link), the wake timer, the watchdog, and the HAL implementations.
add_library(arcpilot_hal_mps2 STATIC
  src/semihost.cpp
  src/systick.cpp
  src/stack_paint.cpp
  src/flash_sections.cpp
  src/board.cpp
  src/cmsdk_uart.cpp
  src/slcan_uart_bus.cpp
  src/wake_timer.cpp
  src/watchdog.cpp)
target_include_directories(arcpilot_hal_mps2 PUBLIC include)
target_link_libraries(arcpilot_hal_mps2 PUBLIC arcpilot_hal_api arcpilot_hal_slcan PRIVATE arcpilot_firmware_flags)
target_compile_options(arcpilot_hal_mps2 PRIVATE -fstack-usage)
