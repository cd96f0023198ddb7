# Software in the loop: the world model, the harness (dynamics, lockstep over
# CAN, episodes, campaigns), and the `scenario` and `sil` subcommands.
arcpilot_no_coverage()  # outside the coverage report (toolchain/coverage)
add_subdirectory(world)
add_subdirectory(harness)
add_subdirectory(cli)
