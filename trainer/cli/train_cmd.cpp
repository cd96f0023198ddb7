#include "arcpilot/cli/train_cmd.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/sil/episode.hpp"
#include "arcpilot/sil/plot.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/cli_int.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/stop.hpp"
#include "arcpilot/trainer/evaluate.hpp"
#include "arcpilot/trainer/export.hpp"
#include "arcpilot/trainer/hparams.hpp"
#include "arcpilot/trainer/trainer.hpp"
#include "arcpilot/world/scenario.hpp"

namespace arcpilot::cli {

namespace fs = std::filesystem;
namespace tr = arcpilot::trainer;
namespace tools = arcpilot::tools;

namespace {

[[noreturn]] void fail(const char* sub, const std::string& what, int code = 2) {
  std::fprintf(stderr, "arcpilot %s: %s\n", sub, what.c_str());
  throw CLI::RuntimeError(code);
}

// Runs `step`; its tools::Error becomes a one-line failure with `code`.
template <typename F>
auto checked(const char* sub, int code, F&& step) {
  try {
    return step();
  } catch (const tools::Error& e) {
    fail(sub, e.what(), code);
  }
}

// Bounds of the integer flags.
constexpr int kMaxTrainEpisodes = 1'000'000;
constexpr int kMaxUavs = 64;
constexpr int kMaxThreads = 64;
constexpr std::uint32_t kMaxEvalEpisodes = 1'000'000;  // every episode's result is kept in memory

std::string fmt_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  const auto t = static_cast<long>(s + 0.5);
  char b[32];
  std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

// Output names that are folders would only fail at the end of a run.
void check_output_names(const char* sub, const fs::path& dir, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    std::error_code ec;
    if (fs::is_directory(dir / n, ec)) fail(sub, (dir / n).string() + ": is a directory, not a file to write");
  }
}

struct TrainArgs {
  std::string algo = "arc";
  std::string preset = "paper";
  int episodes = -1;
  std::uint64_t seed = 1;
  std::string out;
  std::string mode;  // empty: the preset's
  std::optional<double> stay_reward;
  std::optional<int> track_from;
  bool stay_tangent = false;
  std::optional<int> near_starts;
  std::optional<int> track_every;
  std::optional<double> crash_reward;
  std::optional<double> action_weight;
  int uavs = -1;
  int threads = 1;
  int checkpoint_every = -1;
  bool json = false;
  bool quiet = false;
};

// The quantiser's calibration file format: one window per line, 60 numbers.
std::string calibration_text(const std::vector<arcpilot::fw::ObsWindow>& w) {
  std::ostringstream s;
  s.precision(9);
  s << "# calibration windows recorded during training: oldest observation first\n";
  for (const auto& win : w) {
    const char* sep = "";
    for (const auto& o : win)
      for (const float v : o) {
        s << sep << v;
        sep = " ";
      }
    s << '\n';
  }
  return s.str();
}

void run_train(const TrainArgs& a) {
  arcpilot::arch::Algorithm algo{};
  if (!arcpilot::arch::parse_algorithm(a.algo, algo)) fail("train", "unknown --algo '" + a.algo + "' (arc, ddpg)");
  auto hp = tr::make_preset(a.preset, algo);
  if (!hp) fail("train", "unknown --preset '" + a.preset + "' (paper, track)");
  // The integer flags' ranges are checked by their validators (-1: the preset's).
  if (a.episodes != -1) hp->episodes = a.episodes;
  if (a.uavs != -1) hp->uavs = a.uavs;
  if (a.checkpoint_every != -1) hp->checkpoint_every = a.checkpoint_every;
  // The tag says "/track" only for tracking under a capture preset.
  const bool preset_tracks = hp->mode == arcpilot::sil::EvalMode::kTracking;
  if (!a.mode.empty() && !arcpilot::sil::parse_mode(a.mode, hp->mode))
    fail("train", "unknown --mode '" + a.mode + "' (capture, tracking)");
  const bool tracking = hp->mode == arcpilot::sil::EvalMode::kTracking;
  // Each tracking option, when given, is refused outside tracking mode.
  const auto set = [&](const char* flag, const auto& given, auto& field) {
    if (!given) return;
    if (!tracking) fail("train", std::string(flag) + " needs --mode tracking");
    field = *given;
  };
  set("--stay-reward", a.stay_reward, hp->stay_reward);
  set("--stay-tangent", a.stay_tangent ? std::optional<bool>(true) : std::nullopt, hp->stay_tangent);
  set("--track-from", a.track_from, hp->track_from);
  set("--track-every", a.track_every, hp->track_every);
  set("--crash-reward", a.crash_reward, hp->crash_reward);
  set("--action-weight", a.action_weight, hp->action_weight);
  set("--near-starts", a.near_starts, hp->near_starts);
  if (hp->track_from >= hp->episodes)
    fail("train", "--track-from " + std::to_string(hp->track_from) + " leaves no tracking episode of " +
                      std::to_string(hp->episodes));
  if (hp->near_starts > hp->uavs)
    fail("train", "--near-starts " + std::to_string(hp->near_starts) + " is more than the " + std::to_string(hp->uavs) +
                      " UAVs of an episode");

  // The folder and the log, before any training (docs/SIL.md, "Outputs and failures").
  std::optional<tools::OutputDir> out_holder;
  checked("train", 2, [&] { out_holder.emplace(a.out); });
  tools::OutputDir& out_dir = *out_holder;
  const fs::path out = out_dir.path();
  check_output_names("train", out,
                     {"training.csv", "checkpoint-f32.bin", "policy-f32.bin", "policy-fixed.bin",
                      "calibration-windows.txt", "curves.png"});
  tools::StagedFile csv_file(out / "training.csv");
  std::ofstream csv(csv_file.temp_path(), std::ios::trunc);
  if (!csv) fail("train", "cannot write " + csv_file.path().string());
  csv << "episode,family,ticks,steps,reward,average_reward,captures,collisions,timeouts,near_ticks,updates,wall_"
         "seconds";
  for (int k = 0; k < hp->uavs; ++k) csv << ",steps_" << k << ",reward_" << k << ",outcome_" << k;
  csv << '\n' << std::flush;
  // A run that stops midway keeps its log and its last checkpoint.
  const auto keep_log = [&] {
    csv.close();
    csv_file.commit();
    out_dir.keep();
  };

  tr::Trainer trainer(*hp, a.seed);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t captures = 0, flights = 0, near_ticks = 0;
  // The tag holds at most 32 bytes.
  const tr::Provenance prov_base{
      a.seed, 0,
      std::string("arcpilot-train ") + a.algo + " " + a.preset + (tracking && !preset_tracks ? "/track" : "")};
  bool interrupted = false;
  try {
    for (int ep = 0; ep < hp->episodes; ++ep) {
      const tr::EpisodeLog log = trainer.run_episode(&tools::stop_requested());
      if (log.interrupted) {
        interrupted = true;
        break;
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      captures += log.captured();
      near_ticks += log.near_ticks();
      flights += log.uavs.size();
      csv << log.episode << ',' << log.family << ',' << log.ticks << ',' << log.steps() << ',' << log.reward() << ','
          << log.average_reward() << ',' << log.captured() << ',' << log.count(arcpilot::world::Outcome::kCollision)
          << ',' << log.count(arcpilot::world::Outcome::kTimeout) << ',' << log.near_ticks() << ',' << log.updates
          << ',' << wall;
      for (const auto& u : log.uavs)
        csv << ',' << u.steps << ',' << u.reward << ',' << arcpilot::world::outcome_name(u.outcome);
      csv << '\n' << std::flush;
      if (!a.quiet) {
        const double ups = wall > 0 ? static_cast<double>(trainer.updates()) / wall : 0;
        const double eta = wall / (ep + 1) * (hp->episodes - ep - 1);
        std::fprintf(stderr, "\rep %d/%d  steps %u  reward %.1f  avg %.3f  success %.1f%%  upd/s %.0f  ETA %s   ",
                     ep + 1, hp->episodes, log.steps(), log.reward(), log.average_reward(),
                     100.0 * static_cast<double>(captures) / static_cast<double>(flights), ups,
                     fmt_duration(eta).c_str());
        std::fflush(stderr);
      }
      if ((ep + 1) % hp->checkpoint_every == 0) {
        tr::Provenance p = prov_base;
        p.episodes = trainer.episodes_done();
        tr::write_file_atomic(out / "checkpoint-f32.bin", tr::export_f32_blob(trainer.agent(), p));
      }
    }
  } catch (const std::exception& e) {
    if (!a.quiet) std::fprintf(stderr, "\n");
    keep_log();
    fail("train",
         std::string(e.what()) + "; run incomplete after " + std::to_string(trainer.episodes_done()) +
             " episodes: training.csv and the last checkpoint are kept",
         1);
  }
  if (!a.quiet) std::fprintf(stderr, "\n");
  if (interrupted) {
    keep_log();
    const int sig = tools::stop_signal().load();
    fail("train",
         "interrupted by " + tools::signal_name(sig) + " after " + std::to_string(trainer.episodes_done()) +
             " episodes; training.csv and the last checkpoint are kept",
         tools::stopped_exit_code(sig));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  tr::Provenance p = prov_base;
  p.episodes = trainer.episodes_done();
  // The results, made whole in memory, then written.
  const std::vector<std::uint8_t> f32 = tr::export_f32_blob(trainer.agent(), p);
  const auto fixed = arcpilot::tools::quantize_blob(f32, trainer.calibration_windows());
  if (fixed.error != arcpilot::fw::BlobError::kOk) {
    keep_log();
    tr::write_file_atomic(out / "checkpoint-f32.bin", f32);
    fail("train",
         std::string("quantising the policy failed: ") + arcpilot::fw::blob_error_message(fixed.error) +
             "; the trained f32 policy is kept as checkpoint-f32.bin",
         1);
  }
  checked("train", 1, [&] {
    tr::write_file_atomic(out / "policy-f32.bin", f32);
    tr::write_file_atomic(out / "calibration-windows.txt", calibration_text(trainer.calibration_windows()));
    tr::write_file_atomic(out / "policy-fixed.bin", fixed.blob);
    keep_log();
  });
  tools::StagedFile curves(out / "curves.png");
  bool plotted = false;
  try {
    arcpilot::sil::run_python_script(fs::path(ARCPILOT_TRAINER_PLOT_DIR) / "curves.py",
                                     {csv_file.path().string(), curves.temp_path().string(), a.algo});
    plotted = true;
  } catch (const tools::Error& e) {
    // A missing plot only warns: the trained policy is the result.
    std::fprintf(stderr, "arcpilot train: warning: curves.png not written: %s\n", e.what());
  }
  if (plotted) checked("train", 1, [&] { curves.commit(); });
  if (a.json) {
    nlohmann::json j;
    j["algo"] = a.algo;
    j["preset"] = a.preset;
    j["mode"] = arcpilot::sil::mode_name(hp->mode);
    if (tracking) {
      j["stay_reward"] = hp->stay_reward;
      j["track_from"] = hp->track_from;
      j["stay_tangent"] = hp->stay_tangent;
      j["near_starts"] = hp->near_starts;
      j["track_every"] = hp->track_every;
      j["crash_reward"] = hp->crash_reward;
      j["action_weight"] = hp->action_weight;
    }
    j["seed"] = a.seed;
    j["uavs"] = hp->uavs;
    j["episodes"] = trainer.episodes_done();
    j["env_steps"] = trainer.env_steps();
    j["updates"] = trainer.updates();
    j["update_seconds"] = trainer.update_seconds();
    j["updates_per_second"] =
        trainer.update_seconds() > 0 ? static_cast<double>(trainer.updates()) / trainer.update_seconds() : 0.0;
    j["wall_seconds"] = wall;
    j["capture_rate"] = flights > 0 ? static_cast<double>(captures) / static_cast<double>(flights) : 0.0;
    // Share of all training steps that ended within d_min2.
    j["near_tick_share"] =
        trainer.env_steps() > 0 ? static_cast<double>(near_ticks) / static_cast<double>(trainer.env_steps()) : 0.0;
    j["out"] = out.string();
    std::printf("%s\n", j.dump().c_str());
  }
}

struct EvalArgs {
  std::string blob;
  std::string scenario;
  std::uint32_t episodes = 1000;
  std::uint64_t seed = 0;
  std::string mode = "capture";
  std::string tracker = "orbit";
  std::string controller = "policy";
  std::string algo;
  std::string trajectories;
  std::uint32_t trajectory_episodes = 10;
  std::string episodes_out;
  std::string shield = "on";
  std::string pilot = "policy";
  std::uint32_t straight_max = arcpilot::sil::MapShieldOptions{}.straight_max;
  std::uint32_t turn_max = arcpilot::sil::MapShieldOptions{}.turn_max;
  double fan_shrink = 0;
  std::string recovery = "nearest";
  double margin = arcpilot::sil::MapShieldOptions{}.margin_m;
  bool json = false;
};

void run_eval(const EvalArgs& a) {
  tr::EvalOptions opt;
  if (!arcpilot::sil::parse_mode(a.mode, opt.mode)) fail("eval", "unknown --mode '" + a.mode + "' (capture, tracking)");
  if (!arcpilot::fw::parse_tracker(a.tracker, opt.tracker))
    fail("eval", "unknown --tracker '" + a.tracker + "' (policy, orbit)");
  if (!arcpilot::fw::parse_controller(a.controller, opt.controller))
    fail("eval", "unknown --controller '" + a.controller + "' (policy, rule)");
  if (a.shield == "on") {
    opt.fw_shield = true;
  } else if (a.shield == "map" || a.shield == "rays" || a.shield == "seen") {
    opt.map_shield = arcpilot::sil::MapShieldOptions{};
    if (a.shield == "rays") opt.map_shield->map = arcpilot::sil::ShieldMapKind::kRays;
    if (a.shield == "seen") opt.map_shield->map = arcpilot::sil::ShieldMapKind::kSeen;
    opt.map_shield->fan_shrink = a.fan_shrink;
    opt.map_shield->nearest = a.recovery == "nearest";
    if (a.recovery != "nearest" && a.recovery != "plan")
      fail("eval", "unknown --shield-recovery '" + a.recovery + "' (nearest, plan)");
    opt.map_shield->straight_max = a.straight_max;
    opt.map_shield->turn_max = a.turn_max;
    opt.map_shield->margin_m = a.margin;
  } else if (a.shield != "off") {
    fail("eval", "unknown --shield '" + a.shield + "' (off, on, map, rays, seen)");
  }
  if (a.pilot != "policy") {
    arcpilot::sil::HostileKind k{};
    if (!arcpilot::sil::parse_hostile(a.pilot, k))
      fail("eval", "unknown --pilot '" + a.pilot + "' (policy, turn, flip, nan, random, replay)");
    opt.hostile = k;
  }
  // Inputs first: nothing is created unless they are all good.
  const arcpilot::world::Layout layout =
      checked("eval", 2, [&] { return arcpilot::world::resolve_scenario(a.scenario); });
  const std::vector<std::uint8_t> blob = checked("eval", 2, [&] { return tools::read_blob_file(a.blob); });
  arcpilot::fw::BlobInfo info;
  const auto e = arcpilot::fw::parse_blob(arcpilot::tools::AlignedBlob(blob).bytes(), info);
  if (e != arcpilot::fw::BlobError::kOk) fail("eval", a.blob + ": " + arcpilot::fw::blob_error_message(e));
  const char* blob_algo = arcpilot::arch::algorithm_name(info.algorithm);
  if (!a.algo.empty() && a.algo != blob_algo)
    fail("eval", a.blob + " holds a " + blob_algo + " policy, --algo says " + a.algo);

  // Outputs: folders checked now, files written under temporary names and
  // renamed into place only once the whole evaluation is done.
  std::optional<tools::OutputDir> tdir;
  tools::StagedFile traj_file, lay_file, eps_file;
  std::ofstream traj;
  if (!a.trajectories.empty()) {
    checked("eval", 2, [&] { tdir.emplace(a.trajectories); });
    check_output_names("eval", tdir->path(), {"trajectories.csv", "scenario.toml"});
    traj_file = tools::StagedFile(*tdir / "trajectories.csv");
    lay_file = tools::StagedFile(*tdir / "scenario.toml");
    traj.open(traj_file.temp_path(), std::ios::trunc);
    if (!traj) fail("eval", "cannot write " + traj_file.path().string());
    traj << arcpilot::sil::trajectory_header() << '\n';
    opt.trajectories = &traj;
    opt.trajectory_episodes = a.trajectory_episodes;
  }
  if (!a.episodes_out.empty()) {
    checked("eval", 2, [&] { tools::check_output_file(a.episodes_out); });
    eps_file = tools::StagedFile(a.episodes_out);
  }
  opt.episodes = a.episodes;
  opt.seed = a.seed;
  opt.stop = &tools::stop_signal();
  tr::EvalResult r;
  try {
    r = tr::evaluate(blob, layout, opt);
  } catch (const std::exception& ex) {
    fail("eval", std::string(ex.what()) + "; nothing written", 1);
  }
  if (r.stopped_by != 0) {
    fail("eval",
         "interrupted by " + tools::signal_name(r.stopped_by) + " after " + std::to_string(r.episodes.size()) + " of " +
             std::to_string(a.episodes) + " episodes; nothing written",
         tools::stopped_exit_code(r.stopped_by));
  }
  if (!eps_file.empty()) {
    std::ofstream per_episode(eps_file.temp_path(), std::ios::trunc);
    for (const auto& ep : r.episodes) per_episode << arcpilot::sil::episode_json(ep).dump() << '\n';
    per_episode.close();
    if (!per_episode) fail("eval", "cannot write " + a.episodes_out, 1);
  }
  if (tdir) {
    traj.close();
    if (!traj) fail("eval", "cannot write " + traj_file.path().string(), 1);
    std::ofstream lay(lay_file.temp_path(), std::ios::trunc);
    lay << arcpilot::world::scenario_to_toml(layout);
    lay.close();
    if (!lay) fail("eval", "cannot write " + lay_file.path().string(), 1);
  }
  checked("eval", 1, [&] {
    eps_file.commit();
    traj_file.commit();
    lay_file.commit();
  });
  if (tdir) {
    tdir->keep();
    try {
      arcpilot::sil::plot_run_into(lay_file.path(), traj_file.path(), tdir->path());
    } catch (const tools::Error& ex) {
      // The evaluation is complete and written; a missing plot only warns.
      std::fprintf(stderr, "arcpilot eval: warning: trajectory plots not written: %s\n", ex.what());
    }
  }
  const arcpilot::sil::Summary& s = r.summary;
  nlohmann::json j = s.to_json();
  j["blob"] = a.blob;
  j["algo"] = blob_algo;
  j["seed"] = a.seed;
  if (opt.hostile) j["pilot"] = arcpilot::sil::hostile_name(*opt.hostile);
  if (opt.map_shield) {
    j["shield_straight"] = opt.map_shield->straight_max;
    j["shield_turn"] = opt.map_shield->turn_max;
    j["shield_recovery"] = opt.map_shield->nearest ? "nearest" : "plan";
    j["shield_margin"] = opt.map_shield->margin_m;
  }
  if (a.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    const auto ci = arcpilot::sil::wilson_interval(s.successes, s.episodes);
    const double n = static_cast<double>(s.episodes);
    std::printf(
        "%s: %llu episodes, success %.1f %% [%.1f, %.1f], collision %.1f %%, timeout %.1f %%, mean steps %.1f\n",
        s.scenario.c_str(), static_cast<unsigned long long>(s.episodes), 100 * s.success_rate(), 100 * ci.first,
        100 * ci.second, 100 * static_cast<double>(s.collisions) / n, 100 * static_cast<double>(s.timeouts) / n,
        static_cast<double>(s.ticks) / n);
    if (!s.shield.empty()) {
      std::printf("shield %s: %llu overridden ticks (%.2f %% of ticks), %llu unprotected starts\n", s.shield.c_str(),
                  static_cast<unsigned long long>(s.interventions),
                  s.ticks ? 100 * static_cast<double>(s.interventions) / static_cast<double>(s.ticks) : 0.0,
                  static_cast<unsigned long long>(s.unprotected_starts));
    }
  }
}

}  // namespace

void add_train_commands(CLI::App& app) {
  auto ta = std::make_shared<TrainArgs>();
  CLI::App* t = app.add_subcommand("train", "train an ARC or DDPG policy (SPEC §3)");
  t->add_option("--algo", ta->algo, "arc or ddpg")->capture_default_str();
  t->add_option("--episodes", ta->episodes, "episodes (default: the preset's, 300)")
      ->transform(tools::integer_in(1, kMaxTrainEpisodes));
  t->add_option("--seed", ta->seed, "training seed")
      ->capture_default_str()
      ->transform(tools::integer_in<std::uint64_t>());
  t->add_option("--out", ta->out, "output folder")->required();
  t->add_option("--uavs", ta->uavs, "UAVs per episode (default: the preset's; ARC 4, DDPG 1)")
      ->transform(tools::integer_in(1, kMaxUavs));
  t->add_option("--preset", ta->preset, "hyper-parameter preset: paper (SPEC §3) or track (learned tracking)")
      ->capture_default_str();
  t->add_option("--mode", ta->mode,
                "capture (a capture ends a UAV's flight) or tracking (it flies on, SPEC §3); default: the preset's");
  t->add_option("--stay-reward", ta->stay_reward,
                "tracking: reward of a tick ending within d_min2, in place of the capture term (default: k = 100)")
      ->check(CLI::Range(-1e6, 1e6));
  t->add_option("--track-from", ta->track_from,
                "tracking: episodes before this one still end a flight at its capture (a curriculum; default 0)")
      ->transform(tools::integer_in(0, kMaxTrainEpisodes));
  t->add_flag("--stay-tangent", ta->stay_tangent,
              "tracking: the stay reward times sin^2(chi - psi) (circling earns it, crossing the target little)");
  t->add_option("--track-every", ta->track_every,
                "tracking: one episode in this many tracks, the others end at capture (default 1: all)")
      ->transform(tools::integer_in(1, kMaxTrainEpisodes));
  t->add_option("--crash-reward", ta->crash_reward, "tracking: reward of a collision, in place of -k (default -100)")
      ->check(CLI::Range(-1e6, 1e6));
  t->add_option("--action-weight", ta->action_weight,
                "tracking: weight of |a_n - a_n_prev| in the reward, in place of alpha (default -0.01)")
      ->check(CLI::Range(-1e3, 0.0));
  t->add_option("--near-starts", ta->near_starts,
                "tracking: UAVs of each tracking episode that start within d_min2 of the target (default 0)")
      ->transform(tools::integer_in(0, kMaxUavs));
  t->add_option("--threads", ta->threads, "worker threads (the result depends on it)")
      ->capture_default_str()
      ->transform(tools::integer_in(1, kMaxThreads));
  t->add_option("--checkpoint-every", ta->checkpoint_every, "episodes between checkpoint blobs (default 10)")
      ->transform(tools::integer_in(1, kMaxTrainEpisodes));
  t->add_flag("--json", ta->json, "print a final JSON object on stdout");
  t->add_flag("--quiet", ta->quiet, "no progress line");
  t->callback([ta] { run_train(*ta); });

  auto ea = std::make_shared<EvalArgs>();
  CLI::App* e = app.add_subcommand("eval", "evaluate a policy blob in process (SPEC §3)");
  e->add_option("--blob", ea->blob, "weight blob")->required();
  e->add_option("--scenario", ea->scenario, "shipped scenario name or file")->required();
  e->add_option("--episodes", ea->episodes, "episodes")
      ->capture_default_str()
      ->transform(tools::integer_in<std::uint32_t>(1, kMaxEvalEpisodes));
  e->add_option("--seed", ea->seed, "evaluation seed")
      ->capture_default_str()
      ->transform(tools::integer_in<std::uint64_t>());
  e->add_option("--mode", ea->mode, "capture or tracking")->capture_default_str();
  e->add_option("--tracker", ea->tracker, "who flies after capture: orbit (rule-based standoff) or policy")
      ->capture_default_str();
  e->add_option("--controller", ea->controller,
                "who flies to the target: policy (the blob's network) or rule (the firmware's rule controller)")
      ->capture_default_str();
  e->add_option("--algo", ea->algo, "expected algorithm of the blob (arc, ddpg)");
  e->add_option("--trajectories", ea->trajectories, "folder for trajectory CSV and plots");
  e->add_option("--trajectory-episodes", ea->trajectory_episodes, "episodes logged to the CSV")
      ->capture_default_str()
      ->transform(tools::integer_in<std::uint32_t>(0, kMaxEvalEpisodes));
  e->add_option("--episodes-out", ea->episodes_out, "write one JSON line per episode (outcome, steps) to this file");
  e->add_option("--shield", ea->shield,
                "on: the firmware's shield; off; map: the reference monitor with the true map; rays: on the surfaces "
                "the rays hit; seen: on the ground they swept (map, rays, seen: host only, the firmware's shield off; "
                "docs/SHIELD.md)")
      ->capture_default_str();
  e->add_option("--pilot", ea->pilot, "policy (the blob), or a hostile pilot: turn, flip, nan, random, replay")
      ->capture_default_str();
  e->add_option("--shield-straight", ea->straight_max, "map shield: longest straight run before an escape turn, ticks")
      ->capture_default_str()
      ->transform(tools::integer_in<std::uint32_t>(0, 200));
  e->add_option("--shield-turn", ea->turn_max, "map shield: longest full turn an escape plan may start with, ticks")
      ->capture_default_str()
      ->transform(tools::integer_in<std::uint32_t>(0, 80));
  e->add_option("--shield-fan", ea->fan_shrink,
                "seen shield: share of the shorter neighbouring ray taken as a free fan")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  e->add_option("--shield-recovery", ea->recovery,
                "map shield: nearest (the action nearest the pilot's that keeps a plan) or plan (the committed plan)")
      ->capture_default_str();
  e->add_option("--shield-margin", ea->margin, "map shield: clearance kept over d_min1 on every chord, m")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 20.0));
  e->add_flag("--json", ea->json, "print a JSON object");
  e->callback([ea] { run_eval(*ea); });
}

}  // namespace arcpilot::cli
