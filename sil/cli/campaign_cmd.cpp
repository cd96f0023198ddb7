#include "arcpilot/cli/campaign_cmd.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <utility>

#include "arcpilot/sil/campaign_file.hpp"
#include "arcpilot/sil/campaign_shard.hpp"
#include "arcpilot/sil/campaign_slurm.hpp"
#include "arcpilot/tools/cli_int.hpp"
#include "arcpilot/tools/stop.hpp"

namespace arcpilot::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Episodes per dynamics model that `plan` times for its estimate.
constexpr std::uint32_t kCalibrationEpisodes = 3;
constexpr std::size_t kPlanCellsShown = 20;

[[noreturn]] void fail(const std::string& sub, const std::string& what, int code) {
  std::fprintf(stderr, "arcpilot campaign %s: %s\n", sub.c_str(), what.c_str());
  throw CLI::RuntimeError(code);
}

// A tools::Error of the step becomes the subcommand's one-line failure.
template <typename F>
auto checked(const std::string& sub, int code, F&& step) {
  try {
    return step();
  } catch (const sil::CampaignShardInterrupted& e) {
    fail(sub, e.what(), tools::stopped_exit_code(e.sig));
  } catch (const tools::Error& e) {
    fail(sub, e.what(), code);
  }
}

struct PlanArgs {
  std::string file;
  unsigned jobs = 1;
  std::uint32_t shards = 1;
  bool calibrate = true;
  bool json = false;
};

void run_plan(const PlanArgs& a) {
  const sil::Campaign c = checked("plan", 2, [&] { return sil::load_campaign(a.file); });
  json j{{"name", c.name},
         {"file_sha256", c.sha256},
         {"cells", c.cells.size()},
         {"episodes_per_cell", c.episodes},
         {"episodes", c.total_episodes()},
         {"units", c.units.size()},
         {"unit_episodes", c.unit_episodes}};
  // Seconds per episode of each dynamics model, with and without bus faults
  // (those fly over the loopback bus), timed on the first cell of each.
  using Kind = std::pair<sil::DynamicsKind, bool>;
  const auto kind = [&](const sil::CampaignCell& cell) { return Kind{cell.dynamics, c.faults[cell.faults].any()}; };
  std::map<Kind, double> per_episode;
  if (a.calibrate) {
    for (std::size_t i = 0; i < c.cells.size(); ++i) {
      if (per_episode.count(kind(c.cells[i]))) continue;
      const sil::WorkUnit u{i, 0, std::min(kCalibrationEpisodes, c.episodes)};
      const auto t0 = std::chrono::steady_clock::now();
      (void)checked("plan", 1, [&] { return sil::run_work_unit(c, u, &tools::stop_signal()); });
      per_episode[kind(c.cells[i])] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / (u.end - u.begin);
    }
  }
  double core_seconds = 0;
  for (const sil::CampaignCell& cell : c.cells) {
    if (per_episode.count(kind(cell))) core_seconds += per_episode[kind(cell)] * c.episodes;
  }
  const double wall = core_seconds / (static_cast<double>(a.jobs) * a.shards);
  if (a.calibrate) {
    j["core_seconds"] = core_seconds;
    j["wall_seconds"] = wall;
  }
  if (a.json) {
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("campaign %s (%s, sha256 %.12s…)\n", c.name.c_str(), a.file.c_str(), c.sha256.c_str());
  std::string axes = std::to_string(c.blobs.size()) + " blobs x " + std::to_string(c.scenarios.size()) +
                     " scenarios x " + std::to_string(c.dynamics.size()) + " dynamics x " +
                     std::to_string(c.modes.size()) + " modes";
  if (c.tracker_axis) axes += " x " + std::to_string(c.trackers.size()) + " trackers";
  if (c.faults_axis) axes += " x " + std::to_string(c.faults.size()) + " fault specs";
  std::printf("  %s = %zu cells\n", axes.c_str(), c.cells.size());
  std::printf("  %u episodes per cell, %llu in all; %zu work units of up to %u episodes\n", c.episodes,
              static_cast<unsigned long long>(c.total_episodes()), c.units.size(), c.unit_episodes);
  for (std::size_t i = 0; i < c.cells.size() && i < kPlanCellsShown; ++i) {
    std::printf("  cell %zu: %s\n", i, c.cell_label(i).c_str());
  }
  if (c.cells.size() > kPlanCellsShown) std::printf("  ... and %zu more cells\n", c.cells.size() - kPlanCellsShown);
  if (a.calibrate) {
    for (const auto& [k, s] : per_episode) {
      std::printf("  %s%s: %.2f ms per episode (timed on %u episodes of its first cell)\n", sil::dynamics_name(k.first),
                  k.second ? " with bus faults" : "", 1e3 * s, std::min(kCalibrationEpisodes, c.episodes));
    }
    std::printf("  estimate: %s of one core; %s wall with %u shard(s) x %u job(s)\n",
                sil::format_hms(core_seconds).c_str(), sil::format_hms(wall).c_str(), a.shards, a.jobs);
  }
}

struct RunArgs {
  std::string file;
  std::string shard = "1/1";
  unsigned jobs = 1;
  std::string out;
  bool quiet = false;
  bool json = false;
  bool no_plots = false;
};

void warn_plot(const std::string& sub, const std::string& why) {
  if (!why.empty())
    std::fprintf(stderr, "arcpilot campaign %s: warning: summary.png not written: %s\n", sub.c_str(), why.c_str());
}

void run_run(const RunArgs& a) {
  const sil::Shard shard = checked("run", 2, [&] { return sil::parse_shard(a.shard); });
  const sil::Campaign c = checked("run", 2, [&] { return sil::load_campaign(a.file); });
  sil::ShardRunOptions o;
  o.shard = shard;
  o.jobs = a.jobs;
  o.out = a.out;
  o.progress = a.quiet || a.json ? nullptr : &std::cerr;
  o.stop = &tools::stop_signal();
  o.plots = !a.no_plots;
  const sil::ShardRunResult r = checked("run", 1, [&] { return sil::run_campaign_shard(c, o); });
  warn_plot("run", r.plot_warning);
  const double eps = r.wall_seconds > 0 ? static_cast<double>(r.episodes_run) / r.wall_seconds : 0;
  if (a.json) {
    std::printf("%s\n", json{{"shard", shard.text()},
                             {"units", r.units},
                             {"units_skipped", r.units_skipped},
                             {"episodes_run", r.episodes_run},
                             {"ticks_run", r.ticks_run},
                             {"wall_seconds", r.wall_seconds},
                             {"episodes_per_second", eps},
                             {"merged", r.merged}}
                            .dump()
                            .c_str());
    return;
  }
  std::printf("%s shard %s: %zu units (%zu already done), %llu episodes in %.1f s (%.0f episodes/s)%s\n",
              c.name.c_str(), shard.text().c_str(), r.units, r.units_skipped,
              static_cast<unsigned long long>(r.episodes_run), r.wall_seconds, eps,
              r.merged ? ("; results in " + a.out + "/summary.json").c_str() : "");
}

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool no_plots = false;
};

