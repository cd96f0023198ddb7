# The firmware as a Linux process (SIL over a CAN transport), and the protocol
# table tool (DBC, JSON, sample frames).
add_executable(arcpilot-fw main.cpp)
target_link_libraries(arcpilot-fw PRIVATE arcpilot_firmware arcpilot_hal_linux arcpilot_host_io CLI11::CLI11
  arcpilot_warnings)

add_executable(arcpilot-protocol protocol_tool.cpp)
target_link_libraries(arcpilot-protocol PRIVATE arcpilot_firmware nlohmann_json::nlohmann_json arcpilot_warnings)
