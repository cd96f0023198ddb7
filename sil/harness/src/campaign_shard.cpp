#include "arcpilot/sil/campaign_shard.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "arcpilot/sil/campaign.hpp"
#include "arcpilot/sil/flight_computer.hpp"
#include "arcpilot/sil/plot.hpp"
#include "arcpilot/sil/summary.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/sha256.hpp"
#include "arcpilot/tools/stop.hpp"

namespace arcpilot::sil {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kShardFormat = "arcpilot-campaign-shard";
constexpr const char* kSummaryFormat = "arcpilot-campaign-summary";
constexpr std::size_t kMaxManifestBytes = 64u << 20;
constexpr std::size_t kMaxUnitBytes = 256u << 20;

std::string unit_name(std::size_t u) {
  char name[32];
  std::snprintf(name, sizeof name, "%08zu.jsonl", u);
  return name;
}

// What identifies a campaign: equal for every shard of it, whatever the split.
json campaign_json(const Campaign& c) {
  json blobs = json::array();
  for (const CampaignBlob& b : c.blobs) {
    blobs.push_back({{"label", b.label}, {"sha256", tools::sha256_hex(tools::read_blob_file(b.path.string()))}});
  }
  json cells = json::array();
  for (const CampaignCell& cell : c.cells) {
    json j{{"blob", c.blobs[cell.blob].label},
           {"scenario", c.scenarios[cell.scenario].label},
           {"dynamics", dynamics_name(cell.dynamics)},
           {"mode", mode_name(cell.mode)},
           {"shield", cell.shield ? "on" : "off"}};
    // Only with the axis: a campaign without it keeps the bytes it always had.
    if (c.tracker_axis) j["tracker"] = fw::tracker_name(cell.tracker);
    if (c.faults_axis) {
      j["faults"] = c.fault_labels[cell.faults];
      j["fault_spec"] = c.faults[cell.faults].text();
    }
    cells.push_back(std::move(j));
  }
  json units = json::array();
  for (const WorkUnit& u : c.units) units.push_back({u.cell, u.begin, u.end});
  return {{"name", c.name},
          {"file_sha256", c.sha256},
          {"seed", c.seed},
          {"episodes", c.episodes},
          {"unit_episodes", c.unit_episodes},
          {"blobs", blobs},
          {"cells", cells},
          {"units", units}};
}

struct ShardDir {
  fs::path dir;
  json campaign;
  Shard shard;
  std::vector<std::size_t> units;  // this shard's, as the run that made it chose
};

[[noreturn]] void dir_error(const fs::path& dir, const std::string& what) {
  throw tools::Error(dir.string() + ": " + what);
}

ShardDir read_shard_dir(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) dir_error(dir, "no such campaign output folder");
  const fs::path m = dir / "shard.json";
  if (!fs::exists(m, ec)) dir_error(dir, "not a campaign output folder (no shard.json)");
  ShardDir s{dir, {}, {}, {}};
  try {
    const json j = json::parse(tools::read_input_text(m, "shard manifest", kMaxManifestBytes));
    if (j.at("format") != kShardFormat) dir_error(dir, "shard.json is not an " + std::string(kShardFormat) + " file");
    s.campaign = j.at("campaign");
    s.shard = {j.at("shard").at(0).get<std::uint32_t>(), j.at("shard").at(1).get<std::uint32_t>()};
    s.units = j.at("shard_units").get<std::vector<std::size_t>>();
    for (const std::size_t u : s.units) {
      if (u >= s.campaign.at("units").size())
        dir_error(dir, "shard.json names unit " + std::to_string(u) + ", not in the campaign");
    }
  } catch (const json::exception& e) {
    dir_error(dir, std::string("shard.json is malformed: ") + e.what());
  }
  return s;
}

std::size_t unit_count(const json& campaign) { return campaign.at("units").size(); }

