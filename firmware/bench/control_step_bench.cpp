// arcpilot-bench: one whole firmware control step, as on the bus:
//   decode (6 frames: nav, target, 3 ranges, SYNC) -> observation -> history
//   -> inference -> limiter -> encode (command, status, health),
// in APPROACH, in APPROACH behind the shield and in TRACK (the orbit tracker flying), plus the controller
// without the bus codec, and the network alone, ours
// against a plain fixed-size Eigen version.
// Per iteration the only SIL-side work is stamping the tick into the six
// pre-encoded frames (10 byte stores) so that the decoder accepts them.
#include <benchmark/benchmark.h>

#include <array>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "arcpilot/fw/bus_decoder.hpp"
#include "arcpilot/fw/can_codec.hpp"
#include "arcpilot/fw/controller.hpp"
#include "arcpilot/hal/linux/platform.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/rng.hpp"
#include "eigen_reference.hpp"

namespace {

using namespace arcpilot;
namespace proto = fw::proto;

constexpr std::uint64_t kBlobSeed = 1;
constexpr std::size_t kSets = 256;                                // distinct sensor sets, cycled
constexpr std::size_t kFramesPerTick = proto::kSensorFrames + 1;  // and SYNC

using TickFrames = std::array<hal::CanFrame, kFramesPerTick>;

// Where the target is: APPROACH (d0 from 25 m out, the policy flies) or TRACK
// (d0 inside d_min2 from the first tick, the orbit tracker flies with its guard
// over a memory that fills with the random ranges' hits). kShielded: APPROACH
// with the shield on, its monitor judging each policy command over that memory
// and the rule controller flying when it refuses.
enum class Phase { kApproach, kTrack, kShielded };

std::vector<TickFrames> make_frames(Phase phase) {
  tools::Rng rng(77);
  std::vector<TickFrames> all(kSets);
  for (auto& f : all) {
    fw::SensorSet set;
    set.speed_mps = 3.0f;
    set.psi_rad = static_cast<float>(rng.uniform(-3.1, 3.1));
    set.chi_rad = static_cast<float>(rng.uniform(-3.1, 3.1));
    set.d0_m = static_cast<float>(phase == Phase::kTrack ? rng.uniform(0, 19.5) : rng.uniform(25, 700));
    for (auto& d : set.ranges_m) d = static_cast<float>(rng.uniform(0.5, 50.0));
    (void)proto::encode_sensor_frames(set, 0,
                                      std::span<hal::CanFrame, proto::kSensorFrames>(f.data(), proto::kSensorFrames));
    (void)proto::encode(proto::SyncMsg{0, 0, 0}, f[5]);
  }
  return all;
}

void stamp(TickFrames& f, std::uint32_t tick) {
  const auto t16 = proto::tick16(tick);
  for (std::size_t i = 0; i < proto::kSensorFrames; ++i) {
    f[i].data[0] = static_cast<std::uint8_t>(t16 & 0xFFu);
    f[i].data[1] = static_cast<std::uint8_t>(t16 >> 8);
  }
  for (std::size_t i = 0; i < 4; ++i) f[5].data[i] = static_cast<std::uint8_t>((tick >> (8 * i)) & 0xFFu);
}

struct Rig {
  tools::AlignedBlob blob;  // where the firmware process keeps it: a cache line
  hal::host::MonotonicClock clock;
  std::unique_ptr<fw::Controller> controller = std::make_unique<fw::Controller>(&clock);
  fw::BusDecoder decoder;
  std::vector<TickFrames> frames;
  std::array<hal::CanFrame, 3> tx{};
  std::uint32_t tick = 0;

  explicit Rig(fw::NumberType type, Phase phase = Phase::kApproach)
      : blob(tools::make_random_blob(kBlobSeed, type, arch::Algorithm::kArc)), frames(make_frames(phase)) {}

