#include "arcpilot/cli/scenario_cmd.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/stop.hpp"
#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/scenario.hpp"

namespace arcpilot::cli {
namespace {

namespace w = arcpilot::world;
namespace fs = std::filesystem;
using nlohmann::json;

// A failure while a stop signal is pending (the plot script got the terminal's
// SIGINT too) is reported as the stop it is.
[[noreturn]] void die(const std::string& what) {
  const int sig = tools::stop_signal().load();
  std::fprintf(stderr, "arcpilot scenario: %s%s\n", what.c_str(),
               sig != 0 ? (" (stopped by " + tools::signal_name(sig) + ")").c_str() : "");
  throw CLI::RuntimeError(sig != 0 ? tools::stopped_exit_code(sig) : 1);
}

// Every subcommand's failures (tools::Error) end here.
template <typename F>
void guarded(F&& step) {
  try {
    step();
  } catch (const tools::Error& e) {
    die(e.what());
  }
}

json layout_json(const w::Layout& l) {
  json j;
  j["name"] = l.name;
  j["description"] = l.description;
  j["seed"] = l.seed;
  j["arena"] = {{"size", l.size}};
  j["obstacles"] = l.obstacle_count();
  j["coverage"] = w::coverage(l);
  j["circles"] = json::array();
  for (const w::Circle& c : l.circles) j["circles"].push_back({{"center", {c.c.x, c.c.y}}, {"radius", c.r}});
  j["polygons"] = json::array();
  for (const w::Polygon& p : l.polygons) {
    json v = json::array();
    for (w::Vec2 q : p.v) v.push_back({q.x, q.y});
    j["polygons"].push_back({{"vertices", v}});
  }
  j["target"] = {{"x", l.target.start.x}, {"y", l.target.start.y}, {"speed", l.target.speed}};
  if (l.target.random_heading) {
    j["target"]["heading"] = "random";
  } else {
    j["target"]["heading"] = l.target.heading;
  }
  const w::StartRule& r = l.start_rule;
  j["start"] = {{"min_clearance", r.min_clearance},
                {"min_target_distance", r.min_target_distance},
                {"region", {r.region_min.x, r.region_min.y, r.region_max.x, r.region_max.y}}};
  j["capture_radius"] = w::kDMin2;
  j["reachable"] = w::target_reachable(l);
  return j;
}

std::string summary_line(const w::Layout& l) {
  char buf[256];
  const char* motion = l.target.speed > 0 ? "moving" : "stationary";
  std::snprintf(buf, sizeof buf, "%-6s %2zu obstacles  coverage %5.2f %%  %s target at (%.1f, %.1f)", l.name.c_str(),
                l.obstacle_count(), 100 * w::coverage(l), motion, l.target.start.x, l.target.start.y);
  return buf;
}

// Runs the plot script on a JSON description (through a pipe: no temporary
// file); the PNG is written under a temporary name and renamed into place.
// Every failure is one clear line (tools::Error).
void render_png(const w::Layout& l, const fs::path& png) {
  const std::string python = ARCPILOT_PYTHON;
  const std::string script = std::string(ARCPILOT_SOURCE_DIR) + "/sil/plot/plot_layout.py";
  if (access(python.c_str(), X_OK) != 0) throw tools::Error("cannot plot: " + python + " not found (install python3)");
  if (access(script.c_str(), R_OK) != 0) throw tools::Error("cannot plot: plot tool " + script + " not found");
  tools::check_output_file(png);
  json j = layout_json(l);
  const w::StartMask m = w::start_mask(l);
  json rows = json::array();
  for (int r = 0; r < m.rows; ++r) {
    std::string row(static_cast<std::size_t>(m.cols), '0');
    for (int c = 0; c < m.cols; ++c) {
      if (m.allowed[static_cast<std::size_t>(r) * static_cast<std::size_t>(m.cols) + static_cast<std::size_t>(c)]) {
        row[static_cast<std::size_t>(c)] = '1';
      }
    }
    rows.push_back(row);
  }
  j["start_mask"] = {{"cell", m.cell}, {"cols", m.cols}, {"rows", m.rows}, {"data", rows}};
  const std::string text = j.dump();

  tools::StagedFile out(png);
  const std::string tmp_s = out.temp_path().string();
  int pipe_fd[2];
  if (pipe2(pipe_fd, O_CLOEXEC) != 0) throw tools::Error("cannot start " + python);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    throw tools::Error("cannot start " + python);
  }
  if (pid == 0) {
    dup2(pipe_fd[0], STDIN_FILENO);
    const char* args[] = {python.c_str(), script.c_str(), "-", tmp_s.c_str(), nullptr};
    execv(python.c_str(), const_cast<char* const*>(args));
    _exit(127);
  }
  close(pipe_fd[0]);
  // A script that dies early must not take this process with SIGPIPE.
  struct sigaction ignore {
  }, old_pipe{};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &old_pipe);
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = write(pipe_fd[1], text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the script ended early; its exit code says why
    done += static_cast<std::size_t>(n);
  }
  close(pipe_fd[1]);
  sigaction(SIGPIPE, &old_pipe, nullptr);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (tools::stop_signal().load() != 0) throw tools::Error(png.string() + " not written");
  if (code == 3) {
    throw tools::Error("cannot plot: matplotlib is not importable by " + python +
                       " (apt-get install python3-matplotlib)");
  }
  if (code != 0) throw tools::Error("plot tool failed (exit " + std::to_string(code) + ") writing " + png.string());
  out.commit();
}

struct ShowOpts {
  std::string scenario;
  bool json = false;
  std::string png;
};

struct GenerateOpts {
  std::string family;
  std::uint64_t seed = 0;
  bool moving = false;
  std::string out;
};