// The unit's episodes, checked against the campaign's plan of it; `faults`
// gets the unit's fault counts (its header's, for a cell with faults).
std::vector<EpisodeResult> read_unit(const fs::path& dir, const json& campaign, std::size_t u,
                                     std::array<FaultCounters, 2>* faults = nullptr) {
  const std::string name = "units/" + unit_name(u);
  const json& spec = campaign.at("units").at(u);
  std::istringstream in(tools::read_input_text(dir / name, "work unit", kMaxUnitBytes));
  std::vector<EpisodeResult> eps;
  json head;
  std::string line;
  std::size_t n = 1;
  try {
    std::getline(in, line);
    head = json::parse(line);
    for (; std::getline(in, line); ++n) eps.push_back(episode_from_record(json::parse(line)));
  } catch (const std::exception& e) {
    dir_error(dir, name + ":" + std::to_string(n) + ": " + e.what());
  }
  if (!head.is_object() || head.value("unit", json()) != u ||
      head.value("file_sha256", json()) != campaign.at("file_sha256")) {
    dir_error(dir, name + " belongs to another unit or campaign");
  }
  if (faults != nullptr && head.contains("faults")) {
    try {
      for (std::size_t d = 0; d < 2; ++d) {
        const json& j = head.at("faults").at(fault_dir_name(static_cast<FaultDir>(d)));
        FaultCounters k;
        k.frames = j.at("frames").get<std::uint64_t>();
        k.dropped = j.at("dropped").get<std::uint64_t>();
        k.corrupted = j.at("corrupted").get<std::uint64_t>();
        k.duplicated = j.at("duplicated").get<std::uint64_t>();
        k.reordered = j.at("reordered").get<std::uint64_t>();
        k.delayed = j.at("delayed").get<std::uint64_t>();
        k.overflow = j.at("overflow").get<std::uint64_t>();
        (*faults)[d] += k;
      }
    } catch (const json::exception& e) {
      dir_error(dir, name + ":1: fault counts: " + e.what());
    }
  }
  const auto want = spec.at(2).get<std::uint32_t>() - spec.at(1).get<std::uint32_t>();
  if (eps.size() != want) {
    dir_error(dir, name + " holds " + std::to_string(eps.size()) + " episodes, not " + std::to_string(want));
  }
  return eps;
}

bool unit_done(const fs::path& dir, std::size_t u) {
  std::error_code ec;
  return fs::is_regular_file(dir / "units" / unit_name(u), ec);
}

