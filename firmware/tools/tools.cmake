# Host-only blob tools: files, random blobs, quantiser, and the `arcpilot blob` CLI.
set(_tools ${CMAKE_CURRENT_LIST_DIR})
# firmware/ is configured before the top level finds host packages.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# One policy for every host command's files, signals and integer flags
# (docs/SIL.md, "Outputs and failures"): input files, staged outputs, stop signals.
add_library(arcpilot_host_io STATIC ${_tools}/src/files.cpp ${_tools}/src/stop.cpp)
target_include_directories(arcpilot_host_io PUBLIC ${_tools}/include)
target_link_libraries(arcpilot_host_io PUBLIC CLI11::CLI11 PRIVATE arcpilot_warnings)

add_library(arcpilot_blob_tools STATIC ${_tools}/src/blob_tools.cpp)
target_include_directories(arcpilot_blob_tools PUBLIC ${_tools}/include)
target_link_libraries(arcpilot_blob_tools PUBLIC arcpilot_firmware PRIVATE arcpilot_world arcpilot_host_io arcpilot_warnings)

include(${_tools}/image_flash.cmake)

add_library(arcpilot_cli_blob STATIC ${_tools}/cli/blob_cmd.cpp)
target_include_directories(arcpilot_cli_blob PUBLIC ${_tools}/include)
target_link_libraries(arcpilot_cli_blob PUBLIC CLI11::CLI11
  PRIVATE arcpilot_blob_tools arcpilot_image_flash arcpilot_host_io nlohmann_json::nlohmann_json arcpilot_warnings)
