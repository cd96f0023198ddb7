#include "arcpilot/sil/campaign_slurm.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "arcpilot/sil/campaign_shard.hpp"
#include "arcpilot/tools/files.hpp"

namespace arcpilot::sil {

namespace fs = std::filesystem;

namespace {

// The scripts name these paths unquoted: refuse what a shell would split or expand.
void check_script_path(const fs::path& p, const std::string& what) {
  for (const char ch : p.string()) {
    if (std::string_view(" \t\n\"'`$\\;&|<>()*?[]{}~#!").find(ch) != std::string_view::npos) {
      throw SlurmInputError(what + " " + p.string() +
                            ": the Slurm scripts need a path without spaces or shell characters");
    }
  }
}

std::string fill(std::string text, const std::vector<std::pair<std::string, std::string>>& vars) {
  for (const auto& [key, value] : vars) {
    const std::string at = "@" + key + "@";
    for (std::size_t p; (p = text.find(at)) != std::string::npos;) text.replace(p, at.size(), value);
  }
  return text;
}

// Runs argv (no shell) and returns its standard output; its standard error
// passes through. A failure names the command.
std::string run_capture(const std::vector<std::string>& args) {
  int fds[2];
  if (::pipe(fds) != 0) throw tools::Error("cannot create a pipe for " + args.front());
  const pid_t pid = ::fork();
  if (pid < 0) throw tools::Error("cannot start " + args.front());
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    std::fprintf(stderr, "%s: %s\n", args.front().c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  if (code == 127)
    throw tools::Error(args.front() + " not found (Slurm is not installed; toolchain/bootstrap installs it)");
  if (code != 0) throw tools::Error(args.front() + " failed (exit status " + std::to_string(code) + ")");
  return out;
}

// "1234" or "1234;cluster" from sbatch --parsable.
std::string job_id(const std::string& parsable) {
  const std::string id = parsable.substr(0, parsable.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw tools::Error("sbatch printed no job id (got '" + parsable + "')");
  }
  return id;
}

std::string list(const std::vector<std::uint32_t>& ks) {
  std::string s;
  for (const std::uint32_t k : ks) {
    s += s.empty() ? "" : ",";
    s += std::to_string(k);
  }
  return s;
}

}  // namespace

fs::path slurm_template_dir() {
  if (const char* env = std::getenv("ARCPILOT_SLURM_DIR"); env != nullptr && *env) return env;
  return fs::path(ARCPILOT_SOURCE_DIR) / "toolchain" / "slurm";
}

SlurmSubmission submit_campaign_slurm(const Campaign& c, const SlurmSubmitOptions& opt) {
  if (opt.shards < 1 || opt.shards > kMaxShards)
    throw SlurmInputError("--array must be in 1.." + std::to_string(kMaxShards));
  const fs::path out = fs::absolute(opt.out).lexically_normal();
  const fs::path file = fs::absolute(c.file).lexically_normal();
  check_script_path(out, "--out");
  check_script_path(file, "campaign file");
  check_script_path(opt.arcpilot, "arcpilot binary");
  const std::string shards_tpl =
      tools::read_input_text(slurm_template_dir() / "campaign-shards.sbatch", "sbatch template", 1u << 16);
  const std::string merge_tpl =
      tools::read_input_text(slurm_template_dir() / "campaign-merge.sbatch", "sbatch template", 1u << 16);

  // Shards already complete stay as they are; a folder of another campaign or
  // split is an error before anything is submitted.
  SlurmSubmission sub;
  std::string dirs;
  for (std::uint32_t k = 1; k <= opt.shards; ++k) {
    const fs::path d = out / ("shard-" + std::to_string(k));
    dirs += dirs.empty() ? "" : " ";
    dirs += d.string();
    std::error_code ec;
    if (!fs::exists(d / "shard.json", ec)) {
      sub.submitted.push_back(k);
      continue;
    }
    const CampaignState st = campaign_state({d});
    if (st.sha256 != c.sha256)
      throw SlurmInputError(d.string() + ": a shard of another campaign file; use another --out");
    if (st.shards.front().shard.index != k || st.shard_count != opt.shards) {
      throw SlurmInputError(d.string() + ": holds shard " + st.shards.front().shard.text() + ", not " +
                            std::to_string(k) + "/" + std::to_string(opt.shards) + "; use another --out");
    }
    const ShardState& have = st.shards.front();
    if (have.running) throw SlurmInputError(d.string() + ": a run is still working in it");
    if (have.units_done != have.units) sub.submitted.push_back(k);
  }

  tools::OutputDir sdir(out / "slurm");
  const std::vector<std::pair<std::string, std::string>> vars{{"JOB_NAME", "arcpilot-" + c.name},
                                                              {"JOBS", std::to_string(opt.jobs)},
                                                              {"OUT", out.string()},
                                                              {"ARCPILOT", opt.arcpilot.string()},
                                                              {"CAMPAIGN", file.string()},
                                                              {"SHARDS", std::to_string(opt.shards)},
                                                              {"SHARD_DIRS", dirs}};
  sub.shards_script = sdir / "shards.sbatch";
  sub.merge_script = sdir / "merge.sbatch";
  tools::write_file_atomically(sub.shards_script, fill(shards_tpl, vars));
  tools::write_file_atomically(sub.merge_script, fill(merge_tpl, vars));
  sdir.keep();
  if (opt.dry_run) return sub;

  std::vector<std::string> common{"sbatch", "--parsable"};
  if (!opt.partition.empty()) common.push_back("--partition=" + opt.partition);
  if (!sub.submitted.empty()) {
    std::vector<std::string> a = common;
    a.push_back("--array=" + list(sub.submitted));
    if (opt.hold) a.push_back("--hold");
    a.push_back(sub.shards_script.string());
    sub.array_job = job_id(run_capture(a));
  }
  std::vector<std::string> m = common;
  if (!sub.array_job.empty()) {
    m.push_back("--dependency=afterok:" + sub.array_job);
    // A failed task leaves the merge unrunnable: cancel it rather than leave it pending.
    m.push_back("--kill-on-invalid-dep=yes");
  }
  m.push_back(sub.merge_script.string());
  try {
    sub.merge_job = job_id(run_capture(m));
  } catch (const tools::Error& e) {
    if (sub.array_job.empty()) throw;
    throw tools::Error("array job " + sub.array_job + " was submitted, the merge job was not (" + e.what() +
                       "); once the array is done, submit again to merge");
  }
  return sub;
}

}  // namespace arcpilot::sil
