// Float32 inference against the double-precision reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#include "arcpilot/fw/policy.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/world/rng.hpp"
#include "reference_net.hpp"

namespace {

using namespace arcpilot;

void check_against_reference(arch::Algorithm algo) {
  double worst = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const auto t = tools::random_tensors(algo, seed);
    const auto blob = tools::make_f32_blob(algo, t, fw::FlightParams{}, {seed, 0, ""});
    fw::Policy p;
    ASSERT_EQ(p.load(blob), fw::BlobError::kOk);
    for (const auto& w : tools::random_windows(100 + seed, 2000)) {
      const double ref = reftest::reference_act(algo, t, w);
      const float a = p.act(w);
      ASSERT_TRUE(std::isfinite(a));
      ASSERT_LE(std::fabs(a), 1.0f);
      worst = std::max(worst, std::fabs(double{a} - ref));
      ASSERT_LE(std::fabs(double{a} - ref), 1e-5);
    }
  }
  std::printf("f32 vs double reference (%s): max |da_n| = %.3g over 10000 windows\n",
              algo == arch::Algorithm::kArc ? "ARC" : "DDPG", worst);
  ::testing::Test::RecordProperty("max_abs_diff_f32_vs_double", std::to_string(worst));
}

TEST(PolicyF32, MatchesDoubleReferenceArc) { check_against_reference(arch::Algorithm::kArc); }
TEST(PolicyF32, MatchesDoubleReferenceDdpg) { check_against_reference(arch::Algorithm::kDdpg); }

TEST(PolicyF32, OutputsSpanTheActionRange) {
  // Guards against a degenerate net passing the comparison trivially.
  const auto blob = tools::make_random_blob(3, fw::NumberType::kF32, arch::Algorithm::kArc);
  fw::Policy p;
  ASSERT_EQ(p.load(blob), fw::BlobError::kOk);
  float lo = 1, hi = -1;
  for (const auto& w : tools::random_windows(9, 2000)) {
    const float a = p.act(w);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  EXPECT_GT(hi - lo, 0.05f);
}

TEST(PolicyF32, UnloadedReturnsNaN) {
  fw::Policy p;
  EXPECT_FALSE(p.loaded());
  EXPECT_TRUE(std::isnan(p.act(fw::ObsWindow{})));
}

TEST(PolicyF32, NonFiniteWeightsPropagate) {
  for (const auto algo : {arch::Algorithm::kArc, arch::Algorithm::kDdpg}) {
    auto t = tools::random_tensors(algo, 4);
    t[static_cast<std::size_t>(arch::Tensor::kDense3B)][0] = std::numeric_limits<float>::quiet_NaN();
    const auto blob = tools::make_f32_blob(algo, t, fw::FlightParams{}, {});
    fw::Policy p;
    ASSERT_EQ(p.load(blob), fw::BlobError::kOk);
    EXPECT_TRUE(std::isnan(p.act(tools::random_windows(1, 1)[0])));
    if (algo == arch::Algorithm::kArc) {
      auto t2 = tools::random_tensors(algo, 4);
      t2[static_cast<std::size_t>(arch::Tensor::kLstmB)][3] = std::numeric_limits<float>::quiet_NaN();
      const auto b2 = tools::make_f32_blob(algo, t2, fw::FlightParams{}, {});
      ASSERT_EQ(p.load(b2), fw::BlobError::kOk);
      EXPECT_TRUE(std::isnan(p.act(tools::random_windows(1, 1)[0])));
    }
  }
}

// The vector kernels promise the scalar kernels' sums bit for bit (same terms
// per partial sum, same reduction order), and the scalar kernels are the
// sequence policy_net.hpp documents, so Cortex-M4F and the host agree exactly.
// Random floats at a 16-byte aligned address, as the kernels require.
class Floats {
 public:
  // Exactly n floats, 16-byte aligned, nothing after them: under ASan a kernel
  // that reads one float past a tensor, x or h fails here.
  Floats(std::uint64_t seed, std::size_t n, double lo, double hi)
      : p_(static_cast<float*>(::operator new(n * sizeof(float), std::align_val_t{16}))) {
    world::Rng rng(seed);
    for (std::size_t i = 0; i < n; ++i) p_[i] = static_cast<float>(rng.uniform(lo, hi));
  }
  ~Floats() { ::operator delete(p_, std::align_val_t{16}); }
  Floats(const Floats&) = delete;
  Floats& operator=(const Floats&) = delete;
  float* data() { return p_; }
  float& operator[](std::size_t i) { return p_[i]; }

 private:
  float* p_;
};

// policy_net.hpp's float32 row sum, written from its comment: the row's
// terms (segments joined end to end) into p[i mod 8] in order, then
// ((p0 + p4) + (p1 + p5)) + ((p2 + p6) + (p3 + p7)).
struct Segment {
  const float* w;
  const float* x;
  std::size_t n;
};
float documented_row_sum(std::initializer_list<Segment> segments) {
  float p[8] = {};
  std::size_t i = 0;
  for (const Segment& s : segments) {
    for (std::size_t k = 0; k < s.n; ++k, ++i) p[i % 8] = std::fma(s.w[k], s.x[k], p[i % 8]);
  }
  return ((p[0] + p[4]) + (p[1] + p[5])) + ((p[2] + p[6]) + (p[3] + p[7]));
}

float relu_ref(float v) { return v > 0.0f ? v : (v == v ? 0.0f : v); }

template <std::size_t In, std::size_t Out, bool Relu>
void dense_matches_documented(std::uint64_t seed) {
  Floats w(seed, In * Out, -1, 1), b(seed + 1, Out, -2, 2), x(seed + 2, In, -3, 3), got(0, Out, 0, 0),
      ref(0, Out, 0, 0);
  b[0] = std::numeric_limits<float>::quiet_NaN();  // NaN survives ReLU
  if (Out > 1) b[1] = -1e30f;                      // clamped to +0
  if (Out > 2) b[2] = 1e30f;
  fw::nn::F32::dense<In, Out, Relu>(w.data(), b.data(), {}, x.data(), got.data());
  fw::nn::f32k::dense_scalar<In, Out, Relu>(w.data(), b.data(), x.data(), ref.data());
  for (std::size_t j = 0; j < Out; ++j) {
    const float v = documented_row_sum({{w.data() + j * In, x.data(), In}}) + b[j];
    const float want = Relu ? relu_ref(v) : v;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(ref[j]), std::bit_cast<std::uint32_t>(want)) << In << "x" << Out << " scalar row " << j;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(got[j]), std::bit_cast<std::uint32_t>(want)) << In << "x" << Out << " row " << j;
  }
}

