// Writes the shipped env1..env8 scenario files from the procedural generator with
// fixed seeds. Run once; the files are the data and the tests check them.
//   arcpilot-make-envs OUT_DIR
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/scenario.hpp"

namespace w = arcpilot::world;

namespace {

struct EnvDef {
  const char* name;
  w::Family family;
  bool moving;
  std::uint64_t seed;
  const char* description;
};

constexpr EnvDef kEnvs[] = {
    {"env1", w::Family::kNone, false, 101, "stationary target, no obstacles"},
    {"env2", w::Family::kSimple, false, 204, "stationary target, obstacles between the start region and the target"},
    {"env3", w::Family::kComplex, false, 302, "stationary target, complex mixed obstacles"},
    {"env4", w::Family::kNone, true, 404, "target moving at 0.8 m/s, no obstacles"},
    {"env5", w::Family::kSimple, true, 508,
     "target moving at 0.8 m/s, obstacles between the start region and the target"},
    {"env6", w::Family::kComplex, true, 606, "target moving at 0.8 m/s, complex mixed obstacles"},
    {"env7", w::Family::kSparse, false, 709, "stationary target at the centre, sparse obstacles (about 8 % coverage)"},
    {"env8", w::Family::kDense, false, 812,
     "stationary target at the centre, dense obstacles (about 22 % coverage), narrow passages"},
};

}  // namespace

int main(int argc, char** argv) {
  const std::string arg = argc == 2 ? argv[1] : "";
  if (arg == "-h" || arg == "--help") {
    std::printf("usage: %s OUT_DIR\nWrites env1.toml .. env8.toml into OUT_DIR (an existing folder).\n", argv[0]);
    return 0;
  }
  if (argc != 2 || arg.empty() || arg[0] == '-') {
    std::fprintf(stderr, "usage: %s OUT_DIR%s\n", argv[0],
                 argc == 2 ? (" (unknown option '" + arg + "')").c_str() : "");
    return 2;
  }
  const std::filesystem::path out = arg;
  if (!std::filesystem::is_directory(out)) {
    std::fprintf(stderr, "%s: %s is not a folder\n", argv[0], arg.c_str());
    return 2;
  }
  for (const EnvDef& e : kEnvs) {
    w::Rng rng(e.seed);
    w::Layout l = w::generate_layout(e.family, e.moving, rng);
    l.name = e.name;
    l.description = e.description;
    l.seed = e.seed;
    if (e.moving) {
      // Shipped moving targets keep one heading, so runs are comparable (paper Fig. 8).
      l.target.random_heading = false;
      l.target.heading = std::round(rng.uniform(-3.14, 3.14) * 100) / 100;
    }
    const std::filesystem::path file = out / (std::string(e.name) + ".toml");
    std::ofstream f(file);
    f << w::scenario_to_toml(l);
    if (!f) {
      std::fprintf(stderr, "cannot write %s\n", file.string().c_str());
      return 1;
    }
    std::printf("%s: %zu obstacles, coverage %.4f, target (%.2f, %.2f)\n", e.name, l.obstacle_count(), w::coverage(l),
                l.target.start.x, l.target.start.y);
  }
  return 0;
}
