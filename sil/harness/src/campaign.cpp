#include "arcpilot/sil/campaign.hpp"

#include <chrono>
#include <cstdio>
#include <unistd.h>
#include <fstream>
#include <iterator>
#include <memory>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/fw/protocol.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/platform.hpp"
#include "arcpilot/sil/candump_log.hpp"
#include "arcpilot/sil/firmware_process.hpp"
#include "arcpilot/sil/lockstep.hpp"
#include "arcpilot/sil/plot.hpp"
#include "arcpilot/tools/aligned_blob.hpp"

namespace arcpilot::sil {

namespace fs = std::filesystem;

nlohmann::json CampaignResult::to_json() const {
  nlohmann::json j = summary.to_json();
  j["missed_deadlines"] = missed_deadlines;
  j["bus"] = bus;
  j["dynamics"] = dynamics;
  return j;
}

namespace {

std::vector<std::uint8_t> read_blob(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw CampaignError("cannot read blob " + p.string());
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Checked here too, so that a bad blob is reported before any bus is opened.
  fw::BlobInfo info;
  const fw::BlobError e = fw::parse_blob(tools::AlignedBlob(bytes).bytes(), info);
  if (e != fw::BlobError::kOk) throw CampaignError("blob " + p.string() + " rejected: " + fw::blob_error_message(e));
  return bytes;
}

std::string log_iface(const std::string& bus) {
  if (bus.rfind("socketcan:", 0) == 0) return bus.substr(10);
  if (bus.rfind("unix:", 0) == 0) return "unixbus";
  return "loopback";
}

// The firmware in this process, on the other endpoint of the loopback bus.
struct InProcessApp {
  hal::host::MonotonicClock clock;
  hal::host::StderrLog log{"arcpilot-fw", hal::LogLevel::kWarn};
  std::unique_ptr<fw::Controller> ctrl = std::make_unique<fw::Controller>(&clock);
  std::unique_ptr<hal::host::LinuxCanBus> bus;
  std::unique_ptr<fw::FlightApp> app;
  std::unique_ptr<tools::AlignedBlob> flash;
};

}  // namespace

CampaignResult run_campaign(const CampaignOptions& opt, std::ostream* progress) {
  // Everything that can be wrong with the input is found before anything runs.
  const world::LoadResult lr = world::resolve_scenario(opt.scenario);
  if (!lr.ok()) throw CampaignError(lr.error);
  const world::Layout& layout = *lr.layout;
  const std::vector<std::uint8_t> blob = read_blob(opt.blob);
  if (opt.episodes == 0) throw CampaignError("--episodes must be at least 1");

  std::ofstream jsonl, traj;
  CandumpLog candump;
  if (opt.out_dir) {
    std::error_code ec;
    fs::create_directories(*opt.out_dir, ec);
    if (ec) throw CampaignError("cannot create output folder " + opt.out_dir->string() + ": " + ec.message());
    jsonl.open(*opt.out_dir / "episodes.jsonl");
    traj.open(*opt.out_dir / "trajectories.csv");
    std::ofstream(*opt.out_dir / "scenario.toml") << world::scenario_to_toml(layout);
    std::string err;
    if (!jsonl || !traj || !candump.open(*opt.out_dir / "bus.log", log_iface(opt.bus), err)) {
      throw CampaignError("cannot write into " + opt.out_dir->string());
    }
    traj << trajectory_header() << '\n';
  }

  // The bus and the firmware on its other end.
  std::string err;
  hal::host::BusOptions filter;
  filter.filter_id = fw::proto::kIdBase;
  filter.filter_mask = fw::proto::kIdMask;
  std::unique_ptr<hal::host::LinuxCanBus> bus = hal::host::open_bus(opt.bus, err, filter);
  if (!bus) throw CampaignError("bus " + opt.bus + ": " + err);

  InProcessApp local;
  FirmwareProcess child;
  std::function<void()> pump;
  if (opt.bus == "loopback") {
    local.bus = bus->open_peer(err);
    if (!local.bus) throw CampaignError("loopback: " + err);
    fw::FlightAppConfig cfg;
    cfg.poll_timeout_us = 0;
    cfg.status_period_us = 0;
    local.app = std::make_unique<fw::FlightApp>(*local.bus, local.clock, local.log, *local.ctrl, cfg);
    local.flash = std::make_unique<tools::AlignedBlob>(blob);
    local.app->init(local.flash->bytes());
    pump = [&local] { local.app->poll(); };
  } else if (!opt.external_fw) {
    const fs::path dir = opt.out_dir ? *opt.out_dir : fs::temp_directory_path();
    const fs::path flash = dir / ("arcpilot-fw-flash-" + std::to_string(getpid()) + ".bin");
    std::ofstream(flash, std::ios::binary).write(reinterpret_cast<const char*>(blob.data()),
                                                 static_cast<std::streamsize>(blob.size()));
    const fs::path fw_log = opt.out_dir ? *opt.out_dir / "firmware.log" : fs::path{};
    const fs::path bin = opt.fw_binary.empty() ? default_firmware_binary() : opt.fw_binary;
    if (!child.start(bin, opt.bus, flash, fw_log, err)) throw CampaignError(err);
  }

  LockstepOptions lo;
  lo.timeout_us = opt.timeout_ms * 1000;
  lo.realtime = opt.realtime;
  Lockstep lockstep(*bus, lo, pump, opt.out_dir ? &candump : nullptr);
  if (!lockstep.wait_for_status(opt.startup_timeout_ms * 1000)) {
    if (auto e = child.ended()) throw CampaignError("arcpilot-fw " + *e + " before it answered on " + opt.bus);
    throw CampaignError("no firmware answered on " + opt.bus + " within " + std::to_string(opt.startup_timeout_ms) +
                        " ms");
  }
  if (lockstep.last_status().state == fw::FwState::kBoot) {
    throw CampaignError("the firmware refuses to arm: " +
                        std::string(fw::blob_error_message(static_cast<fw::BlobError>(lockstep.last_status().blob_error))));
  }

  BusFirmware fc(lockstep);
  std::unique_ptr<Dynamics> dyn = make_dynamics(opt.dynamics, layout, fw::FlightParams{});
  EpisodeOptions eo;
  eo.seed = opt.seed;
  eo.mode = opt.mode;

  CampaignResult res;
  res.bus = opt.bus;
  res.dynamics = dynamics_name(opt.dynamics);
  res.summary.scenario = layout.name;
  res.summary.mode = opt.mode;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint32_t ep = 0; ep < opt.episodes; ++ep) {
    std::ostream* rows = (opt.out_dir && ep < opt.trajectory_episodes) ? &traj : nullptr;
    EpisodeResult r;
    try {
      r = run_episode(layout, *dyn, fc, ep, eo, rows);
    } catch (const FirmwareUnresponsive& e) {
      const auto ended = child.ended();
      throw CampaignError(std::string(e.what()) + (ended ? "; arcpilot-fw " + *ended : std::string{}) +
                          " in episode " + std::to_string(ep) +
                          (opt.out_dir ? "; logs so far are in " + opt.out_dir->string() : std::string{}));
    }
    res.summary.add(r);
    res.episodes.push_back(r);
    if (jsonl.is_open()) jsonl << episode_json(r).dump() << '\n';
    if (auto e = child.ended()) {
      throw CampaignError("arcpilot-fw " + *e + " during episode " + std::to_string(ep) +
                          (opt.out_dir ? "; logs so far are in " + opt.out_dir->string() : std::string{}));
    }
    if (progress) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      char line[160];
      std::snprintf(line, sizeof line, "\r%s ep %u/%u  success %.1f %%  missed %llu  %.0f ticks/s   ",
                    layout.name.c_str(), ep + 1, opt.episodes, 100 * res.summary.success_rate(),
                    static_cast<unsigned long long>(lockstep.counters().missed_deadlines),
                    secs > 0 ? static_cast<double>(res.summary.ticks) / secs : 0.0);
      *progress << line << std::flush;
    }
  }
  res.summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.missed_deadlines = lockstep.counters().missed_deadlines;
  if (progress) *progress << '\n';
  child.stop();

  if (opt.out_dir) {
    jsonl.close();
    traj.close();
    candump.flush();
    std::ofstream(*opt.out_dir / "summary.json") << res.to_json().dump(2) << '\n';
    if (opt.plots && !run_plot("plot_run.py",
                               {(*opt.out_dir / "scenario.toml").string(), (*opt.out_dir / "trajectories.csv").string(),
                                opt.out_dir->string()},
                               err)) {
      throw CampaignError(err);
    }
  }
  return res;
}

}  // namespace arcpilot::sil