void run_merge(const MergeArgs& a) {
  std::vector<fs::path> dirs(a.dirs.begin(), a.dirs.end());
  warn_plot("merge", checked("merge", 1, [&] { return sil::merge_campaign_shards(dirs, a.out, !a.no_plots); }));
  std::printf("merged %zu shards into %s/summary.json\n", dirs.size(), a.out.c_str());
}

struct StatusArgs {
  std::vector<std::string> dirs;
  bool json = false;
};

void run_status(const StatusArgs& a) {
  std::vector<fs::path> dirs(a.dirs.begin(), a.dirs.end());
  const sil::CampaignState st = checked("status", 2, [&] { return sil::campaign_state(dirs); });
  json shards = json::array();
  for (const sil::ShardState& s : st.shards) {
    const char* what = s.units_done == s.units ? "done" : s.running ? "running" : "incomplete";
    shards.push_back({{"shard", s.shard.text()},
                      {"dir", s.dir.string()},
                      {"state", what},
                      {"units_done", s.units_done},
                      {"units", s.units}});
    if (!a.json) {
      std::printf("shard %-9s %-10s %zu/%zu units  %s\n", s.shard.text().c_str(), what, s.units_done, s.units,
                  s.dir.string().c_str());
    }
  }
  for (const std::uint32_t k : st.missing) {
    const std::string text = std::to_string(k) + "/" + std::to_string(st.shard_count);
    shards.push_back({{"shard", text}, {"state", "missing"}});
    if (!a.json) std::printf("shard %-9s missing    (no folder given holds it)\n", text.c_str());
  }
  if (a.json) {
    std::printf("%s\n", json{{"campaign", st.name}, {"complete", st.complete()}, {"shards", shards}}.dump().c_str());
  } else {
    std::printf("campaign %s: %s\n", st.name.c_str(), st.complete() ? "complete" : "not complete");
  }
  if (!st.complete()) throw CLI::RuntimeError(1);
}

struct SubmitArgs {
  std::string file;
  bool slurm = false;
  sil::SlurmSubmitOptions opt;
  std::string out;
};

