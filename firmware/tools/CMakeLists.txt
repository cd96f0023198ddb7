# Host-only firmware tools. One policy for every host command's files, signals
# and integer flags (docs/SIL.md, "Outputs and failures"); random blobs, the
# quantiser; the ELF reader and the image flasher; the `arcpilot blob` CLI.
# The host side's one random generator (header only): the world, the trainer,
# random blobs, tests and benchmarks share it.
add_library(arcpilot_rng INTERFACE)
target_include_directories(arcpilot_rng INTERFACE include)

# The host side's one error type, tools::Error (header only).
add_library(arcpilot_host_error INTERFACE)
target_include_directories(arcpilot_host_error INTERFACE include)

add_library(arcpilot_host_io STATIC src/files.cpp src/stop.cpp src/sha256.cpp)
target_include_directories(arcpilot_host_io PUBLIC include)
target_link_libraries(arcpilot_host_io PUBLIC CLI11::CLI11 arcpilot_host_error PRIVATE arcpilot_warnings)

add_library(arcpilot_blob_tools STATIC src/blob_tools.cpp)
target_include_directories(arcpilot_blob_tools PUBLIC include)
target_link_libraries(arcpilot_blob_tools PUBLIC arcpilot_firmware arcpilot_rng arcpilot_host_error PRIVATE arcpilot_host_io arcpilot_warnings)

# Reading the Cortex-M4F image (ELF32 ARM) and patching a blob into it
# (objcopy --update-section), verified by reading it back.
add_library(arcpilot_image_flash STATIC src/elf_image.cpp src/image_flash.cpp)
target_include_directories(arcpilot_image_flash PUBLIC include)
target_link_libraries(arcpilot_image_flash PUBLIC arcpilot_host_error PRIVATE arcpilot_firmware arcpilot_blob_tools arcpilot_host_io
  arcpilot_warnings)
if(ARCPILOT_ARM_OBJCOPY)
  target_compile_definitions(arcpilot_image_flash PRIVATE ARCPILOT_OBJCOPY="${ARCPILOT_ARM_OBJCOPY}")
endif()

add_library(arcpilot_cli_blob STATIC cli/blob_cmd.cpp)
target_include_directories(arcpilot_cli_blob PUBLIC include)
target_link_libraries(arcpilot_cli_blob PUBLIC CLI11::CLI11
  PRIVATE arcpilot_blob_tools arcpilot_image_flash arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings)
