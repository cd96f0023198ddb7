# Linux backends of the HAL: SocketCAN, Unix-socket bus, loopback, clock, flash file, log.
add_library(arcpilot_hal_linux STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/can_frame_linux.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/loopback.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/open_bus.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/platform.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/socketcan.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/unix_bus.cpp)
target_include_directories(arcpilot_hal_linux PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(arcpilot_hal_linux PUBLIC arcpilot_hal_api PRIVATE arcpilot_warnings)
