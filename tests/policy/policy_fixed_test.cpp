// Fixed point against float32, and the exactness of the integer kernels.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <vector>

#include "arcpilot/fw/activation_tables.hpp"
#include "arcpilot/fw/fixed_point.hpp"
#include "arcpilot/fw/policy.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/world/rng.hpp"

namespace {

using namespace arcpilot;

void fixed_vs_f32(arch::Algorithm algo, std::uint64_t seed) {
  const auto f32 = tools::make_random_blob(seed, fw::NumberType::kF32, algo);
  const auto q = tools::quantize_blob(f32, {});
  ASSERT_EQ(q.error, fw::BlobError::kOk);
  fw::Policy pf, pq;
  ASSERT_EQ(pf.load(f32), fw::BlobError::kOk);
  ASSERT_EQ(pq.load(q.blob), fw::BlobError::kOk);
  ASSERT_EQ(pq.info().number_type, fw::NumberType::kFixed);
  double worst = 0, sum = 0;
  constexpr std::size_t kWindows = 100000;
  world::Rng rng(seed * 1000 + 17);  // independent of the calibration windows
  fw::ObsWindow w;
  for (std::size_t n = 0; n < kWindows; ++n) {
    for (auto& o : w) {
      for (auto& v : o) v = static_cast<float>(rng.uniform());
    }
    const double d = std::fabs(double{pq.act(w)} - double{pf.act(w)});
    worst = std::max(worst, d);
    sum += d;
  }
  const char* name = algo == arch::Algorithm::kArc ? "ARC" : "DDPG";
  std::printf("fixed vs f32 (%s, seed %llu): max |da_n| = %.3g, mean %.3g over %zu random windows\n", name,
              static_cast<unsigned long long>(seed), worst, sum / kWindows, kWindows);
  ::testing::Test::RecordProperty(std::string("max_abs_diff_fixed_vs_f32_") + name, std::to_string(worst));
  EXPECT_LE(worst, 2e-3);
}

TEST(PolicyFixed, MatchesF32OnRandomWindowsArc) { fixed_vs_f32(arch::Algorithm::kArc, 21); }
TEST(PolicyFixed, MatchesF32OnRandomWindowsDdpg) { fixed_vs_f32(arch::Algorithm::kDdpg, 22); }

TEST(PolicyFixed, SuppliedCalibrationWindowsAreUsed) {
  const auto f32 = tools::make_random_blob(5, fw::NumberType::kF32, arch::Algorithm::kArc);
  tools::QuantizeOptions none;
  none.random_windows = 0;
  const auto empty = tools::quantize_blob(f32, {}, none);
  ASSERT_EQ(empty.error, fw::BlobError::kOk);
  EXPECT_EQ(empty.ranges.max_abs[static_cast<std::size_t>(fw::ActPoint::kDense2)], 0.0f);
  const auto win = tools::random_windows(3, 10);
  const auto some = tools::quantize_blob(f32, win, none);
  EXPECT_GT(some.ranges.max_abs[static_cast<std::size_t>(fw::ActPoint::kDense2)], 0.0f);
}

TEST(PolicyFixed, QuantizeRejectsBadInput) {
  const auto f32 = tools::make_random_blob(5, fw::NumberType::kF32, arch::Algorithm::kArc);
  auto bad = f32;
  bad[100] ^= 1;
  EXPECT_EQ(tools::quantize_blob(bad, {}).error, fw::BlobError::kBadCrc);
  const auto fixed = tools::make_random_blob(5, fw::NumberType::kFixed, arch::Algorithm::kArc);
  EXPECT_EQ(tools::quantize_blob(fixed, {}).error, fw::BlobError::kBadNumberType);
}

TEST(PolicyFixed, FracBitsFitInt16) {
  EXPECT_EQ(tools::frac_bits_for(0.0), 15);
  EXPECT_EQ(tools::frac_bits_for(1.0), 14);
  EXPECT_EQ(tools::frac_bits_for(0.999), 15);
  EXPECT_EQ(tools::frac_bits_for(7.9), 12);
  EXPECT_EQ(tools::frac_bits_for(1e6), 0);
}

// Every kernel variant compiled here against the plain int64 sum: at every
// combination of the int16 extremes (where int32 sums would overflow), signs
// mixed, values at the hi/lo split's edges, and random values. Each matrix
// ends its allocation and starts at either alignment of 2, so a read past the
// last row (the AVX2 kernel over-reads only rows that have a successor) or an
// alignment assumption shows up under ASan or as a fault.
template <std::size_t In, std::size_t Out>
void matvec_exact_all_kernels(std::uint64_t seed) {
  world::Rng rng(seed);
  std::vector<std::int16_t> wbuf(In * Out + 1), xbuf(In + 1);
  std::vector<std::int64_t> ref(Out), y(Out);
  constexpr std::int16_t kEdges[] = {-32768, -32767, -257, -256, -255, -1, 0, 1, 255, 256, 32766, 32767};
  const auto r16 = [&] { return static_cast<std::int16_t>(rng.uniform_int(-32768, 32767)); };
  const auto edge = [&] {
    return kEdges[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(std::size(kEdges)) - 1))];
  };
  const auto sign_mix = [](std::size_t k) { return k % 3 == 0 ? std::int16_t{32767} : std::int16_t{-32768}; };
  constexpr int kPasses = 30;
  for (int pass = 0; pass < kPasses; ++pass) {
    const std::size_t off = static_cast<std::size_t>(pass) % 2;
    std::int16_t* w = wbuf.data() + (1 - off);  // even passes: odd address (any alignment of 2)
    std::int16_t* x = xbuf.data() + (1 - off);
    for (std::size_t k = 0; k < In * Out; ++k) {
      switch (pass) {
        case 0: case 1: case 4: case 5: w[k] = -32768; break;
        case 2: case 3: case 6: case 7: w[k] = 32767; break;
        case 8: case 9: w[k] = sign_mix(k); break;
        case 10: case 11: case 12: case 13: w[k] = edge(); break;
        default: w[k] = r16(); break;
      }
    }
    for (std::size_t i = 0; i < In; ++i) {
      switch (pass) {
        case 0: case 2: case 14: x[i] = -32768; break;
        case 1: case 3: case 15: x[i] = 32767; break;
        case 4: case 6: x[i] = r16(); break;
        case 5: case 7: case 8: x[i] = sign_mix(i + 1); break;
        case 9: x[i] = sign_mix(i); break;
        case 10: case 11: case 16: x[i] = edge(); break;
        case 17: x[i] = 255; break;    // lo part only
        case 18: x[i] = -256; break;   // hi part only
        default: x[i] = r16(); break;
      }
    }
    for (std::size_t j = 0; j < Out; ++j) {
      ref[j] = 0;
      for (std::size_t i = 0; i < In; ++i) ref[j] += std::int64_t{w[j * In + i]} * x[i];
    }
    const auto check = [&](const char* kernel) {
      for (std::size_t j = 0; j < Out; ++j) ASSERT_EQ(y[j], ref[j]) << kernel << " " << In << "x" << Out << " pass " << pass << " row " << j;
      std::fill(y.begin(), y.end(), 0x5A5A5A5A);
    };
    fw::fx::matvec_exact<In, Out>(w, x, y.data());
    check("dispatch");
    fw::fx::matvec_exact_portable<In, Out>(w, x, y.data());
    check("portable");
#if defined(__SSE2__)
    fw::fx::matvec_exact_sse2<In, Out>(w, x, y.data());
    check("sse2");
#endif
#if defined(__AVX2__)
    fw::fx::matvec_exact_avx2<In, Out>(w, x, y.data());
    check("avx2");
#endif
  }
}