// The lock a run holds on its folder; status reads it without taking it.
class DirLock {
 public:
  explicit DirLock(const fs::path& dir) {
    fd_ = ::open((dir / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) dir_error(dir, "cannot create .lock");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      dir_error(dir, "another campaign run is working in this folder");
    }
  }
  ~DirLock() { ::close(fd_); }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

bool locked_by_other(const fs::path& dir) {
  const int fd = ::open((dir / ".lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  ::close(fd);
  return busy;
}

void write_unit(const Campaign& c, const fs::path& dir, std::size_t u, const std::vector<EpisodeResult>& eps,
                const std::array<FaultCounters, 2>& faults) {
  const WorkUnit& w = c.units[u];
  json head{{"unit", u}, {"cell", w.cell}, {"begin", w.begin}, {"end", w.end}, {"file_sha256", c.sha256}};
  if (c.faults[c.cells[w.cell].faults].any()) {
    head["faults"] = {{fault_dir_name(FaultDir::kToFirmware), faults[0].to_json()},
                      {fault_dir_name(FaultDir::kToSil), faults[1].to_json()}};
  }
  std::string text = head.dump() + "\n";
  for (const EpisodeResult& r : eps) text += episode_record(r).dump() + "\n";
  tools::write_file_atomically(dir / "units" / unit_name(u), text);
}

// Counters the worker processes share with the one that reports progress.
struct Shared {
  std::atomic<std::size_t> next{0};  // index into the pending list
  std::atomic<std::uint64_t> episodes{0};
  std::atomic<std::uint64_t> ticks{0};
};

struct Progress {
  std::ostream* out;
  std::string what;
  std::uint64_t total;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last{};
  bool tty = ::isatty(2) != 0;

  void show(std::uint64_t done, bool final = false) {
    if (out == nullptr) return;
    const auto now = std::chrono::steady_clock::now();
    // A log file (a Slurm job's) gets a line every 10 s, a terminal a live line.
    if (!final && now - last < (tty ? std::chrono::milliseconds(250) : std::chrono::milliseconds(10'000))) return;
    last = now;
    const double secs = std::chrono::duration<double>(now - t0).count();
    const double rate = secs > 0 ? static_cast<double>(done) / secs : 0;
    const std::string eta = rate > 0 ? format_hms(static_cast<double>(total - done) / rate) : "?";
    const int width = 30;
    const auto filled = total ? static_cast<int>(width * done / total) : width;
    char line[256];
    std::snprintf(line, sizeof line, "%s [%s%s] %llu/%llu episodes  %.0f ep/s  ETA %s   ", what.c_str(),
                  std::string(static_cast<std::size_t>(filled), '#').c_str(),
                  std::string(static_cast<std::size_t>(width - filled), '.').c_str(),
                  static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), rate, eta.c_str());
    *out << (tty ? "\r" : "") << line << (tty && !final ? "" : "\n") << std::flush;
  }
};

// Takes units off the shared list until none is left; `bar` (one process
// only) is shown after each.
void work(const Campaign& c, const fs::path& dir, const std::vector<std::size_t>& pending, Shared& sh,
          const std::atomic<int>* stop, Progress* bar) {
  for (std::size_t i; (i = sh.next.fetch_add(1)) < pending.size();) {
    std::array<FaultCounters, 2> faults{};
    const std::vector<EpisodeResult> eps = run_work_unit(c, c.units[pending[i]], stop, &sh.episodes, &faults);
    std::uint64_t ticks = 0;
    for (const EpisodeResult& r : eps) ticks += r.steps;
    sh.ticks += ticks;
    write_unit(c, dir, pending[i], eps, faults);
    if (bar != nullptr) bar->show(sh.episodes.load());
  }
}

// Runs the pending units in `jobs` processes (this one alone for jobs == 1).
void run_pending(const Campaign& c, const fs::path& dir, const std::vector<std::size_t>& pending, unsigned jobs,
                 const std::atomic<int>* stop, Shared& sh, Progress& bar) {
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, pending.size()));
  if (jobs <= 1) {
    work(c, dir, pending, sh, stop, &bar);
    return;
  }
  std::vector<pid_t> kids;
  std::string failure;
  const pid_t parent = ::getpid();
  for (unsigned j = 0; j < jobs; ++j) {
    const pid_t pid = ::fork();
    if (pid < 0) break;  // fewer workers: the ones started take every unit
    if (pid == 0) {
      // A parent killed outright (SIGKILL) stops its workers too, at the end of an episode.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(1);
      int code = 0;
      try {
        work(c, dir, pending, sh, stop, nullptr);
      } catch (const tools::Stopped& s) {
        code = tools::stopped_exit_code(s.sig);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "arcpilot campaign: worker %u: %s\n", j + 1, e.what());
        code = 1;
      }
      std::fflush(nullptr);
      ::_exit(code);
    }
    kids.push_back(pid);
  }
  if (kids.empty()) {
    work(c, dir, pending, sh, stop, &bar);
    return;
  }
  int stop_sig = 0;
  bool forwarded = false;
  while (!kids.empty()) {
    if (stop != nullptr && stop->load() != 0 && !forwarded) {
      // A signal to this process alone (kill PID, scancel) reaches the workers too.
      for (const pid_t k : kids) ::kill(k, stop->load());
      forwarded = true;
    }
    int status = 0;
    const pid_t done = ::waitpid(-1, &status, WNOHANG);
    if (done > 0) {
      kids.erase(std::remove(kids.begin(), kids.end(), done), kids.end());
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (code > 128 && code < 128 + 65) {
        stop_sig = code - 128;
      } else if (code != 0 && failure.empty()) {
        failure = "a worker process failed (exit status " + std::to_string(code) + ")";
        for (const pid_t k : kids) ::kill(k, SIGTERM);
      }
      continue;
    }
    bar.show(sh.episodes.load());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!failure.empty()) throw tools::Error(failure);
  if (stop_sig != 0) throw tools::Stopped(stop_sig);
}

std::string fixed1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
std::string pct(double v) { return fixed1(100 * v); }

// summary.json, episodes.jsonl and summary.md from a complete set of shards,
// every cell's episodes added up in episode order; then summary.png, whose
// failure only returns why.
std::string write_results(const std::vector<ShardDir>& shards, const fs::path& out, bool plots) {
  const json& campaign = shards.front().campaign;
  const std::size_t n_units = unit_count(campaign);
  std::vector<const ShardDir*> owner(n_units, nullptr);
  for (const ShardDir& s : shards) {
    for (const std::size_t u : s.units) {
      if (owner[u] != nullptr)
        dir_error(s.dir, "unit " + std::to_string(u) + " is in " + owner[u]->dir.string() + " too");
      owner[u] = &s;
    }
  }
  for (std::size_t u = 0; u < n_units; ++u) {
    if (owner[u] == nullptr) throw tools::Error("no shard holds unit " + std::to_string(u) + " of the campaign");
  }
  const json& cells = campaign.at("cells");
  std::vector<Summary> sums(cells.size());
  std::vector<std::array<FaultCounters, 2>> fault_sums(cells.size());
  const bool tracker_axis = cells.at(0).contains("tracker");
  const bool faults_axis = cells.at(0).contains("faults");
  for (std::size_t i = 0; i < cells.size(); ++i) {
    sums[i].scenario = cells[i].at("scenario").get<std::string>();
    (void)parse_mode(cells[i].at("mode").get<std::string>(), sums[i].mode);
    if (tracker_axis) (void)fw::parse_tracker(cells[i].at("tracker").get<std::string>(), sums[i].tracker);
    sums[i].shield = cells[i].at("shield").get<std::string>();
  }
  tools::OutputDir dir(out);
  tools::StagedFile episodes(dir / "episodes.jsonl");
  {
    std::ofstream eo(episodes.temp_path(), std::ios::binary);
    for (std::size_t u = 0; u < n_units; ++u) {
      const ShardDir& s = *owner[u];
      const std::size_t cell = campaign.at("units").at(u).at(0).get<std::size_t>();
      for (const EpisodeResult& r : read_unit(s.dir, campaign, u, &fault_sums[cell])) {
        sums[cell].add(r);
        json j = episode_json(r);
        j["cell"] = cell;
        eo << j.dump() << '\n';
      }
    }
    eo.close();
    if (!eo) throw tools::Error(episodes.temp_path().string() + ": cannot write");
  }
  json summary{{"format", kSummaryFormat},        {"version", kCampaignVersion},
               {"campaign", campaign.at("name")}, {"file_sha256", campaign.at("file_sha256")},
               {"seed", campaign.at("seed")},     {"episodes_per_cell", campaign.at("episodes")},
               {"blobs", campaign.at("blobs")}};
  json jcells = json::array();
  std::string table = std::string("| cell | blob | scenario | dynamics | mode | shield | ") +
                      (tracker_axis ? "tracker | " : "") + (faults_axis ? "faults | " : "") +
                      "episodes | success % [95 % CI] | collision % | timeout % | interventions % | mean steps "
                      "|\n|---|---|---|---|---|---|" +
                      (tracker_axis ? "---|" : "") + (faults_axis ? "---|" : "") + "---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    json j = sums[i].to_json();
    // Wall time differs from run to run; the summary holds results only.
    j.erase("wall_seconds");
    j.erase("ticks_per_second");
    j["cell"] = i;
    j["blob"] = cells[i].at("blob");
    j["dynamics"] = cells[i].at("dynamics");
    std::string extra;
    if (tracker_axis) {
      j["tracker"] = cells[i].at("tracker");
      extra += cells[i].at("tracker").get<std::string>() + " | ";
    }
    if (faults_axis) {
      const std::string spec = cells[i].at("fault_spec").get<std::string>();
      j["faults"] = {{"label", cells[i].at("faults")},
                     {"spec", spec},
                     {fault_dir_name(FaultDir::kToFirmware), fault_sums[i][0].to_json()},
                     {fault_dir_name(FaultDir::kToSil), fault_sums[i][1].to_json()}};
      extra += spec + " | ";
    }
    const auto [lo, hi] = wilson_interval(sums[i].successes, sums[i].episodes);
    table += "| " + std::to_string(i) + " | " + cells[i].at("blob").get<std::string>() + " | " + sums[i].scenario +
             " | " + cells[i].at("dynamics").get<std::string>() + " | " + mode_name(sums[i].mode) + " | " +
             sums[i].shield + " | " + extra + std::to_string(sums[i].episodes) + " | " + pct(sums[i].success_rate()) +
             " [" + pct(lo) + ", " + pct(hi) + "] | " + pct(j.at("collision_rate").get<double>()) + " | " +
             pct(j.at("timeout_rate").get<double>()) + " | " + pct(j.at("intervention_rate").get<double>()) + " | " +
             fixed1(j.at("mean_steps").get<double>()) + " |\n";
    jcells.push_back(std::move(j));
  }
  summary["cells"] = std::move(jcells);
  episodes.commit();
  tools::write_file_atomically(dir / "summary.md",
                               "# Campaign " + campaign.at("name").get<std::string>() + "\n\n" + table);
  tools::write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  dir.keep();
  if (!plots) return {};
  tools::StagedFile png(dir / "summary.png");
  try {
    run_plot("plot_campaign.py", {(dir / "summary.json").string(), png.temp_path().string()});
    png.commit();
  } catch (const tools::Error& e) {
    return e.what();
  }
  return {};
}

// The folders as one campaign's shards: same campaign, same N, each k once.
std::vector<ShardDir> read_shard_set(const std::vector<fs::path>& dirs, std::vector<std::uint32_t>* missing) {
  if (dirs.empty()) throw tools::Error("no shard folders given");
  std::vector<ShardDir> shards;
  for (const fs::path& d : dirs) shards.push_back(read_shard_dir(d));
  const ShardDir& first = shards.front();
  for (const ShardDir& s : shards) {
    if (s.campaign.at("file_sha256") != first.campaign.at("file_sha256")) {
      dir_error(s.dir, "a shard of another campaign file (sha256 " +
                           s.campaign.at("file_sha256").get<std::string>().substr(0, 12) + "…, " + first.dir.string() +
                           " has " + first.campaign.at("file_sha256").get<std::string>().substr(0, 12) + "…)");
    }
    if (s.campaign != first.campaign) {
      dir_error(s.dir, "the same campaign file with other blobs than " + first.dir.string() + " (blob sha256 differs)");
    }
    if (s.shard.count != first.shard.count) {
      dir_error(s.dir, "shard " + s.shard.text() + ", but " + first.dir.string() + " is shard " + first.shard.text());
    }
  }
  std::sort(shards.begin(), shards.end(),
            [](const ShardDir& a, const ShardDir& b) { return a.shard.index < b.shard.index; });
  for (std::size_t i = 1; i < shards.size(); ++i) {
    if (shards[i].shard.index == shards[i - 1].shard.index) {
      dir_error(shards[i].dir,
                "shard " + shards[i].shard.text() + " given twice (also " + shards[i - 1].dir.string() + ")");
    }
  }
  std::vector<std::uint32_t> absent;
  for (std::uint32_t k = 1, i = 0; k <= first.shard.count; ++k) {
    if (i < shards.size() && shards[i].shard.index == k) {
      ++i;
    } else {
      absent.push_back(k);
    }
  }
  if (missing != nullptr) *missing = absent;
  return shards;
}

}  // namespace

