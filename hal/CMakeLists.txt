# The hardware abstraction: interfaces (header-only) and one backend set per platform.
add_library(arcpilot_hal_api INTERFACE)
target_include_directories(arcpilot_hal_api INTERFACE include)

if(ARCPILOT_HOST)
  add_subdirectory(linux)
else()
  add_subdirectory(mps2)
endif()