// The worst case the int32 lanes see: |sum| = In * 2^30 for W = x = -32768.
TEST(FixedPoint, MatvecExtremeSumNeedsMoreThanInt32) {
  constexpr std::size_t kIn = 200;
  std::vector<std::int16_t> w(kIn, -32768), x(kIn, -32768);
  std::int64_t y = 0;
  fw::fx::matvec_exact<kIn, 1>(w.data(), x.data(), &y);
  EXPECT_EQ(y, std::int64_t{200} << 30);
}

TEST(FixedPoint, MatvecIsExactAtExtremesForEveryLayerShape) {
  matvec_exact_all_kernels<200, 200>(8);  // Dense2
  matvec_exact_all_kernels<20, 200>(9);   // ARC Dense1
  matvec_exact_all_kernels<12, 200>(10);  // DDPG Dense1
  matvec_exact_all_kernels<200, 1>(11);   // Dense3
  matvec_exact_all_kernels<12, 80>(12);   // LSTM Wx
  matvec_exact_all_kernels<20, 80>(13);   // LSTM Wh
  // Shapes past the network's, for the kernels' block and tail paths:
  // Out % 4 != 0 with In % 16 == 12 (over-read rows then scalar rows), In = 4, 16, 256.
  matvec_exact_all_kernels<12, 7>(14);
  matvec_exact_all_kernels<28, 5>(15);
  matvec_exact_all_kernels<4, 9>(16);
  matvec_exact_all_kernels<16, 4>(17);
  matvec_exact_all_kernels<256, 6>(18);
}

