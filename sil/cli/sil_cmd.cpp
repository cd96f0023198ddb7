#include "arcpilot/cli/sil_cmd.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

#include "arcpilot/sil/campaign.hpp"
#include "arcpilot/sil/target_image.hpp"
#include "arcpilot/tools/cli_int.hpp"
#include "arcpilot/tools/stop.hpp"

namespace arcpilot::cli {

namespace {

// Bounds of the integer flags (a run's results are all kept in memory).
constexpr std::uint32_t kMaxEpisodes = 1'000'000;
constexpr std::uint32_t kMaxTimeoutMs = 60'000;

struct SilArgs {
  sil::CampaignOptions opt;
  std::string dynamics = "kinematic";
  std::string mode = "capture";
  std::string tracker = "orbit";
  std::string controller = "policy";
  std::string shield = "on";
  std::string pilot = "firmware";
  std::string faults;
  std::string out;
  bool json = false;
  bool quiet = false;
  bool no_plots = false;
  bool timeout_given = false;
  bool shield_given = false;
};

[[noreturn]] void fail(const std::string& what, int code = 2) {
  std::fprintf(stderr, "arcpilot sil: %s\n", what.c_str());
  throw CLI::RuntimeError(code);
}

void run(SilArgs& a) {
  // The image flies without the shield (docs/TARGET.md: SPEC §6's step budget
  // has no room for it), so there the default is what it flies.
  if (!a.opt.target.empty() && !a.shield_given) a.shield = "off";
  if (!sil::parse_dynamics(a.dynamics, a.opt.dynamics)) fail("--dynamics must be kinematic or ode, not " + a.dynamics);
  if (!sil::parse_mode(a.mode, a.opt.mode)) fail("--mode must be capture or tracking, not " + a.mode);
  if (!fw::parse_tracker(a.tracker, a.opt.tracker)) fail("--tracker must be policy or orbit, not " + a.tracker);
  if (!fw::parse_controller(a.controller, a.opt.controller))
    fail("--controller must be policy or rule, not " + a.controller);
  if (a.shield == "map") {
    a.opt.map_shield = sil::MapShieldOptions{};
  } else if (a.shield == "on") {
    a.opt.fw_shield = true;
  } else if (a.shield != "off") {
    fail("--shield must be off, on or map, not " + a.shield);
  }
  if (a.pilot != "firmware") {
    sil::HostileKind k{};
    if (!sil::parse_hostile(a.pilot, k))
      fail("--pilot must be firmware, turn, flip, nan, random or replay, not " + a.pilot);
    a.opt.hostile = k;
    if (a.opt.fw_shield && a.opt.bus != "loopback")
      fail("--pilot " + a.pilot +
           " with --shield on (the default) flies the pilot inside the firmware, which needs --bus loopback (the "
           "in-process firmware); or fly it with --shield off or map");
  }
  try {
    a.opt.faults = sil::parse_fault_spec(a.faults);
  } catch (const tools::Error& e) {
    fail(e.what());
  }
  if (!a.opt.image.empty() && a.opt.target.empty()) fail("--image needs --target " + std::string(sil::kTargetBoard));
  // The image takes no flags: its controller flies the default tracker.
  if (!a.opt.target.empty() && a.opt.tracker != fw::TrackerKind::kOrbit)
    fail("--tracker " + a.tracker + " needs the host firmware (--bus): the " + std::string(sil::kTargetBoard) +
         " image flies the orbit tracker");
  if (!a.opt.target.empty() && a.opt.controller != fw::ControllerKind::kPolicy)
    fail("--controller " + a.controller + " needs the host firmware (--bus): the " + std::string(sil::kTargetBoard) +
         " image flies the policy");
  if (!a.opt.target.empty() && a.opt.fw_shield)
    fail("--shield on needs the host firmware (--bus): the " + std::string(sil::kTargetBoard) +
         " image flies without it (its step budget has no room for it, docs/TARGET.md)");
  // Under QEMU the deadline only tells a hung image from a slow host: an emulator
  // thread descheduled on a loaded machine must not count as a missed command.
  if (!a.opt.target.empty() && !a.timeout_given) a.opt.timeout_ms = sil::kTargetTimeoutMs;
  if (!a.out.empty()) a.opt.out_dir = a.out;
  a.opt.plots = !a.no_plots;
  a.opt.stop = &tools::stop_signal();
  sil::CampaignResult r;
  try {
    r = sil::run_campaign(a.opt, a.quiet || a.json ? nullptr : &std::cerr);
  } catch (const sil::CampaignInterrupted& e) {
    fail(e.what(), tools::stopped_exit_code(e.sig));
  } catch (const sil::CampaignError& e) {
    fail(e.what(), 1);
  }
  if (a.json) {
    std::printf("%s\n", r.to_json().dump().c_str());
    return;
  }
  const auto [lo, hi] = sil::wilson_interval(r.summary.successes, r.summary.episodes);
  std::printf(
      "%s  %s  %s  %llu episodes: success %.1f %% [%.1f, %.1f], collision %.1f %%, timeout %.1f %%, "
      "mean steps %.2f, missed deadlines %llu, %.0f ticks/s, slowest step %u us\n",
      r.summary.scenario.c_str(), r.dynamics.c_str(), r.bus.c_str(),
      static_cast<unsigned long long>(r.summary.episodes), 100 * r.summary.success_rate(), 100 * lo, 100 * hi,
      100.0 * static_cast<double>(r.summary.collisions) / static_cast<double>(r.summary.episodes),
      100.0 * static_cast<double>(r.summary.timeouts) / static_cast<double>(r.summary.episodes),
      static_cast<double>(r.summary.ticks) / static_cast<double>(r.summary.episodes),
      static_cast<unsigned long long>(r.missed_deadlines),
      r.summary.wall_seconds > 0 ? static_cast<double>(r.summary.ticks) / r.summary.wall_seconds : 0.0,
      r.max_inference_us);
  if (!r.faults.is_null()) {
    for (const char* d : {"sil_to_fw", "fw_to_sil"}) {
      const auto& c = r.faults.at(d);
      std::printf(
          "faults %s %s: %llu frames, %llu dropped, %llu corrupted, %llu duplicated, %llu reordered, %llu delayed\n",
          r.faults.at("spec").get<std::string>().c_str(), d, c.at("frames").get<unsigned long long>(),
          c.at("dropped").get<unsigned long long>(), c.at("corrupted").get<unsigned long long>(),
          c.at("duplicated").get<unsigned long long>(), c.at("reordered").get<unsigned long long>(),
          c.at("delayed").get<unsigned long long>());
    }
  }
}

}  // namespace

void add_sil_commands(CLI::App& app) {
  auto a = std::make_shared<SilArgs>();
  CLI::App* s = app.add_subcommand("sil", "Fly the firmware against the simulated world over a CAN bus (lockstep)");
  s->add_option("--blob", a->opt.blob, "Weight blob flashed into the firmware")->required();
  s->add_option("--scenario", a->opt.scenario, "env1..env8 or a scenario file")->required();
  s->add_option("--episodes", a->opt.episodes, "Episodes to fly")
      ->transform(tools::integer_in<std::uint32_t>(1, kMaxEpisodes));
  s->add_option("--seed", a->opt.seed, "Seed of the episode starts (the same as `arcpilot eval`'s)")
      ->transform(tools::integer_in<std::uint64_t>());
  s->add_option("--dynamics", a->dynamics, "kinematic (paper eq. 14) or ode (Open Dynamics Engine)");
  s->add_option("--mode", a->mode, "capture (capture ends an episode) or tracking (500 ticks)");
  s->add_option("--tracker", a->tracker, "who flies after capture: orbit (rule-based standoff) or policy")
      ->capture_default_str();
  s->add_option("--controller", a->controller,
                "who flies to the target: policy (the blob's network) or rule (the firmware's rule controller)")
      ->capture_default_str();
  s->add_option("--shield", a->shield,
                "on: the firmware's shield; off; map: the reference monitor with the true map between firmware and "
                "airframe, the firmware's own shield off (docs/SHIELD.md); with --target: off, as the image flies")
      ->each([a](const std::string&) { a->shield_given = true; })
      ->capture_default_str();
  s->add_option("--pilot", a->pilot,
                "firmware (its commands fly), or a hostile pilot: turn, flip, nan, random, replay; with --shield on "
                "(--bus loopback) in the policy's place inside the firmware, else in place of the firmware's commands")
      ->capture_default_str();
  s->add_option("--bus", a->opt.bus, "loopback | unix:PATH | socketcan:IFACE | slcan:PATH");
  s->add_option("--target", a->opt.target,
                "Fly the board image instead of arcpilot-fw: mps2-an386 (qemu-system-arm, SLCAN on UART0)");
  s->add_option("--image", a->opt.image, "Board image for --target (default: the one this build cross-built)");
  s->add_flag("--icount", a->opt.icount,
              "With --target: qemu -icount shift=0, so max_inference_us x 1000 = instructions per step");
  s->add_flag("--external-fw", a->opt.external_fw, "A firmware is already on the bus: do not start arcpilot-fw");
  s->add_option("--fw", a->opt.fw_binary, "arcpilot-fw binary (default: next to arcpilot)");
  s->add_option("--timeout-ms", a->opt.timeout_ms, "Per-tick deadline for the command (500; 5000 with --target)")
      ->each([a](const std::string&) { a->timeout_given = true; })
      ->transform(tools::integer_in<std::uint32_t>(1, kMaxTimeoutMs));
  s->add_option("--faults", a->faults,
                "Bus faults, both directions, seeded by --seed: drop=P,corrupt=P,delay=TICKS,duplicate=P,reorder=P "
                "(P in 0..1, TICKS in 0..100; default none)");
  s->add_flag("--realtime", a->opt.realtime, "Pace ticks by the wall clock (a real board on a real bus)");
  s->add_option("--out", a->out, "Write episodes.jsonl, summary.json, trajectories.csv, bus.log, plots here");
  s->add_option("--trajectory-episodes", a->opt.trajectory_episodes, "Episodes with trajectory rows in --out")
      ->transform(tools::integer_in<std::uint32_t>(0, kMaxEpisodes));
  s->add_flag("--no-plots", a->no_plots, "Write no PNG plots into --out (hosts without matplotlib)");
  s->add_flag("--json", a->json, "Print one JSON object with the summary");
  s->add_flag("--quiet", a->quiet, "No progress line");
  s->callback([a] { run(*a); });
}

}  // namespace arcpilot::cli
