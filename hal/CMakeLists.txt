# The hardware abstraction: interfaces (header-only) and one backend set per platform.
add_library(arcpilot_hal_api INTERFACE)
target_include_directories(arcpilot_hal_api INTERFACE include)

if(ARCPILOT_HOST)
  include(${CMAKE_CURRENT_SOURCE_DIR}/linux/linux.cmake OPTIONAL)
else()
  include(${CMAKE_CURRENT_SOURCE_DIR}/mps2/mps2.cmake OPTIONAL)
endif()