struct RenderOpts {
  std::vector<std::string> names;
  bool all = false;
  std::string out;
};

void show(const ShowOpts& o) {
  const w::Layout l = w::resolve_scenario(o.scenario);
  if (!o.png.empty()) tools::check_output_file(o.png);
  if (o.json) {
    std::printf("%s\n", layout_json(l).dump().c_str());
  } else {
    const w::StartRule& r = l.start_rule;
    std::printf("%s\n", summary_line(l).c_str());
    if (!l.description.empty()) std::printf("  %s\n", l.description.c_str());
    std::printf("  arena %g m square, %zu circles, %zu polygons, seed %llu\n", l.size, l.circles.size(),
                l.polygons.size(), static_cast<unsigned long long>(l.seed));
    if (l.target.speed > 0) {
      if (l.target.random_heading) {
        std::printf("  target speed %g m/s, heading drawn per episode\n", l.target.speed);
      } else {
        std::printf("  target speed %g m/s, heading %g rad\n", l.target.speed, l.target.heading);
      }
    }
    std::printf("  start: clearance >= %g m, target distance >= %g m, region [%g, %g]-[%g, %g]\n", r.min_clearance,
                r.min_target_distance, r.region_min.x, r.region_min.y, r.region_max.x, r.region_max.y);
    std::printf("  target reachable: %s\n", w::target_reachable(l) ? "yes" : "NO");
  }
  if (!o.png.empty()) {
    render_png(l, o.png);
    if (!o.json) std::printf("wrote %s\n", o.png.c_str());
  }
}

void list() {
  const auto names = w::shipped_scenarios();
  if (names.empty()) die("no scenario files in " + w::scenario_dir().string());
  for (const std::string& n : names) {
    const w::Layout l = w::resolve_scenario(n);
    std::printf("%s  %s\n", summary_line(l).c_str(), l.description.c_str());
  }
}

// A procedural layout as a scenario file: the generator's family at a seed, as
// training draws them (a moving target's heading is drawn per episode).
void generate(const GenerateOpts& o) {
  const std::optional<w::Family> f = w::parse_family(o.family);
  if (!f) die("generate: unknown family '" + o.family + "' (none, simple, complex, sparse, dense)");
  tools::check_output_file(o.out);
  w::Rng rng(o.seed);
  w::Layout l = w::generate_layout(*f, o.moving, rng);
  l.name = std::string(w::family_name(*f)) + (o.moving ? "-moving-" : "-") + std::to_string(o.seed);
  l.description = "procedural " + std::string(w::family_name(*f)) + " layout, seed " + std::to_string(o.seed) +
                  (o.moving ? ", target moving" : "");
  l.seed = o.seed;
  tools::StagedFile file(o.out);
  {
    std::ofstream out(file.temp_path(), std::ios::trunc);
    out << w::scenario_to_toml(l);
    if (!out) die("cannot write " + o.out);
  }
  file.commit();
  std::printf("wrote %s  (%s)\n", o.out.c_str(), summary_line(l).c_str());
}

void render(const RenderOpts& o) {
  std::vector<std::string> names = o.names;
  if (o.all) {
    const auto shipped = w::shipped_scenarios();
    names.insert(names.end(), shipped.begin(), shipped.end());
  }
  if (names.empty()) die("render: name scenarios or pass --all");
  // Every scenario loads before the first PNG is drawn.
  std::vector<w::Layout> layouts;
  for (const std::string& n : names) layouts.push_back(w::resolve_scenario(n));
  tools::OutputDir dir(o.out);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const fs::path png = dir / (fs::path(names[i]).stem().string() + ".png");
    render_png(layouts[i], png);
    dir.keep();
    std::printf("wrote %s  (%s)\n", png.string().c_str(), summary_line(layouts[i]).c_str());
  }
}

}  // namespace

void add_scenario_commands(CLI::App& app) {
  CLI::App* sc = app.add_subcommand("scenario", "Inspect and plot scenario files (env1..env8 or a path)");
  sc->require_subcommand(1);

  auto so = std::make_shared<ShowOpts>();
  CLI::App* s = sc->add_subcommand("show", "Summarise a scenario; --json for one JSON object, --png to plot it");
  s->add_option("scenario", so->scenario, "Shipped name (env1..env8) or a .toml path")->required();
  s->add_flag("--json", so->json, "Print one JSON object (name, obstacles, coverage, target, geometry)");
  s->add_option("--png", so->png, "Render arena, obstacles, target and start region to this PNG");
  s->callback([so] { guarded([&] { show(*so); }); });

  CLI::App* l = sc->add_subcommand("list", "List the shipped scenarios with a one-line summary");
  l->callback([] { guarded(list); });

  auto go = std::make_shared<GenerateOpts>();
  CLI::App* g =
      sc->add_subcommand("generate", "Write a procedural layout (the generator's family at a seed) to a file");
  g->add_option("family", go->family, "none, simple, complex, sparse or dense")->required();
  g->add_option("--seed", go->seed, "layout seed")->required();
  g->add_flag("--moving", go->moving, "a target moving at 0.8 m/s (heading drawn per episode)");
  g->add_option("--out", go->out, "scenario file to write")->required();
  g->callback([go] { guarded([&] { generate(*go); }); });

  auto ro = std::make_shared<RenderOpts>();
  CLI::App* r = sc->add_subcommand("render", "Render scenarios to DIR/<name>.png");
  r->add_option("scenarios", ro->names, "Names or paths");
  r->add_flag("--all", ro->all, "Every shipped scenario");
  r->add_option("--out", ro->out, "Output folder")->required();
  r->callback([ro] { guarded([&] { render(*ro); }); });
}

}  // namespace arcpilot::cli