// The vector requantisation against the scalar one, over shifts, signs and
// sums that saturate either way or sit at the rounding boundary.
template <std::size_t N, bool Relu>
void requantize_sums_agree(std::uint64_t seed) {
  world::Rng rng(seed);
  std::vector<std::int64_t> a(N), a2(N);
  std::vector<std::int16_t> b(N), want(N), got(N);
  for (int pass = 0; pass < 400; ++pass) {
    const int from = static_cast<int>(rng.uniform_int(0, 45)), to = static_cast<int>(rng.uniform_int(0, 15));
    const int ka = static_cast<int>(rng.uniform_int(0, 8)), ka2 = static_cast<int>(rng.uniform_int(0, 8));
    const int kb = static_cast<int>(rng.uniform_int(0, 30));
    const int mag = static_cast<int>(rng.uniform_int(0, 50));  // |a| up to 2^mag
    for (std::size_t j = 0; j < N; ++j) {
      const std::int64_t m = std::int64_t{1} << mag;
      a[j] = rng.uniform_int(-m, m);
      a2[j] = rng.uniform_int(-m, m);
      if (j % 7 == 0 && from > to) a[j] = (std::int64_t{1} << (from - to - 1)) * (2 * rng.uniform_int(-20, 20) + 1);
      b[j] = static_cast<std::int16_t>(rng.uniform_int(-32768, 32767));
    }
    const std::int64_t* second = pass % 2 == 0 ? a2.data() : nullptr;
    fw::fx::requantize_sums_portable<N, Relu>(a.data(), ka, second, ka2, b.data(), kb, from, to, want.data());
    fw::fx::requantize_sums<N, Relu>(a.data(), ka, second, ka2, b.data(), kb, from, to, got.data());
    ASSERT_EQ(got, want) << "dispatch pass " << pass << " from " << from << " to " << to;
#if defined(__SSE2__)
    fw::fx::requantize_sums_sse2<N, Relu>(a.data(), ka, second, ka2, b.data(), kb, from, to, got.data());
    ASSERT_EQ(got, want) << "sse2 pass " << pass << " from " << from << " to " << to;
#endif
#if defined(__AVX2__)
    fw::fx::requantize_sums_avx2<N, Relu>(a.data(), ka, second, ka2, b.data(), kb, from, to, got.data());
    ASSERT_EQ(got, want) << "avx2 pass " << pass << " from " << from << " to " << to;
#endif
  }
}

TEST(FixedPoint, VectorRequantizationMatchesScalar) {
  requantize_sums_agree<200, true>(31);
  requantize_sums_agree<80, false>(32);
  requantize_sums_agree<1, false>(33);
  requantize_sums_agree<8, true>(34);
  requantize_sums_agree<12, false>(35);  // the AVX2 kernel hands N % 8 != 0 to SSE2
}

// The layer activations in place (as the LSTM cell calls them) at the cell's
// sizes and short ones (the AVX2 loop writes its last eight values last),
// every int16 input at every fraction, against the scalar functions.
template <std::size_t N>
void activations_in_place() {
  std::array<std::int16_t, N> v{}, in{};
  for (int frac = 0; frac <= 16; ++frac) {
    for (std::int32_t start = -32768; start < 32768; start += static_cast<std::int32_t>(N)) {
      for (std::size_t i = 0; i < N; ++i) in[i] = static_cast<std::int16_t>((start + static_cast<std::int32_t>(i) + 32768) % 65536 - 32768);
      v = in;
      fw::act::activate_q15<N, false>(v.data(), v.data(), frac);
      for (std::size_t i = 0; i < N; ++i) ASSERT_EQ(v[i], fw::act::tanh_q15(in[i], frac)) << "tanh " << N << " " << in[i] << " " << frac;
      if (frac > 15) continue;
      v = in;
      fw::act::activate_q15<N, true>(v.data(), v.data(), frac);
      for (std::size_t i = 0; i < N; ++i) ASSERT_EQ(v[i], fw::act::sigmoid_q15(in[i], frac)) << "sigmoid " << N << " " << in[i] << " " << frac;
    }
  }
}

