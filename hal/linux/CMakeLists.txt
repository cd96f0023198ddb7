# Linux backends of the HAL: SocketCAN, Unix-socket bus, loopback, clock, flash file, log.
add_library(arcpilot_hal_linux STATIC
  src/can_frame_linux.cpp
  src/loopback.cpp
  src/open_bus.cpp
  src/platform.cpp
  src/socketcan.cpp
  src/unix_bus.cpp)
target_include_directories(arcpilot_hal_linux PUBLIC include)
target_link_libraries(arcpilot_hal_linux PUBLIC arcpilot_hal_api PRIVATE arcpilot_warnings)