std::string format_hms(double seconds) {
  const auto t = static_cast<long long>(seconds + 0.5);
  char b[48];
  std::snprintf(b, sizeof b, "%lld:%02lld:%02lld", t / 3600, t / 60 % 60, t % 60);
  return b;
}

std::vector<EpisodeResult> run_work_unit(const Campaign& c, const WorkUnit& u, const std::atomic<int>* stop,
                                         std::atomic<std::uint64_t>* episodes_done,
                                         std::array<FaultCounters, 2>* faults) {
  const CampaignCell& cell = c.cells.at(u.cell);
  const world::Layout& layout = c.scenarios[cell.scenario].layout;
  const std::vector<std::uint8_t> blob = tools::read_blob_file(c.blobs[cell.blob].path.string());
  const FaultSpec& spec = c.faults[cell.faults];
  const std::string blob_path = c.blobs[cell.blob].path.string();
  std::unique_ptr<Dynamics> dyn = make_dynamics(cell.dynamics, layout, fw::FlightParams{});
  EpisodeOptions eo;
  eo.seed = c.seed;
  eo.mode = cell.mode;
  // Only the flight computer differs between the two kinds of cell.
  std::function<EpisodeResult(std::uint32_t)> fly;
  std::unique_ptr<tools::AlignedBlob> flash;
  std::unique_ptr<InProcessFirmware> fc;
  if (spec.any()) {
    // Over a bus: a fresh firmware per episode (run_faulty_episode).
    flash = std::make_unique<tools::AlignedBlob>(blob);
    fly = [&](std::uint32_t e) {
      try {
        return run_faulty_episode(layout, *dyn, *flash, cell.tracker, cell.shield, spec, e, eo, faults);
      } catch (const CampaignError& ex) {
        throw tools::Error(blob_path + ": " + ex.what());
      }
    };
  } else {
    // A fresh firmware and world per unit: a unit's results do not depend on
    // which units ran before it in the same process.
    fc = std::make_unique<InProcessFirmware>(blob);
    if (fc->error() != fw::BlobError::kOk) {
      throw tools::Error(blob_path + ": blob rejected: " + fw::blob_error_message(fc->error()));
    }
    if (c.tracker_axis) fc->set_tracker(cell.tracker);
    fc->set_shield(cell.shield);
    fly = [&](std::uint32_t e) {
      EpisodeResult r = run_episode(layout, *dyn, *fc, e, eo);
      r.interventions = fc->controller().status().overrides;
      r.override_reasons = fc->controller().status().overrides_by_reason;
      return r;
    };
  }
  std::vector<EpisodeResult> out;
  for (std::uint32_t e = u.begin; e < u.end; ++e) {
    if (stop != nullptr && stop->load() != 0) throw tools::Stopped(stop->load());
    out.push_back(fly(e));
    if (episodes_done != nullptr) ++*episodes_done;
  }
  return out;
}

