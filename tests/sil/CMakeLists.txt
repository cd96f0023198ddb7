add_executable(sil_tests ode_dynamics_test.cpp lockstep_test.cpp map_shield_test.cpp)
target_link_libraries(sil_tests PRIVATE arcpilot_sil arcpilot_blob_tools GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(sil_tests PROPERTIES LABELS unit)

add_executable(sil_campaign_tests sil_campaign_test.cpp)
target_link_libraries(sil_campaign_tests PRIVATE arcpilot_sil arcpilot_blob_tools GTest::gtest_main arcpilot_warnings)
target_compile_definitions(sil_campaign_tests PRIVATE ARCPILOT_FW_BINARY="$<TARGET_FILE:arcpilot-fw>")
add_dependencies(sil_campaign_tests arcpilot-fw)
gtest_discover_tests(sil_campaign_tests PROPERTIES LABELS integration)

# Fault injection through a real bus into arcpilot-fw and the in-process FlightApp
# and what a correct decoder keeps.
add_executable(sil_fault_tests fault_injection_test.cpp)
target_link_libraries(sil_fault_tests PRIVATE arcpilot_sil arcpilot_blob_tools GTest::gtest_main arcpilot_warnings)
target_compile_definitions(sil_fault_tests PRIVATE ARCPILOT_FW_BINARY="$<TARGET_FILE:arcpilot-fw>")
add_dependencies(sil_fault_tests arcpilot-fw)
gtest_discover_tests(sil_fault_tests PROPERTIES LABELS integration)

# can-utils and python3-canmatrix read the SIL's candump log with our DBC.
add_test(NAME SilBusLog.ReadByCanUtilsAndCanmatrix
  COMMAND sh -c "rm -rf \"$1\" && \"$2\" blob new --random --seed 3 --type f32 --out \"$1.blob\" >/dev/null && \"$2\" sil --blob \"$1.blob\" --scenario env7 --episodes 2 --seed 4 --bus unix:\"$1.sock\" --out \"$1\" --quiet && ${ARCPILOT_PYTHON} \"$3\" \"$1\" \"$4\" \"$5\""
    sh ${CMAKE_CURRENT_BINARY_DIR}/interop-run $<TARGET_FILE:arcpilot>
    ${CMAKE_CURRENT_SOURCE_DIR}/bus_log_interop.py ${PROJECT_SOURCE_DIR}/firmware/protocol/arcpilot.dbc
    ${ARCPILOT_LOG2ASC})
set_tests_properties(SilBusLog.ReadByCanUtilsAndCanmatrix PROPERTIES LABELS integration)

# With kinematic dynamics, the loopback bus and an f32 blob, `arcpilot sil`
# flies exactly the episodes of `arcpilot eval` (outcomes, steps, rewards).
add_test(NAME SilCli.KinematicLoopbackEqualsEval
  COMMAND sh -c "set -e; rm -rf \"$2\"; mkdir -p \"$2\"; \"$1\" blob new --random --seed 8 --type f32 --out \"$2/b.bin\" >/dev/null; \"$1\" eval --blob \"$2/b.bin\" --scenario env8 --episodes 40 --seed 6 --episodes-out \"$2/eval.jsonl\" >/dev/null; \"$1\" sil --blob \"$2/b.bin\" --scenario env8 --episodes 40 --seed 6 --dynamics kinematic --bus loopback --out \"$2/sil\" --no-plots --quiet >/dev/null; test \$(wc -l < \"$2/eval.jsonl\") -eq 40; cmp \"$2/eval.jsonl\" \"$2/sil/episodes.jsonl\""
    sh $<TARGET_FILE:arcpilot> ${CMAKE_CURRENT_BINARY_DIR}/eval-vs-sil)
set_tests_properties(SilCli.KinematicLoopbackEqualsEval PROPERTIES LABELS integration)

# The same under the reference monitor, with a hostile pilot: the shield sits in the
# one episode loop both commands share.
add_test(NAME SilCli.KinematicLoopbackEqualsEvalUnderTheMapShield
  COMMAND sh -c "set -e; rm -rf \"$2\"; mkdir -p \"$2\"; \"$1\" eval --blob \"$3\" --scenario env8 --episodes 30 --seed 6 --shield map --pilot random --episodes-out \"$2/eval.jsonl\" >/dev/null; \"$1\" sil --blob \"$3\" --scenario env8 --episodes 30 --seed 6 --dynamics kinematic --bus loopback --shield map --pilot random --out \"$2/sil\" --no-plots --quiet >/dev/null; test \$(wc -l < \"$2/eval.jsonl\") -eq 30; cmp \"$2/eval.jsonl\" \"$2/sil/episodes.jsonl\""
    sh $<TARGET_FILE:arcpilot> ${CMAKE_CURRENT_BINARY_DIR}/eval-vs-sil-shield ${PROJECT_SOURCE_DIR}/firmware/weights/arc-fixed.bin)
set_tests_properties(SilCli.KinematicLoopbackEqualsEvalUnderTheMapShield PROPERTIES LABELS integration)

# The host commands run as processes: flags, file inputs, outputs, signals.
add_executable(sil_cli_tests cli_test.cpp)
target_link_libraries(sil_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json arcpilot_warnings)
target_compile_definitions(sil_cli_tests PRIVATE
  ARCPILOT_CLI="$<TARGET_FILE:arcpilot>"
  ARCPILOT_FW_BINARY="$<TARGET_FILE:arcpilot-fw>"
  ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(sil_cli_tests arcpilot arcpilot-fw)
gtest_discover_tests(sil_cli_tests PROPERTIES LABELS integration)

# Campaign files, seeds, shards, merge (in process: unit).
add_executable(sil_campaign_file_tests campaign_file_test.cpp)
target_link_libraries(sil_campaign_file_tests PRIVATE arcpilot_sil arcpilot_blob_tools arcpilot_host_io GTest::gmock
  GTest::gtest_main arcpilot_warnings)
target_compile_definitions(sil_campaign_file_tests PRIVATE ARCPILOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sil_campaign_file_tests PROPERTIES LABELS unit)

# A 3-shard campaign merged equals the unsharded run byte for byte (summary.json,
# episodes.jsonl), through the CLI; its refusals of bad shards, flags and files.
add_test(NAME Campaign.ThreeShardsMergeToTheUnshardedRun
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/campaign_shards_cli.sh $<TARGET_FILE:arcpilot> ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/campaign-shards)
set_tests_properties(Campaign.ThreeShardsMergeToTheUnshardedRun PROPERTIES LABELS integration)

# The fault-injection bus and the --faults parser (in process: unit).
add_executable(sil_fault_bus_tests fault_bus_test.cpp)
target_link_libraries(sil_fault_bus_tests PRIVATE arcpilot_sil GTest::gmock GTest::gtest_main arcpilot_warnings)
gtest_discover_tests(sil_fault_bus_tests PROPERTIES LABELS unit)
