# Linux backends of the HAL: SocketCAN, Unix-socket bus, SLCAN serial line, loopback, clock, flash file, log.
add_library(arcpilot_hal_linux STATIC
  src/can_frame_linux.cpp
  src/loopback.cpp
  src/open_bus.cpp
  src/platform.cpp
  src/slcan_bus.cpp
  src/socketcan.cpp
  src/unix_bus.cpp)
target_include_directories(arcpilot_hal_linux PUBLIC include)
target_link_libraries(arcpilot_hal_linux PUBLIC arcpilot_hal_api arcpilot_hal_slcan PRIVATE arcpilot_warnings)
