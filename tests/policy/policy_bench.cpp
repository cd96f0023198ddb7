// Per-call time of Policy::act (f32 and fixed) and of a plain fixed-size Eigen
// implementation of the same network, same flags. Not a test: run
//   build/<dir>/bin/policy_bench
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "arcpilot/fw/policy.hpp"
#include "arcpilot/tools/blob_tools.hpp"

namespace {

using namespace arcpilot;

const std::vector<fw::ObsWindow>& windows() {
  static const auto w = tools::random_windows(99, 256);
  return w;
}

void run_policy(benchmark::State& state, fw::NumberType type, arch::Algorithm algo) {
  static std::vector<std::uint8_t> blob;
  blob = tools::make_random_blob(1, type, algo);
  fw::Policy p;
  if (p.load(blob) != fw::BlobError::kOk) state.SkipWithError("blob rejected");
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.act(windows()[i++ & 255]));
  }
}

void BM_PolicyAct_F32(benchmark::State& s) { run_policy(s, fw::NumberType::kF32, arch::Algorithm::kArc); }
void BM_PolicyAct_Fixed(benchmark::State& s) { run_policy(s, fw::NumberType::kFixed, arch::Algorithm::kArc); }
void BM_PolicyAct_DdpgF32(benchmark::State& s) { run_policy(s, fw::NumberType::kF32, arch::Algorithm::kDdpg); }
void BM_PolicyAct_DdpgFixed(benchmark::State& s) { run_policy(s, fw::NumberType::kFixed, arch::Algorithm::kDdpg); }

// The same ARC network with Eigen fixed-size maps over the same weights.
struct EigenArc {
  static constexpr int D = arch::kObsDim, U = arch::kLstmUnits, G = 4 * U, H = arch::kHidden;
  template <int R, int C>
  using M = Eigen::Map<const Eigen::Matrix<float, R, C, Eigen::RowMajor>>;
  template <int R>
  using V = Eigen::Map<const Eigen::Matrix<float, R, 1>>;
  explicit EigenArc(const tools::F32Tensors& t)
      : wx(t[0].data()), wh(t[1].data()), b(t[2].data()), w1(t[3].data()), b1(t[4].data()), w2(t[5].data()),
        b2(t[6].data()), w3(t[7].data()), b3(t[8].data()) {}
  float act(const fw::ObsWindow& w) const {
    Eigen::Matrix<float, U, 1> h = Eigen::Matrix<float, U, 1>::Zero(), c = h;
    for (const auto& o : w) {
      const Eigen::Matrix<float, G, 1> z = wx * Eigen::Map<const Eigen::Matrix<float, D, 1>>(o.data()) + wh * h + b;
      const auto sig = [](auto v) { return (0.5f * (0.5f * v.array()).tanh() + 0.5f).matrix(); };
      const Eigen::Matrix<float, U, 1> i = sig(z.template segment<U>(0));
      const Eigen::Matrix<float, U, 1> f = sig(z.template segment<U>(U));
      const Eigen::Matrix<float, U, 1> g = z.template segment<U>(2 * U).array().tanh().matrix();
      const Eigen::Matrix<float, U, 1> og = sig(z.template segment<U>(3 * U));
      c = f.cwiseProduct(c) + i.cwiseProduct(g);
      h = og.cwiseProduct(c.array().tanh().matrix());
    }
    const Eigen::Matrix<float, H, 1> y1 = (w1 * h + b1).cwiseMax(0.0f);
    const Eigen::Matrix<float, H, 1> y2 = (w2 * y1 + b2).cwiseMax(0.0f);
    return std::tanh((w3 * y2 + b3)(0));
  }
  M<G, D> wx;
  M<G, U> wh;
  V<G> b;
  M<H, U> w1;
  V<H> b1;
  M<H, H> w2;
  V<H> b2;
  M<1, H> w3;
  V<1> b3;
};

void BM_EigenArc_F32(benchmark::State& state) {
  static const auto t = tools::random_tensors(arch::Algorithm::kArc, 1);
  const EigenArc net(t);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(net.act(windows()[i++ & 255]));
}

}  // namespace

BENCHMARK(BM_PolicyAct_F32);
BENCHMARK(BM_EigenArc_F32);
BENCHMARK(BM_PolicyAct_Fixed);
BENCHMARK(BM_PolicyAct_DdpgF32);
BENCHMARK(BM_PolicyAct_DdpgFixed);
BENCHMARK_MAIN();
