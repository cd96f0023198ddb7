#include "arcpilot/sil/campaign.hpp"

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <span>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/fw/protocol.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/platform.hpp"
#include "arcpilot/sil/candump_log.hpp"
#include "arcpilot/sil/firmware_process.hpp"
#include "arcpilot/sil/lockstep.hpp"
#include "arcpilot/sil/plot.hpp"
#include "arcpilot/sil/target_image.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/stop.hpp"

namespace arcpilot::sil {

namespace fs = std::filesystem;

nlohmann::json CampaignResult::to_json() const {
  nlohmann::json j = summary.to_json();
  j["missed_deadlines"] = missed_deadlines;
  j["max_inference_us"] = max_inference_us;
  j["fw_track_ticks"] = fw_track_ticks;
  j["fw_escapes"] = fw_escapes;
  j["bus"] = bus;
  j["dynamics"] = dynamics;
  if (!faults.is_null()) {
    j["faults"] = faults;
    j["late_commands"] = late_commands;
  }
  return j;
}

namespace {

// Runs `step`; a tools::Error of its input or environment becomes the
// campaign's own error, with the same message.
template <typename F>
auto campaign_step(F&& step) {
  try {
    return step();
  } catch (const CampaignError&) {
    throw;
  } catch (const tools::Error& e) {
    throw CampaignError(e.what());
  }
}

std::vector<std::uint8_t> read_blob(const fs::path& p) {
  const std::vector<std::uint8_t> bytes = campaign_step([&] { return tools::read_blob_file(p.string()); });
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

  // The firmware on the other end of the SIL's loopback bus, answering as soon
  // as it is pumped. A rejected blob shows in its Status frames, as from a process.
  void start(hal::host::LinuxCanBus& sil_bus, std::span<const std::uint8_t> flash_bytes, fw::TrackerKind tracker,
             fw::ControllerKind controller = fw::ControllerKind::kPolicy, bool shield = false) {
    std::string err;
    bus = sil_bus.open_peer(err);
    if (!bus) throw CampaignError("loopback: " + err);
    fw::FlightAppConfig cfg;
    cfg.poll_timeout_us = 0;
    cfg.status_period_us = 0;
    app = std::make_unique<fw::FlightApp>(*bus, clock, log, *ctrl, cfg);
    ctrl->set_tracker(tracker);
    ctrl->set_controller(controller);
    ctrl->set_shield(shield);
    (void)app->init(flash_bytes);
  }
};

// The run's files in --out. They are written under temporary names while the run
// goes and renamed into place at its end; destroyed before that (bad input, a bus
// or firmware that does not come up) they are removed, with the folder if this
// run created it. A run that stops midway keeps its logs so far (commit_logs) but
// no summary.json: that file exists only for a complete run.
struct RunFiles {
  tools::OutputDir dir;
  tools::StagedFile episodes, trajectories, bus_log, scenario, firmware_log, summary, faults_log;
  std::ofstream jsonl, traj, faults;
  CandumpLog candump;

  explicit RunFiles(const fs::path& d)
      : dir(d),
        episodes(dir / "episodes.jsonl"),
        trajectories(dir / "trajectories.csv"),
        bus_log(dir / "bus.log"),
        scenario(dir / "scenario.toml"),
        firmware_log(dir / "firmware.log"),
        summary(dir / "summary.json"),
        faults_log(dir / "faults.log") {}

  void open(const world::Layout& layout, const std::string& bus, bool with_faults) {
    for (const char* f :
         {"episodes.jsonl", "trajectories.csv", "bus.log", "scenario.toml", "summary.json", "faults.log"}) {
      if (fs::is_directory(dir / f)) throw CampaignError((dir / f).string() + ": is a directory, not a file to write");
    }
    jsonl.open(episodes.temp_path());
    traj.open(trajectories.temp_path());
    std::ofstream(scenario.temp_path()) << world::scenario_to_toml(layout);
    const auto cannot_write = [this] { throw CampaignError("cannot write into " + dir.path().string()); };
    if (with_faults) faults.open(faults_log.temp_path());
    if (!jsonl || !traj || !fs::exists(scenario.temp_path()) || (with_faults && !faults)) cannot_write();
    try {
      candump.open(bus_log.temp_path(), log_iface(bus));
    } catch (const tools::Error&) {
      cannot_write();
    }
    traj << trajectory_header() << '\n';
  }

