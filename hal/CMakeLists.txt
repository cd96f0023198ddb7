# The hardware abstraction: interfaces (header-only) and one backend set per platform.
add_library(arcpilot_hal_api INTERFACE)
target_include_directories(arcpilot_hal_api INTERFACE include)

# SLCAN codec and adapter side: both platforms (the Linux backend and the board use it).
add_subdirectory(slcan)

if(ARCPILOT_HOST)
  add_subdirectory(linux)
else()
  add_subdirectory(mps2)
endif()
