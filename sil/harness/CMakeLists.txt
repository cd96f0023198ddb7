# The SIL harness: dynamics (kinematic, ODE) and, on top, lockstep over CAN and campaigns.
add_library(arcpilot_sil STATIC
  src/dynamics.cpp
  src/kinematic_dynamics.cpp
  src/ode_dynamics.cpp)
target_include_directories(arcpilot_sil PUBLIC include)
target_link_libraries(arcpilot_sil PUBLIC arcpilot_world arcpilot_firmware PkgConfig::ODE
  PRIVATE arcpilot_warnings)