  // The firmware's side of one tick.
  void run_tick() {
    ++tick;
    TickFrames& f = frames[tick % kSets];
    stamp(f, tick);
    fw::Command cmd{};
    for (const auto& frame : f) {
      const fw::FeedResult r = decoder.feed(frame);
      if (r == fw::FeedResult::kFresh) {
        cmd = controller->step(decoder.sensor_set());
      } else if (r == fw::FeedResult::kStale) {
        cmd = controller->step_stale(decoder.sync().tick);
      }
    }
    const fw::Status& st = controller->status();
    (void)proto::encode(proto::CommandMsg{cmd.tick, cmd.a_lat_mps2, cmd.mode}, tx[0]);
    (void)proto::encode(proto::StatusMsg{st.tick, st.state, static_cast<std::uint8_t>(st.blob_error), st.faults},
                        tx[1]);
    (void)proto::encode(
        proto::HealthMsg{proto::tick16(st.tick),
                         static_cast<std::uint16_t>(st.inference_us > 0xFFFF ? 0xFFFF : st.inference_us), st.blob_crc},
        tx[2]);
    benchmark::DoNotOptimize(tx);
  }
};

void control_step(benchmark::State& state, fw::NumberType type, Phase phase) {
  Rig rig(type, phase);
  if (rig.controller->init(rig.blob.bytes()) != fw::BlobError::kOk) {
    state.SkipWithError("blob rejected");
    return;
  }
  rig.controller->set_shield(phase == Phase::kShielded);
  for (int i = 0; i < 10; ++i) rig.run_tick();  // arm: STANDBY -> ACTIVE
  const std::uint32_t fresh_before = rig.decoder.counters().syncs_fresh;
  for (auto _ : state) rig.run_tick();
  const auto& st = rig.controller->status();
  if (st.state != fw::FwState::kActive || rig.decoder.counters().syncs_stale != 0 ||
      rig.decoder.counters().rejected() != 0) {
    state.SkipWithError("the loop left ACTIVE or the decoder rejected frames");
  }
  if ((st.flight_mode == fw::FlightMode::kTrack) != (phase == Phase::kTrack)) {
    state.SkipWithError("the loop is not in the flight mode the row names");
  }
  state.counters["fresh_syncs"] = static_cast<double>(rig.decoder.counters().syncs_fresh - fresh_before);
  if (phase == Phase::kShielded) {
    // Overridden steps per step. The random ranges leave the monitor little to
    // admit, so these rows time its dearer branch: refuse, and the rule plans.
    state.counters["override_share"] =
        benchmark::Counter(static_cast<double>(st.overrides) / static_cast<double>(st.steps));
    if (st.overrides == 0) state.SkipWithError("the shield never overrode: the row times one branch only");
  }
}

// The controller alone (observation -> history -> inference -> limiter, two
// clock reads), to split the step's cost between the bus codec and the rest.
void controller_only(benchmark::State& state) {
  Rig rig(fw::NumberType::kF32);
  if (rig.controller->init(rig.blob.bytes()) != fw::BlobError::kOk) {
    state.SkipWithError("blob rejected");
    return;
  }
  std::vector<fw::SensorSet> sets;
  for (std::size_t i = 0; i < kSets; ++i) {  // decoded once, outside the timing
    rig.run_tick();
    sets.push_back(rig.decoder.sensor_set());
  }
  std::uint32_t tick = rig.tick;
  for (auto _ : state) {
    fw::SensorSet& s = sets[++tick % kSets];
    s.tick = tick;
    benchmark::DoNotOptimize(rig.controller->step(s));
  }
  if (rig.controller->status().state != fw::FwState::kActive) state.SkipWithError("left ACTIVE");
}

const std::vector<fw::ObsWindow>& windows() {
  static const auto w = tools::random_windows(99, kSets);
  return w;
}

void policy_act(benchmark::State& state, fw::NumberType type, arch::Algorithm algo) {
  const tools::AlignedBlob blob(tools::make_random_blob(kBlobSeed, type, algo));
  auto p = std::make_unique<fw::Policy>();
  if (p->load(blob.bytes()) != fw::BlobError::kOk) {
    state.SkipWithError("blob rejected");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p->act(windows()[i++ % kSets]));
}

void eigen_reference(benchmark::State& state) {
  const tools::AlignedBlob blob(tools::make_random_blob(kBlobSeed, fw::NumberType::kF32, arch::Algorithm::kArc));
  const auto net = bench::EigenReference::from_blob(blob.bytes());
  auto p = std::make_unique<fw::Policy>();
  if (net == nullptr || p->load(blob.bytes()) != fw::BlobError::kOk) {
    state.SkipWithError("blob rejected");
    return;
  }
  // Same network, same weights: the outputs must agree before the timing means anything.
  for (const auto& w : windows()) {
    if (std::fabs(net->act(w) - p->act(w)) > 1e-5f) {
      state.SkipWithError("Eigen reference disagrees with Policy::act");
      return;
    }
  }
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(net->act(windows()[i++ % kSets]));
}

}  // namespace

BENCHMARK_CAPTURE(control_step, f32, fw::NumberType::kF32, Phase::kApproach)->Name("ControlStep/f32");
BENCHMARK_CAPTURE(control_step, fixed, fw::NumberType::kFixed, Phase::kApproach)->Name("ControlStep/fixed");
BENCHMARK_CAPTURE(control_step, f32_track, fw::NumberType::kF32, Phase::kTrack)->Name("ControlStep/f32+track");
BENCHMARK_CAPTURE(control_step, fixed_track, fw::NumberType::kFixed, Phase::kTrack)->Name("ControlStep/fixed+track");
BENCHMARK_CAPTURE(control_step, f32_shield, fw::NumberType::kF32, Phase::kShielded)->Name("ControlStep/f32+shield");
BENCHMARK_CAPTURE(control_step, fixed_shield, fw::NumberType::kFixed, Phase::kShielded)
    ->Name("ControlStep/fixed+shield");
BENCHMARK(controller_only)->Name("ControllerOnly/f32");
BENCHMARK_CAPTURE(policy_act, f32, fw::NumberType::kF32, arch::Algorithm::kArc)->Name("PolicyAct/f32");
BENCHMARK_CAPTURE(policy_act, fixed, fw::NumberType::kFixed, arch::Algorithm::kArc)->Name("PolicyAct/fixed");
BENCHMARK_CAPTURE(policy_act, ddpg_f32, fw::NumberType::kF32, arch::Algorithm::kDdpg)->Name("PolicyAct/ddpg-f32");
BENCHMARK_CAPTURE(policy_act, ddpg_fixed, fw::NumberType::kFixed, arch::Algorithm::kDdpg)->Name("PolicyAct/ddpg-fixed");
BENCHMARK(eigen_reference)->Name("EigenReference/f32");
BENCHMARK_MAIN();