TEST(FixedPoint, ActivationsInPlaceMatchScalar) {
  activations_in_place<40>();
  activations_in_place<20>();
  activations_in_place<12>();
  activations_in_place<8>();
  activations_in_place<5>();
}

// The LSTM cell update against the int64 formula it implements, at random and
// extreme gate pre-activations and cell states, over Q formats.
TEST(FixedPoint, LstmCellMatchesTheInt64Formula) {
  using fw::nn::kU;
  world::Rng rng(41);
  const auto r16 = [&] { return static_cast<std::int16_t>(rng.uniform_int(-32768, 32767)); };
  for (int pass = 0; pass < 3000; ++pass) {
    fw::nn::Fixed::LstmQ q;
    q.pre = static_cast<int>(rng.uniform_int(0, 15));
    q.cell = static_cast<int>(rng.uniform_int(0, 15));
    q.hidden = static_cast<int>(rng.uniform_int(0, 15));
    const bool first = pass % 5 == 0;
    alignas(16) std::int16_t z[fw::nn::kGateRows], c[kU], h[kU], c_want[kU], h_want[kU];
    for (auto& v : z) v = pass % 7 == 1 ? static_cast<std::int16_t>(rng.uniform_int(0, 1) != 0 ? 32767 : -32768) : r16();
    for (auto& v : c) v = pass % 7 == 2 ? std::int16_t{-32768} : r16();
    for (std::size_t j = 0; j < kU; ++j) {
      const std::int64_t i = fw::act::sigmoid_q15(z[j], q.pre), f = fw::act::sigmoid_q15(z[kU + j], q.pre);
      const std::int64_t g = fw::act::tanh_q15(z[2 * kU + j], q.pre), o = fw::act::sigmoid_q15(z[3 * kU + j], q.pre);
      const std::int64_t fc = first ? 0 : f * c[j] * (std::int64_t{1} << (15 - q.cell));
      c_want[j] = fw::fx::requantize(fc + i * g, 30, q.cell);
      h_want[j] = fw::fx::requantize(o * fw::act::tanh_q15(c_want[j], q.cell), 30, q.hidden);
    }
    fw::nn::Fixed::cell(z, c, h, first, q);
    for (std::size_t j = 0; j < kU; ++j) {
      ASSERT_EQ(c[j], c_want[j]) << "pass " << pass << " unit " << j;
      ASSERT_EQ(h[j], h_want[j]) << "pass " << pass << " unit " << j;
    }
  }
}

TEST(FixedPoint, FromFloatRoundsHalfAwayAndSaturates) {
  using fw::fx::from_float;
  EXPECT_EQ(from_float(0.5f, 0), 1);
  EXPECT_EQ(from_float(-0.5f, 0), -1);
  EXPECT_EQ(from_float(0.49999997f, 0), 0);
  EXPECT_EQ(from_float(1.0f, 15), 32767);
  EXPECT_EQ(from_float(-1.0f, 15), -32768);
  EXPECT_EQ(from_float(1e30f, 3), 32767);
  EXPECT_EQ(from_float(-INFINITY, 3), -32768);
  EXPECT_EQ(from_float(NAN, 3), 0);
  world::Rng rng(2);
  for (int n = 0; n < 100000; ++n) {
    const float x = static_cast<float>(rng.uniform(-3.0, 3.0));
    const int frac = static_cast<int>(rng.uniform_int(0, 15));
    const double y = std::ldexp(double{x}, frac);
    double r = y >= 0 ? std::floor(y + 0.5) : -std::floor(-y + 0.5);
    r = std::min(32767.0, std::max(-32768.0, r));
    ASSERT_EQ(from_float(x, frac), static_cast<std::int16_t>(r)) << x << " " << frac;
    const auto v = static_cast<std::int16_t>(rng.uniform_int(-32768, 32767));
    ASSERT_EQ(double{fw::fx::to_float(v, frac)}, std::ldexp(static_cast<double>(v), -frac));
  }
}

TEST(FixedPoint, RequantizeRoundsHalfUp) {
  using fw::fx::requantize;
  EXPECT_EQ(requantize(3, 1, 0), 2);    // 1.5 -> 2
  EXPECT_EQ(requantize(-3, 1, 0), -1);  // -1.5 -> -1
  EXPECT_EQ(requantize(5, 0, 2), 20);
  EXPECT_EQ(requantize(std::int64_t{1} << 40, 0, 0), 32767);
  EXPECT_EQ(requantize(-(std::int64_t{1} << 40), 0, 0), -32768);
}

}  // namespace
