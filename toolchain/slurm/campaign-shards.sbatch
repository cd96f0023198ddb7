#!/bin/bash
# One shard of an arcpilot campaign per array task (written by
# `arcpilot campaign submit`; @NAME@ fields are filled in).
#SBATCH --job-name=@JOB_NAME@
#SBATCH --cpus-per-task=@JOBS@
#SBATCH --output=@OUT@/slurm/shard-%a.log
set -euo pipefail
k=${SLURM_ARRAY_TASK_ID:?not an array task}
exec @ARCPILOT@ campaign run @CAMPAIGN@ --shard "$k/@SHARDS@" --jobs "${SLURM_CPUS_PER_TASK:-@JOBS@}" --out "@OUT@/shard-$k"
