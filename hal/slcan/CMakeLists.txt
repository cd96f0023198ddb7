# SLCAN (Lawicel ASCII serial-line CAN): the line codec and the adapter-side
# command interpreter, shared by the Linux "slcan:PATH" backend and the MPS2
# board's UART CanBus. Built for host and Cortex-M4F alike, with the firmware
# flags (no exceptions, no RTTI; no heap, no stdio by construction).
add_library(arcpilot_hal_slcan STATIC
  src/codec.cpp
  src/device.cpp)
target_include_directories(arcpilot_hal_slcan PUBLIC include)
target_link_libraries(arcpilot_hal_slcan PUBLIC arcpilot_hal_api PRIVATE arcpilot_firmware_flags)
if(NOT ARCPILOT_HOST)
  target_compile_options(arcpilot_hal_slcan PRIVATE -fstack-usage)
endif()