ShardRunResult run_campaign_shard(const Campaign& c, const ShardRunOptions& opt) {
  if (opt.jobs < 1 || opt.jobs > kMaxCampaignJobs) {
    throw tools::Error("--jobs must be in 1.." + std::to_string(kMaxCampaignJobs));
  }
  const json campaign = campaign_json(c);
  const std::vector<std::size_t> mine = shard_units(c, opt.shard);
  tools::OutputDir dir(opt.out);
  std::error_code ec;
  fs::create_directories(dir / "units", ec);
  if (ec) dir_error(opt.out, "cannot create units/: " + ec.message());
  DirLock lock(opt.out);
  if (fs::exists(dir / "shard.json", ec)) {
    const ShardDir have = read_shard_dir(opt.out);
    if (have.campaign.at("file_sha256") != campaign.at("file_sha256")) {
      dir_error(opt.out, "holds a shard of another campaign file ('" + have.campaign.at("name").get<std::string>() +
                             "', sha256 " + have.campaign.at("file_sha256").get<std::string>().substr(0, 12) +
                             "…); use another --out");
    }
    if (have.campaign != campaign) dir_error(opt.out, "holds a shard run with other blob contents; use another --out");
    if (have.shard.index != opt.shard.index || have.shard.count != opt.shard.count) {
      dir_error(opt.out, "holds shard " + have.shard.text() + ", not " + opt.shard.text() + "; use another --out");
    }
  } else {
    tools::write_file_atomically(dir / "shard.json", json{{"format", kShardFormat},
                                                          {"version", kCampaignVersion},
                                                          {"shard", {opt.shard.index, opt.shard.count}},
                                                          {"shard_units", mine},
                                                          {"campaign", campaign}}
                                                             .dump(1) +
                                                         "\n");
  }
  dir.keep();
  // Leftovers of a run that was killed (temporary files of unfinished units).
  for (const auto& e : fs::directory_iterator(dir / "units", ec)) {
    if (e.path().filename().string().starts_with(".partial-")) fs::remove(e.path(), ec);
  }

  std::vector<std::size_t> pending;
  std::uint64_t pending_episodes = 0;
  for (const std::size_t u : mine) {
    if (!unit_done(opt.out, u)) {
      pending.push_back(u);
      pending_episodes += c.units[u].end - c.units[u].begin;
    }
  }
  ShardRunResult res;
  res.units = mine.size();
  res.units_skipped = mine.size() - pending.size();

  // Shared with the worker processes (fork keeps the mapping).
  void* mem = ::mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) throw tools::Error("cannot map memory for the worker processes");
  std::unique_ptr<Shared, void (*)(Shared*)> sh(new (mem) Shared, [](Shared* p) { ::munmap(p, sizeof(Shared)); });
  Progress bar{opt.progress, c.name + " " + opt.shard.text(), pending_episodes};
  if (opt.progress != nullptr && res.units_skipped > 0) {
    *opt.progress << c.name << " " << opt.shard.text() << ": " << res.units_skipped << " of " << res.units
                  << " units already done, " << pending.size() << " to run\n";
  }
  try {
    run_pending(c, opt.out, pending, opt.jobs, opt.stop, *sh, bar);
  } catch (const tools::Stopped& s) {
    bar.show(sh->episodes.load(), true);
    std::size_t done = 0;
    for (const std::size_t u : mine) done += unit_done(opt.out, u) ? 1u : 0u;
    throw CampaignShardInterrupted(s.sig, "interrupted by " + tools::signal_name(s.sig) + ": " + std::to_string(done) +
                                              " of " + std::to_string(mine.size()) + " units done in " +
                                              opt.out.string() + "; run again to continue");
  }
  bar.show(sh->episodes.load(), true);
  res.episodes_run = sh->episodes.load();
  res.ticks_run = sh->ticks.load();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - bar.t0).count();
  if (opt.shard.count == 1) {
    res.plot_warning = write_results({read_shard_dir(opt.out)}, opt.out, opt.plots);
    res.merged = true;
  }
  return res;
}

