# Control core: observation, history, limiter, state machine, controller.
target_sources(arcpilot_firmware PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/observation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/history.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/limiter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/state_machine.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/controller.cpp)

# The CAN protocol's sources (engineer "protocol").
include(${CMAKE_CURRENT_LIST_DIR}/protocol.cmake OPTIONAL)