  // Closes the logs and renames them into place.
  void commit_logs() {
    jsonl.close();
    traj.close();
    if (faults.is_open()) faults.close();
    const bool bus_ok = candump.close();
    if (!jsonl || !traj || !faults || !bus_ok) throw CampaignError("cannot write into " + dir.path().string());
    for (tools::StagedFile* f : {&episodes, &trajectories, &bus_log, &scenario, &firmware_log, &faults_log}) {
      if (fs::exists(f->temp_path())) f->commit();
    }
    dir.keep();
  }

  // A run that stopped midway: its logs so far, and nothing that claims a
  // complete run (an earlier run's summary and plots in the same folder go).
  void keep_incomplete() noexcept {
    try {
      commit_logs();
    } catch (const std::exception&) {
      // The run has already failed; its own message says why.
    }
    std::error_code ec;
    for (const char* f : {"summary.json", "trajectories.png", "tracking.png"}) fs::remove(dir / f, ec);
  }
};

// The last line the child firmware wrote to its log, for an error message.
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// Checks the stop flag before every tick, so a signal ends the run within one
// tick (at most one command deadline).
class StoppableFirmware final : public FlightComputer {
 public:
  StoppableFirmware(FlightComputer& inner, const std::atomic<int>* stop) : inner_(inner), stop_(stop) {}
  fw::Command exchange(const fw::SensorSet& s, std::uint32_t sim_time_ms, bool new_episode) override {
    if (stop_ != nullptr) {
      if (const int sig = stop_->load()) throw tools::Stopped(sig);
    }
    return inner_.exchange(s, sim_time_ms, new_episode);
  }
  std::uint64_t missed_deadlines() const override { return inner_.missed_deadlines(); }

