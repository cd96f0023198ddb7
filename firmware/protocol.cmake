# CAN protocol: message table, codec, bus decoder, and the main loop over the HAL.
# Included by control.cmake into the arcpilot_firmware target.
target_sources(arcpilot_firmware PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/can_codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/bus_decoder.cpp)
target_sources(arcpilot_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/flight_app.cpp)
