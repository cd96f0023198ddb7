# Placeholder until the world model lands.
add_library(arcpilot_world INTERFACE)
target_include_directories(arcpilot_world INTERFACE include)
