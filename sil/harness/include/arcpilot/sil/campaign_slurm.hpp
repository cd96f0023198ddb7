// `arcpilot campaign submit --slurm`: a campaign as a Slurm job array (task k
// runs shard k/N into OUT/shard-k) and a merge job that waits for all of them
// (--dependency=afterok). Shards already complete in OUT are not submitted
// again, so submitting once more finishes a campaign whose task failed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "arcpilot/sil/campaign_file.hpp"

namespace arcpilot::sil {

struct SlurmSubmitOptions {
  std::uint32_t shards = 1;
  unsigned jobs = 1;  // CPUs (worker processes) per task
  std::string partition;
  bool hold = false;     // submit the array held (scontrol release JOBID)
  bool dry_run = false;  // write the scripts, submit nothing
  std::filesystem::path out;
  std::filesystem::path arcpilot;  // this binary
};

struct SlurmSubmission {
  std::vector<std::uint32_t> submitted;  // shards in the array job
  std::string array_job, merge_job;      // ids ("" when not submitted)
  std::filesystem::path shards_script, merge_script;
};

// What is wrong with the request itself (paths, --array, the folders in OUT),
// found before anything is submitted.
struct SlurmInputError : tools::Error {
  using tools::Error::Error;
};

// Folder with the sbatch templates: $ARCPILOT_SLURM_DIR, else toolchain/slurm.
std::filesystem::path slurm_template_dir();
SlurmSubmission submit_campaign_slurm(const Campaign& c, const SlurmSubmitOptions& opt);

}  // namespace arcpilot::sil
