// trainer-bench: one ARC/DDPG update at batch 32 on a full replay memory
// (SPEC §6: >= 1,000 updates per second on one core).
#include <benchmark/benchmark.h>

#include "arcpilot/trainer/agent.hpp"
#include "arcpilot/trainer/replay.hpp"

namespace at = arcpilot::trainer;

static void update(benchmark::State& state, arcpilot::arch::Algorithm algo) {
  arcpilot::tools::Rng rng(1);
  const auto hp = *at::make_preset("paper", algo);
  at::Agent<float> ag(algo, hp, rng);
  at::Replay replay(static_cast<std::size_t>(hp.replay));
  arcpilot::fw::ObsWindow w{}, n{};
  for (int k = 0; k < hp.replay; ++k) {
    for (auto& o : w)
      for (auto& v : o) v = static_cast<float>(rng.uniform());
    n = w;
    replay.add(w, static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)), n, k % 50 == 0);
  }
  at::Batch<float> b;
  b.resize(12, ag.steps(), hp.batch);
  at::Workspace<float> ws, tw;
  for (auto _ : state) {
    replay.sample(rng, ag.steps(), b);
    ag.update(b, ws, tw);
    benchmark::DoNotOptimize(ag.params().data());
  }
  state.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(update, arc, arcpilot::arch::Algorithm::kArc)->Name("Update/arc")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(update, ddpg, arcpilot::arch::Algorithm::kDdpg)->Name("Update/ddpg")->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
