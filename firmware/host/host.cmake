# Host builds of the firmware (engineer "protocol"): the firmware as a Linux
# process, and the protocol table tool (DBC, JSON, sample frames).
# firmware/ is configured before the top level finds host packages.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(arcpilot-fw ${CMAKE_CURRENT_LIST_DIR}/main.cpp)
target_link_libraries(arcpilot-fw PRIVATE arcpilot_firmware arcpilot_hal_linux arcpilot_host_io CLI11::CLI11 arcpilot_warnings)

add_executable(arcpilot-protocol ${CMAKE_CURRENT_LIST_DIR}/protocol_tool.cpp)
target_link_libraries(arcpilot-protocol PRIVATE arcpilot_firmware nlohmann_json::nlohmann_json arcpilot_warnings)
