# Bare-metal backend for the MPS2-AN386 board (Cortex-M4F under qemu-system-arm):
# semihosting, SysTick time base, stack painting, and the HAL implementations.
add_library(arcpilot_hal_mps2 STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/semihost.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/systick.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/stack_paint.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/flash_sections.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/board.cpp)
target_include_directories(arcpilot_hal_mps2 PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(arcpilot_hal_mps2 PUBLIC arcpilot_hal_api PRIVATE arcpilot_firmware_flags)
target_compile_options(arcpilot_hal_mps2 PRIVATE -fstack-usage)