void run_submit(SubmitArgs& a) {
  if (!a.slurm) fail("submit", "--slurm is required (Slurm is the one scheduler supported)", 2);
  const sil::Campaign c = checked("submit", 2, [&] { return sil::load_campaign(a.file); });
  a.opt.out = a.out;
  std::error_code ec;
  a.opt.arcpilot = fs::read_symlink("/proc/self/exe", ec);
  if (ec) fail("submit", "cannot find this program's own path (/proc/self/exe)", 1);
  const sil::SlurmSubmission s = checked("submit", 1, [&] {
    try {
      return sil::submit_campaign_slurm(c, a.opt);
    } catch (const sil::SlurmInputError& e) {
      fail("submit", e.what(), 2);
    }
  });
  std::string shards;
  for (const std::uint32_t k : s.submitted) {
    shards += shards.empty() ? "" : ",";
    shards += std::to_string(k);
  }
  if (a.opt.dry_run) {
    std::printf("wrote %s and %s (not submitted)\n", s.shards_script.c_str(), s.merge_script.c_str());
    return;
  }
  if (s.array_job.empty()) {
    std::printf("all %u shards already done; merge job %s -> %s/merged\n", a.opt.shards, s.merge_job.c_str(),
                a.out.c_str());
  } else {
    std::printf("array job %s (shards %s of %u), merge job %s -> %s/merged\n", s.array_job.c_str(), shards.c_str(),
                a.opt.shards, s.merge_job.c_str(), a.out.c_str());
  }
}

}  // namespace

void add_campaign_commands(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("campaign", "Sharded SIL Monte Carlo campaigns (docs/CAMPAIGN_FORMAT.md)");
  cmd->require_subcommand(1);
  const auto jobs_flag = [](CLI::App* s, unsigned& jobs) {
    s->add_option("--jobs", jobs, "Worker processes on this machine")
        ->transform(tools::integer_in<unsigned>(1, sil::kMaxCampaignJobs));
  };

  auto pa = std::make_shared<PlanArgs>();
  CLI::App* plan = cmd->add_subcommand("plan", "Cells, work units and a time estimate of a campaign file");
  plan->add_option("FILE", pa->file, "Campaign file")->required();
  jobs_flag(plan, pa->jobs);
  plan->add_option("--shards", pa->shards, "Shards run at once, for the estimate")
      ->transform(tools::integer_in<std::uint32_t>(1, sil::kMaxShards));
  plan->add_flag("!--no-calibrate", pa->calibrate, "No estimate (it times a few episodes per dynamics model)");
  plan->add_flag("--json", pa->json, "One JSON object");
  plan->callback([pa] { run_plan(*pa); });

  auto ra = std::make_shared<RunArgs>();
  CLI::App* run = cmd->add_subcommand("run", "Run a campaign, or shard k/N of it; resumes where it stopped");
  run->add_option("FILE", ra->file, "Campaign file")->required();
  run->add_option("--shard", ra->shard, "k/N: this machine's share (default 1/1: all)");
  jobs_flag(run, ra->jobs);
  run->add_option("--out", ra->out, "Output folder (a rerun with the same folder continues)")->required();
  run->add_flag("--quiet", ra->quiet, "No progress bar");
  run->add_flag("--json", ra->json, "One JSON object with the run's figures");
  run->add_flag("--no-plots", ra->no_plots, "No summary.png (hosts without matplotlib)");
  run->callback([ra] { run_run(*ra); });

  auto ma = std::make_shared<MergeArgs>();
  CLI::App* merge = cmd->add_subcommand("merge", "Merge the folders of all N shards into one result");
  merge->add_option("DIR", ma->dirs, "Shard output folders")->required();
  merge->add_option("--out", ma->out, "Folder for summary.json, episodes.jsonl, summary.md, summary.png")->required();
  merge->add_flag("--no-plots", ma->no_plots, "No summary.png (hosts without matplotlib)");
  merge->callback([ma] { run_merge(*ma); });

  auto sa = std::make_shared<StatusArgs>();
  CLI::App* status = cmd->add_subcommand("status", "Which shards are done, running or missing (exit 0: all done)");
  status->add_option("DIR", sa->dirs, "Shard output folders")->required();
  status->add_flag("--json", sa->json, "One JSON object");
  status->callback([sa] { run_status(*sa); });

  auto su = std::make_shared<SubmitArgs>();
  CLI::App* submit = cmd->add_subcommand("submit", "Submit a campaign as a Slurm job array and a merge job");
  submit->add_option("FILE", su->file, "Campaign file")->required();
  submit->add_flag("--slurm", su->slurm, "Submit to Slurm (sbatch)");
  submit->add_option("--array", su->opt.shards, "Array tasks = shards N (default 4)")
      ->transform(tools::integer_in<std::uint32_t>(1, sil::kMaxShards));
  su->opt.shards = 4;
  submit->add_option("--partition", su->opt.partition, "Slurm partition");
  jobs_flag(submit, su->opt.jobs);
  submit->add_flag("--hold", su->opt.hold, "Submit the array held (release it with scontrol release JOBID)");
  submit->add_flag("--dry-run", su->opt.dry_run, "Write the sbatch scripts into OUT/slurm, submit nothing");
  submit->add_option("--out", su->out, "Folder for shard-K/, merged/ and slurm/ (scripts, logs)")->required();
  submit->callback([su] { run_submit(*su); });
}

}  // namespace arcpilot::cli
