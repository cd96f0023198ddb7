#!/bin/bash
# Merges the shards of an arcpilot campaign once every array task has
# succeeded (submitted with --dependency=afterok by `arcpilot campaign submit`).
#SBATCH --job-name=@JOB_NAME@-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=@OUT@/slurm/merge.log
set -euo pipefail
exec @ARCPILOT@ campaign merge @SHARD_DIRS@ --out "@OUT@/merged"
