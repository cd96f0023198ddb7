# A throw-away single-node Slurm cluster (cluster.sh: munged, slurmctld and
# slurmd on localhost, everything in the build tree) runs a campaign as a job
# array through `arcpilot campaign submit`. Needs root and slurm-wlm + munge
# (toolchain/bootstrap); a missing tool fails the test with its name.
add_test(NAME Slurm.CampaignArrayMergesLikeUnshardedAndResubmits
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_submit_test.sh $<TARGET_FILE:arcpilot> ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/campaign-submit)
set_tests_properties(Slurm.CampaignArrayMergesLikeUnshardedAndResubmits PROPERTIES LABELS slurm RUN_SERIAL TRUE
  TIMEOUT 600)
