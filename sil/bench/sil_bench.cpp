// SIL throughput (SPEC §6): ticks per second of whole lockstep episodes, the
// firmware in process on the loopback bus or as arcpilot-fw on a Unix-socket bus.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>

#include "arcpilot/sil/campaign.hpp"
#include "arcpilot/tools/blob_tools.hpp"

namespace {

namespace fs = std::filesystem;
using arcpilot::sil::CampaignOptions;
using arcpilot::sil::DynamicsKind;

fs::path blob_file() {
  static const fs::path p = [] {
    const fs::path f = fs::temp_directory_path() / ("arcpilot-sil-bench-" + std::to_string(getpid()) + ".bin");
    arcpilot::tools::write_file(f.string(), arcpilot::tools::make_random_blob(21, arcpilot::fw::NumberType::kFixed,
                                                                              arcpilot::arch::Algorithm::kArc));
    return f;
  }();
  return p;
}

void run(benchmark::State& state, DynamicsKind dyn, bool unix_bus) {
  CampaignOptions o;
  o.scenario = "env7";
  o.blob = blob_file();
  o.episodes = 20;
  o.dynamics = dyn;
  o.plots = false;
  o.fw_binary = ARCPILOT_FW_BINARY;
  if (unix_bus)
    o.bus =
        "unix:" + (fs::temp_directory_path() / ("arcpilot-sil-bench-" + std::to_string(getpid()) + ".sock")).string();
  std::uint64_t ticks = 0;
  for (auto _ : state) {
    const auto r = arcpilot::sil::run_campaign(o, nullptr);
    ticks += r.summary.ticks;
  }
  state.counters["ticks_per_second"] = benchmark::Counter(static_cast<double>(ticks), benchmark::Counter::kIsRate);
}

void BM_SilKinematicLoopback(benchmark::State& s) { run(s, DynamicsKind::kKinematic, false); }
void BM_SilOdeLoopback(benchmark::State& s) { run(s, DynamicsKind::kOde, false); }
void BM_SilOdeUnixBus(benchmark::State& s) { run(s, DynamicsKind::kOde, true); }

}  // namespace

BENCHMARK(BM_SilKinematicLoopback)->Name("SilTicks/kinematic_loopback")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilOdeLoopback)->Name("SilTicks/ode_loopback")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilOdeUnixBus)->Name("SilTicks/ode_unix_process")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