std::string merge_campaign_shards(const std::vector<fs::path>& dirs, const fs::path& out, bool plots) {
  std::vector<std::uint32_t> missing;
  const std::vector<ShardDir> shards = read_shard_set(dirs, &missing);
  if (!missing.empty()) {
    std::string list;
    for (const std::uint32_t k : missing) {
      list += list.empty() ? "" : ", ";
      list += std::to_string(k);
    }
    throw tools::Error("shards missing: " + list + " of " + std::to_string(shards.front().shard.count) +
                       " (no folder given holds them)");
  }
  for (const ShardDir& s : shards) {
    const std::vector<std::size_t>& units = s.units;
    const std::size_t done = static_cast<std::size_t>(
        std::count_if(units.begin(), units.end(), [&](std::size_t u) { return unit_done(s.dir, u); }));
    if (done != units.size()) {
      dir_error(s.dir, "shard " + s.shard.text() + " is not finished (" + std::to_string(done) + " of " +
                           std::to_string(units.size()) + " units)");
    }
  }
  return write_results(shards, out, plots);
}

bool CampaignState::complete() const {
  return missing.empty() &&
         std::all_of(shards.begin(), shards.end(), [](const ShardState& s) { return s.units_done == s.units; });
}

CampaignState campaign_state(const std::vector<fs::path>& dirs) {
  CampaignState st;
  const std::vector<ShardDir> shards = read_shard_set(dirs, &st.missing);
  st.name = shards.front().campaign.at("name").get<std::string>();
  st.sha256 = shards.front().campaign.at("file_sha256").get<std::string>();
  st.shard_count = shards.front().shard.count;
  for (const ShardDir& s : shards) {
    ShardState ss{s.dir, s.shard, 0, 0, locked_by_other(s.dir)};
    const std::vector<std::size_t>& units = s.units;
    ss.units = units.size();
    for (const std::size_t u : units) ss.units_done += unit_done(s.dir, u) ? 1u : 0u;
    st.shards.push_back(ss);
  }
  return st;
}

}  // namespace arcpilot::sil