TEST(PolicyF32, DenseKernelsAreTheDocumentedSums) {
  dense_matches_documented<200, 200, true>(11);
  dense_matches_documented<20, 200, true>(12);
  dense_matches_documented<12, 200, true>(13);
  dense_matches_documented<200, 1, false>(14);
}

TEST(PolicyF32, GateKernelsAreTheDocumentedSums) {
  constexpr std::size_t D = arch::kObsDim, U = arch::kLstmUnits, G = fw::nn::kGateRows;
  Floats wx(21, G * D, -1, 1), wh(22, G * U, -1, 1), b(23, G, -1, 1), x(24, D, 0, 1), h(25, U, -1, 1);
  for (const bool first : {true, false}) {
    Floats got(0, G, 0, 0), ref(0, G, 0, 0);
    const auto q = std::make_unique<fw::nn::F32::LstmQ>();
    q->bind(wx.data(), wh.data());
    fw::nn::F32::gates(wx.data(), wh.data(), b.data(), *q, x.data(), h.data(), first, got.data());
    fw::nn::f32k::gates_scalar<D, U, G>(wx.data(), wh.data(), b.data(), x.data(), h.data(), first, ref.data());
    for (std::size_t j = 0; j < G; ++j) {
      const Segment sx{wx.data() + j * D, x.data(), D}, sh{wh.data() + j * U, h.data(), U};
      const float want = (first ? documented_row_sum({sx}) : documented_row_sum({sx, sh})) + b[j];
      ASSERT_EQ(std::bit_cast<std::uint32_t>(ref[j]), std::bit_cast<std::uint32_t>(want)) << first << " scalar row " << j;
      ASSERT_EQ(std::bit_cast<std::uint32_t>(got[j]), std::bit_cast<std::uint32_t>(want)) << first << " row " << j;
    }
  }
}

// Loading a second blob replaces everything the first left behind (the host
// keeps a copy of the LSTM rows' straddling weights): the reloaded Policy acts
// exactly as a fresh one, for ARC after ARC and after DDPG.
TEST(PolicyF32, ReloadActsAsAFreshLoad) {
  const auto windows = tools::random_windows(31, 64);
  const tools::AlignedBlob a(tools::make_random_blob(41, fw::NumberType::kF32, arch::Algorithm::kArc));
  const tools::AlignedBlob b(tools::make_random_blob(42, fw::NumberType::kF32, arch::Algorithm::kArc));
  const tools::AlignedBlob d(tools::make_random_blob(43, fw::NumberType::kF32, arch::Algorithm::kDdpg));
  auto reused = std::make_unique<fw::Policy>();
  auto fresh = std::make_unique<fw::Policy>();
  ASSERT_EQ(fresh->load(b.bytes()), fw::BlobError::kOk);
  for (const auto* first : {&a, &d}) {
    ASSERT_EQ(reused->load(first->bytes()), fw::BlobError::kOk);
    (void)reused->act(windows[0]);
    ASSERT_EQ(reused->load(b.bytes()), fw::BlobError::kOk);
    for (const auto& w : windows) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(reused->act(w)), std::bit_cast<std::uint32_t>(fresh->act(w)));
    }
  }
}

TEST(PolicyF32, BindRefusesMisalignedOrShortTensors) {
  const auto blob = tools::make_random_blob(6, fw::NumberType::kF32, arch::Algorithm::kArc);
  fw::BlobInfo info;
  ASSERT_EQ(fw::parse_blob(blob, info), fw::BlobError::kOk);
  fw::nn::PolicyNet<fw::nn::F32> net;
  EXPECT_TRUE(net.bind(info, blob));
  std::vector<std::uint8_t> shifted(4, 0);  // the blob at base address 4 mod 16
  shifted.insert(shifted.end(), blob.begin(), blob.end());
  EXPECT_FALSE(net.bind(info, std::span<const std::uint8_t>(shifted).subspan(4, blob.size())));
  const std::size_t last = info.tensors[static_cast<std::size_t>(arch::Tensor::kDense3B)].offset;
  EXPECT_FALSE(net.bind(info, std::span<const std::uint8_t>(blob).first(last + 2)));  // half a float
  fw::Policy p;
  EXPECT_EQ(p.load(std::span<const std::uint8_t>(shifted).subspan(4, blob.size())), fw::BlobError::kTensorMisaligned);
  EXPECT_FALSE(p.loaded());
}

}  // namespace
