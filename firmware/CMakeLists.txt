# The flight software. The core library builds for the host and for Cortex-M4F
# with no host library; host-only tools and the Linux process are separate targets.
add_library(arcpilot_firmware STATIC src/version.cpp)
target_include_directories(arcpilot_firmware PUBLIC include)
target_link_libraries(arcpilot_firmware PUBLIC arcpilot_hal_api PRIVATE arcpilot_firmware_flags)

include(${CMAKE_CURRENT_SOURCE_DIR}/model.cmake OPTIONAL)    # blob, policy inference
include(${CMAKE_CURRENT_SOURCE_DIR}/control.cmake OPTIONAL)  # observation, limiter, state machine, protocol
if(ARCPILOT_HOST)
  include(${CMAKE_CURRENT_SOURCE_DIR}/host.cmake OPTIONAL)   # arcpilot-fw process, blob CLI, bench
else()
  include(${CMAKE_CURRENT_SOURCE_DIR}/target.cmake OPTIONAL) # Cortex-M4F image
endif()
