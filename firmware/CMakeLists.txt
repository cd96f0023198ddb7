# The flight software. The core library builds for the host and for Cortex-M4F
# with no host library; the host-only targets (the Linux process, the blob
# tools and CLI, benchmarks) and the image are subfolders.
add_library(arcpilot_firmware STATIC
  src/version.cpp
  # weight blob (format, reader, writer, CRC) and policy inference
  src/crc32.cpp
  src/blob.cpp
  src/blob_writer.cpp
  src/activation_tables.cpp
  src/policy.cpp
  # control core: observation, history, limiter, state machine, orbit tracker, controller
  src/observation.cpp
  src/history.cpp
  src/limiter.cpp
  src/state_machine.cpp
  src/det_math.cpp
  src/orbit_tracker.cpp
  src/controller.cpp
  # CAN protocol: codec, bus decoder, and the main loop over the HAL
  src/can_codec.cpp
  src/bus_decoder.cpp
  src/flight_app.cpp)
target_include_directories(arcpilot_firmware PUBLIC include)
if(NOT ARCPILOT_HOST)
  # The image's flash is tight (docs/TARGET.md): the guard's geometry and the
  # frame traffic around the step are not the network's hot path, so they are
  # built for size, not unrolled.
  set_source_files_properties(src/orbit_tracker.cpp src/flight_app.cpp src/can_codec.cpp PROPERTIES COMPILE_OPTIONS -Os)
endif()
target_link_libraries(arcpilot_firmware PUBLIC arcpilot_hal_api PRIVATE arcpilot_firmware_flags)

# The self-test's golden-vector format, shared by the image and the host harness.
add_library(arcpilot_target_format INTERFACE)
target_include_directories(arcpilot_target_format INTERFACE target/include)

if(ARCPILOT_HOST)
  add_subdirectory(tools)  # blob tools, ELF reader and flasher, host I/O, `arcpilot blob`
  add_subdirectory(host)   # arcpilot-fw, arcpilot-protocol
  if(ARCPILOT_BENCHMARKS)
    add_subdirectory(bench)  # arcpilot-bench
  endif()
else()
  add_subdirectory(target) # the Cortex-M4F image
endif()