 private:
  FlightComputer& inner_;
  const std::atomic<int>* stop_;
};

}  // namespace

CampaignResult run_campaign(const CampaignOptions& opt, std::ostream* progress) {
  // 1. Everything that can be wrong with the input is found before anything is
  // opened or created.
  if (opt.episodes == 0) throw CampaignError("--episodes must be at least 1");
  const world::Layout layout = campaign_step([&] { return world::resolve_scenario(opt.scenario); });
  const std::vector<std::uint8_t> blob = read_blob(opt.blob);
  const bool on_target = !opt.target.empty();
  if (on_target) {
    if (opt.target != kTargetBoard) {
      throw CampaignError("--target must be " + std::string(kTargetBoard) + ", not " + opt.target);
    }
    if (opt.bus != "loopback") {
      throw CampaignError("--target brings its own bus (SLCAN on the image's UART0): leave out --bus " + opt.bus);
    }
    if (opt.external_fw) throw CampaignError("--target starts the image itself: leave out --external-fw");
  } else if (opt.icount) {
    throw CampaignError("--icount counts the board image's instructions: it needs --target");
  }
  if (!on_target && opt.bus.starts_with("slcan:") && !opt.external_fw) {
    throw CampaignError("--bus " + opt.bus +
                        ": a serial line has two ends, so the firmware must already be on it (--external-fw), "
                        "or use --target " +
                        std::string(kTargetBoard));
  }
  const bool child_fw = !on_target && opt.bus != "loopback" && !opt.external_fw;
  const fs::path fw_bin = opt.fw_binary.empty() ? default_firmware_binary() : opt.fw_binary;
  if (child_fw) {
    if (std::string why = firmware_binary_problem(fw_bin); !why.empty()) throw CampaignError(why);
  }
  const std::string bus_name = on_target ? "slcan:" + opt.target : opt.bus;

  // 2. The output folder and files (temporary names), the bus, the firmware.
  std::optional<RunFiles> files;
  if (opt.out_dir) {
    campaign_step([&] { files.emplace(*opt.out_dir); });
    files->open(layout, bus_name, opt.faults.any());
  }
  // The board image listens on its UART socket before the bus can connect to it.
  FirmwareProcess child;
  TargetImage target;
  std::string bus_spec = opt.bus;
  if (on_target) {
    const fs::path log = files ? files->firmware_log.temp_path() : fs::path{};
    TargetOptions to;
    to.image = opt.image;
    to.icount = opt.icount;
    campaign_step([&] { target.start(to, blob, log); });
    if (!target.wait_listening(std::chrono::milliseconds(opt.startup_timeout_ms))) {
      const std::string said = files ? last_line(files->firmware_log.temp_path()) : std::string{};
      throw CampaignError(
          (target.ended() ? *target.ended() : std::string("qemu-system-arm did not open its UART socket")) +
          " before the image answered" + (said.empty() ? std::string{} : " (" + said + ")"));
    }
    bus_spec = target.bus_spec();
  }
  const auto fw_ended = [&]() -> std::optional<std::string> {
    if (on_target) return target.ended();
    if (auto e = child.ended()) return "arcpilot-fw " + *e;
    return std::nullopt;
  };
  std::string err;
  std::unique_ptr<hal::host::LinuxCanBus> bus = hal::host::open_bus(bus_spec, err);
  if (!bus) throw CampaignError("bus " + bus_name + ": " + err);
  if (!bus->set_filter(fw::proto::kIdBase, fw::proto::kIdMask)) {
    throw CampaignError("bus " + bus_name + ": cannot set the acceptance filter");
  }

  InProcessApp local;
  std::function<void()> pump;
  // With the firmware's shield a hostile pilot stands in for the policy inside
  // the firmware, so that the shield judges it: the in-process firmware only.
  std::optional<HostileCandidates> inside;
  if (opt.hostile && opt.fw_shield && (on_target || opt.bus != "loopback")) {
    throw CampaignError("a hostile pilot behind the firmware's shield needs the in-process firmware (--bus loopback)");
  }
  if (!on_target && opt.bus == "loopback") {
    local.flash = std::make_unique<tools::AlignedBlob>(blob);
    local.start(*bus, local.flash->bytes(), opt.tracker, opt.controller, opt.fw_shield);
    if (opt.hostile && opt.fw_shield) {
      inside.emplace(*opt.hostile, opt.seed);
      local.ctrl->set_candidate_source(&*inside);
    }
    pump = [&local] { local.app->poll(); };
  } else if (child_fw) {
    const fs::path fw_log = files ? files->firmware_log.temp_path() : fs::path{};
    campaign_step([&] {
      child.start(fw_bin, opt.bus, blob, fw_log,
                  {"--tracker", fw::tracker_name(opt.tracker), "--controller", fw::controller_name(opt.controller),
                   "--shield", opt.fw_shield ? "on" : "off"});
    });
  }

  // Faults sit between the SIL and the bus; the start-up handshake below is
  // clean (FaultBus::arm), so a lost first Status is not a dead firmware.
  const bool faulty = opt.faults.any();
  FaultBus fault_bus(*bus, opt.faults, fault_seed(opt.seed));
  LockstepOptions lo;
  lo.timeout_us = opt.timeout_ms * 1000;
  lo.realtime = opt.realtime;
  lo.hold_late_commands = faulty;
  lo.log_sends = !faulty;
  Lockstep lockstep(faulty ? static_cast<hal::CanBus&>(fault_bus) : *bus, lo, pump, files ? &files->candump : nullptr);
  if (faulty) {
    fault_bus.set_tap([&lockstep](const hal::CanFrame& f) { lockstep.log_wire(f); });
    if (files) fault_bus.set_log(&files->faults);
  }
  // Wait for the firmware in slices, so that a child that dies at once or a stop
  // signal ends the wait early.
  const auto startup_end = std::chrono::steady_clock::now() + std::chrono::milliseconds(opt.startup_timeout_ms);
  bool up = false;
  while (!up) {
    const auto left =
        std::chrono::duration_cast<std::chrono::microseconds>(startup_end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    up = lockstep.wait_for_status(static_cast<std::uint32_t>(std::min<std::int64_t>(left.count(), 100'000)));
    if (!up && (fw_ended() || (opt.stop != nullptr && opt.stop->load() != 0))) break;
  }
  if (!up) {
    if (opt.stop != nullptr && opt.stop->load() != 0) {
      throw CampaignInterrupted(opt.stop->load(), "interrupted by " + tools::signal_name(opt.stop->load()) +
                                                      " before the firmware answered; nothing written");
    }
    if (auto e = fw_ended()) {
      const std::string said = files ? last_line(files->firmware_log.temp_path()) : std::string{};
      throw CampaignError(*e + " before it answered on " + bus_name +
                          (said.empty() ? std::string{} : " (" + said + ")"));
    }
    throw CampaignError("no firmware answered on " + bus_name + " within " + std::to_string(opt.startup_timeout_ms) +
                        " ms");
  }
  if (lockstep.last_status().state == fw::FwState::kBoot) {
    throw CampaignError("the firmware refuses to arm: " + std::string(fw::blob_error_message(static_cast<fw::BlobError>(
                                                              lockstep.last_status().blob_error))));
  }

  // 3. The run.
  fault_bus.arm();
  // With faults, misses in a row are the faults' doing: the in-process firmware
  // cannot hang (no check), a process gets a wider margin.
  const std::uint32_t max_misses =
      !faulty ? 10u : (pump ? std::numeric_limits<std::uint32_t>::max() : kFaultMaxConsecutiveMisses);
  BusFirmware bus_fc(lockstep, max_misses);
  StoppableFirmware stoppable(bus_fc, opt.stop);
  std::unique_ptr<Dynamics> dyn = make_dynamics(opt.dynamics, layout, fw::FlightParams{});
  std::optional<HostilePilot> hostile;
  if (opt.hostile && !inside) hostile.emplace(*opt.hostile, opt.seed, &stoppable);
  FlightComputer& pilot = hostile ? static_cast<FlightComputer&>(*hostile) : stoppable;
  std::optional<MapShield> shield;
  if (opt.map_shield) {
    MapShieldOptions so = *opt.map_shield;
    so.arc_model = opt.dynamics == DynamicsKind::kOde;  // predict the airframe being flown
    shield.emplace(pilot, layout, *dyn, so);
  }
  FlightComputer& fc = shield ? static_cast<FlightComputer&>(*shield) : pilot;
  EpisodeOptions eo;
  eo.seed = opt.seed;
  eo.mode = opt.mode;

  CampaignResult res;
  res.bus = bus_name;
  res.dynamics = dynamics_name(opt.dynamics);
  res.summary.scenario = layout.name;
  res.summary.mode = opt.mode;
  res.summary.tracker = opt.tracker;
  res.summary.controller = opt.controller;
  if (opt.fw_shield) res.summary.shield = "on";
  if (shield) res.summary.shield = shield_map_name(opt.map_shield->map);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint32_t ep = 0;
  try {
    for (; ep < opt.episodes; ++ep) {
      std::ostream* rows = (files && ep < opt.trajectory_episodes) ? &files->traj : nullptr;
      EpisodeResult r;
      try {
        const LockstepCounters before = lockstep.counters();
        if (inside) inside->begin_episode();
        r = run_episode(layout, *dyn, fc, ep, eo, rows);
        if (shield) shield->annotate(r);
        // Read a tick late: an override on an episode's last tick counts in the next.
        if (opt.fw_shield) {
          const LockstepCounters& now = lockstep.counters();
          r.interventions = static_cast<std::uint32_t>(now.overrides_reported - before.overrides_reported);
          for (std::size_t i = 0; i < r.override_reasons.size(); ++i) {
            r.override_reasons[i] =
                static_cast<std::uint32_t>(now.override_reasons_reported[i] - before.override_reasons_reported[i]);
          }
        }
      } catch (const FirmwareUnresponsive& e) {
        const auto ended = fw_ended();
        throw CampaignError(std::string(e.what()) + (ended ? "; " + *ended : std::string{}) + " in episode " +
                            std::to_string(ep));
      }
      res.summary.add(r);
      res.episodes.push_back(r);
      if (files) files->jsonl << episode_json(r).dump() << '\n';
      if (opt.stop != nullptr && opt.stop->load() != 0) throw tools::Stopped(opt.stop->load());
      if (auto e = fw_ended()) throw CampaignError(*e + " during episode " + std::to_string(ep));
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
  } catch (const std::exception& e) {
    // Midway: the logs so far are kept, marked incomplete by the missing summary.
    if (progress) *progress << '\n';
    child.stop();
    target.stop();
    const std::string done =
        std::to_string(res.episodes.size()) + " of " + std::to_string(opt.episodes) + " episodes done";
    const std::string kept = files ? "; run incomplete (" + done + "): logs so far are in " +
                                         files->dir.path().string() + ", no summary.json"
                                   : "; run incomplete (" + done + ")";
    if (files) files->keep_incomplete();
    if (const auto* s = dynamic_cast<const tools::Stopped*>(&e)) {
      throw CampaignInterrupted(
          s->sig, "interrupted by " + tools::signal_name(s->sig) + " in episode " + std::to_string(ep) + kept);
    }
    if (dynamic_cast<const CampaignError*>(&e) != nullptr) throw CampaignError(e.what() + kept);
    throw CampaignError(std::string(e.what()) + " in episode " + std::to_string(ep) + kept);
  }
  res.summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.missed_deadlines = lockstep.counters().missed_deadlines;
  res.max_inference_us = lockstep.counters().max_inference_us;
  res.fw_track_ticks = lockstep.counters().track_reported;
  res.fw_escapes = lockstep.counters().escapes_reported;
  if (faulty) {
    res.faults = fault_bus.to_json();
    res.late_commands = lockstep.counters().late_commands;
  }
  if (progress) *progress << '\n';
  child.stop();
  target.stop();

  // 4. A complete run: logs, then the summary, then the plots.
  if (files) {
    files->commit_logs();
    campaign_step([&] {
      tools::write_file_atomically(files->summary.path(), res.to_json().dump(2) + "\n");
      if (opt.plots) plot_run_into(files->scenario.path(), files->trajectories.path(), files->dir.path());
    });
  }
  return res;
}

}  // namespace arcpilot::sil

namespace arcpilot::sil {

EpisodeResult run_faulty_episode(const world::Layout& layout, Dynamics& dyn, const tools::AlignedBlob& flash,
                                 fw::TrackerKind tracker, bool shield, const FaultSpec& faults, std::uint64_t episode,
                                 const EpisodeOptions& eo, std::array<FaultCounters, 2>* counts) {
  std::string err;
  std::unique_ptr<hal::host::LinuxCanBus> bus = hal::host::open_bus("loopback", err);
  if (!bus) throw CampaignError("loopback: " + err);
  if (!bus->set_filter(fw::proto::kIdBase, fw::proto::kIdMask)) throw CampaignError("loopback: filter refused");
  InProcessApp local;
  // FAILSAFE and back is what faults do: thousands of warnings would say nothing.
  local.log.set_threshold(hal::LogLevel::kError);
  local.start(*bus, flash.bytes(), tracker, fw::ControllerKind::kPolicy, shield);
  FaultBus fault_bus(*bus, faults, fault_seed(eo.seed, episode));
  LockstepOptions lo;
  lo.hold_late_commands = true;
  Lockstep lockstep(fault_bus, lo, [&local] { local.app->poll(); });
  if (!lockstep.wait_for_status(1'000'000) || lockstep.last_status().state == fw::FwState::kBoot) {
    throw CampaignError("the firmware refuses to arm: " + std::string(fw::blob_error_message(static_cast<fw::BlobError>(
                                                              lockstep.last_status().blob_error))));
  }
  fault_bus.arm();
  BusFirmware fc(lockstep, std::numeric_limits<std::uint32_t>::max());
  EpisodeResult r = run_episode(layout, dyn, fc, episode, eo);
  r.interventions = local.ctrl->status().overrides;  // in process: exact, no tick late
  r.override_reasons = local.ctrl->status().overrides_by_reason;
  if (counts != nullptr) {
    (*counts)[0] += fault_bus.counters(FaultDir::kToFirmware);
    (*counts)[1] += fault_bus.counters(FaultDir::kToSil);
  }
  return r;
}

}  // namespace arcpilot::sil
