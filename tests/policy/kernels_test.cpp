// Every inference kernel compiled into this build against the scalar one, bit
// for bit: the scalar kernels (the Cortex-M4F's, bar its SMLALD matvec, which
// the target tests check through the golden vectors), the build's other
// backend (AVX2 on the default host build) and kernels::selected, which the
// layers call. The scalar float32 sums are also checked against the row sum
// docs/BLOB_FORMAT.md documents, written here from its text.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#include "arcpilot/fw/arch.hpp"
#include "arcpilot/fw/kernels/backend.hpp"
#include "arcpilot/tools/rng.hpp"

namespace {

using namespace arcpilot;
namespace k = fw::kernels;

// F(name) for each backend namespace compiled here.
#if defined(ARCPILOT_KERNELS_AVX2)
#define EACH_BACKEND(F) F(scalar) F(avx2) F(selected)
#else
#define EACH_BACKEND(F) F(scalar) F(selected)
#endif

TEST(Kernels, SelectedBackendIsTheBuildsOwn) {
#if defined(ARCPILOT_KERNELS_AVX2)
  EXPECT_STREQ(k::selected::kName, "avx2");
#else
  EXPECT_STREQ(k::selected::kName, "scalar");
#endif
}

// Exactly n floats, 16-byte aligned (as tensors are), nothing after them:
// under ASan a kernel that reads one float past a tensor, x or h fails here.
class Floats {
 public:
  Floats(std::uint64_t seed, std::size_t n, double lo, double hi)
      : p_(static_cast<float*>(::operator new (n * sizeof(float), std::align_val_t{16}))) {
    tools::Rng rng(seed);
    for (std::size_t i = 0; i < n; ++i) p_[i] = static_cast<float>(rng.uniform(lo, hi));
  }
  ~Floats() { ::operator delete (p_, std::align_val_t{16}); }
  Floats(const Floats&) = delete;
  Floats& operator=(const Floats&) = delete;
  float* data() { return p_; }
  float& operator[](std::size_t i) { return p_[i]; }

 private:
  float* p_;
};

std::uint32_t bits(float v) { return std::bit_cast<std::uint32_t>(v); }

// The documented float32 row sum: the row's terms (segments joined end to
// end) into p[i mod 8] in order, then ((p0 + p4) + (p1 + p5)) + ((p2 + p6) + (p3 + p7)).
struct Segment {
  const float* w;
  const float* x;
  std::size_t n;
};
float documented_row_sum(std::initializer_list<Segment> segments) {
  float p[8] = {};
  std::size_t i = 0;
  for (const Segment& s : segments) {
    for (std::size_t j = 0; j < s.n; ++j, ++i) p[i % 8] = std::fma(s.w[j], s.x[j], p[i % 8]);
  }
  return ((p[0] + p[4]) + (p[1] + p[5])) + ((p[2] + p[6]) + (p[3] + p[7]));
}

float relu_ref(float v) { return v > 0.0f ? v : (v == v ? 0.0f : v); }

template <std::size_t In, std::size_t Out, bool Relu>
void dense_f32_case(std::uint64_t seed) {
  Floats w(seed, In * Out, -1, 1), b(seed + 1, Out, -2, 2), x(seed + 2, In, -3, 3), y(0, Out, 0, 0);
  b[0] = std::numeric_limits<float>::quiet_NaN();  // NaN survives ReLU
  if (Out > 1) b[1] = -1e30f;                      // clamped to +0
  if (Out > 2) b[2] = 1e30f;
  std::vector<float> want(Out);
  for (std::size_t j = 0; j < Out; ++j) {
    const float v = documented_row_sum({{w.data() + j * In, x.data(), In}}) + b[j];
    want[j] = Relu ? relu_ref(v) : v;
  }
  const auto check = [&](const char* name) {
    for (std::size_t j = 0; j < Out; ++j)
      ASSERT_EQ(bits(y[j]), bits(want[j])) << name << " " << In << "x" << Out << " row " << j;
  };
#define DENSE(ns)                                                          \
  k::ns::dense_f32<In, Out, Relu>(w.data(), b.data(), x.data(), y.data()); \
  check(#ns);
  EACH_BACKEND(DENSE)
#undef DENSE
}

TEST(Kernels, DenseF32IsTheDocumentedSum) {
  dense_f32_case<200, 200, true>(11);
  dense_f32_case<20, 200, true>(12);
  dense_f32_case<12, 200, true>(13);
  dense_f32_case<200, 1, false>(14);
  dense_f32_case<4, 8, false>(15);  // shapes past the network's: one piece of four, rows one by one
  dense_f32_case<28, 3, true>(16);
}

TEST(Kernels, GatesF32AreTheDocumentedSums) {
  constexpr std::size_t D = arch::kObsDim, U = arch::kLstmUnits, G = arch::kLstmGates * U;
  Floats wx(21, G * D, -1, 1), wh(22, G * U, -1, 1), b(23, G, -1, 1), x(24, D, 0, 1), h(25, U, -1, 1);
  for (const bool first : {true, false}) {
    Floats z(0, G, 0, 0);
    const auto check = [&](const char* name) {
      for (std::size_t j = 0; j < G; ++j) {
        const Segment sx{wx.data() + j * D, x.data(), D}, sh{wh.data() + j * U, h.data(), U};
        const float want = (first ? documented_row_sum({sx}) : documented_row_sum({sx, sh})) + b[j];
        ASSERT_EQ(bits(z[j]), bits(want)) << name << " first " << first << " row " << j;
      }
    };
#define GATES(ns)                                                                                           \
  {                                                                                                         \
    const auto cache = std::make_unique<k::ns::GateCacheF32<D, U, G>>();                                    \
    cache->bind(wx.data(), wh.data());                                                                      \
    k::ns::gates_f32<D, U, G>(wx.data(), wh.data(), *cache, b.data(), x.data(), h.data(), first, z.data()); \
    check(#ns);                                                                                             \
  }
    EACH_BACKEND(GATES)
#undef GATES
  }
}

// Each lane of a layer's tanh must be tanh_f32 bit for bit, specials
// included, at every layer length (eight lanes, four, then single values).
template <std::size_t N>
void tanh_affine_case(const std::vector<float>& in, float a, float s, float o) {
  std::vector<float> out(in.size());
  const auto check = [&](const char* name) {
    for (std::size_t i = 0; i < in.size() / N * N; ++i) {
      const float want = fw::act::tanh_f32(a * in[i]) * s + o;
      ASSERT_EQ(bits(out[i]), bits(want)) << name << " x = " << in[i] << ", N = " << N;
    }
  };
#define TANH(ns)                                                     \
  for (std::size_t at = 0; at + N <= in.size(); at += N)             \
    k::ns::tanh_affine<N>(in.data() + at, out.data() + at, a, s, o); \
  check(#ns);
  EACH_BACKEND(TANH)
#undef TANH
}

TEST(Kernels, TanhAffineIsTanhF32LaneByLane) {
  std::vector<float> in;
  for (int i = -3000; i <= 3000; ++i) in.push_back(static_cast<float>(i) * 7.3e-3f);
  for (const float v :
       {0.0f, -0.0f, 1e-41f, -1e-41f, 8.99f, 9.0f, 9.01f, 30.0f, -30.0f, 1e30f, std::numeric_limits<float>::infinity(),
        -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()})
    in.push_back(v);
  for (const std::array<float, 3> a : {std::array<float, 3>{1, 1, 0}, std::array<float, 3>{0.5f, 0.5f, 0.5f}}) {
    tanh_affine_case<40>(in, a[0], a[1], a[2]);
    tanh_affine_case<20>(in, a[0], a[1], a[2]);
    tanh_affine_case<13>(in, a[0], a[1], a[2]);
    tanh_affine_case<7>(in, a[0], a[1], a[2]);
    tanh_affine_case<4>(in, a[0], a[1], a[2]);
  }
}

// The exact matvec at every combination of the int16 extremes (where int32
// sums would overflow), signs mixed, values at the hi/lo split's edges, and
// random values. Each matrix ends its allocation and starts at either
// alignment of 2, so a read past the last row (the AVX2 kernel over-reads only
// rows that have a successor) or an alignment assumption shows up under ASan.
template <std::size_t In, std::size_t Out>
void matvec_case(std::uint64_t seed) {
  tools::Rng rng(seed);
  std::vector<std::int16_t> wbuf(In * Out + 1), xbuf(In + 1);
  std::vector<std::int64_t> ref(Out), y(Out);
  constexpr std::int16_t kEdges[] = {-32768, -32767, -257, -256, -255, -1, 0, 1, 255, 256, 32766, 32767};
  const auto r16 = [&] { return static_cast<std::int16_t>(rng.uniform_int(-32768, 32767)); };
  const auto edge = [&] {
    return kEdges[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(std::size(kEdges)) - 1))];
  };
  const auto sign_mix = [](std::size_t i) { return i % 3 == 0 ? std::int16_t{32767} : std::int16_t{-32768}; };
  for (int pass = 0; pass < 30; ++pass) {
    const std::size_t off = static_cast<std::size_t>(pass) % 2;
    std::int16_t* w = wbuf.data() + (1 - off);  // even passes: odd address (any alignment of 2)
    std::int16_t* x = xbuf.data() + (1 - off);
    for (std::size_t i = 0; i < In * Out; ++i) {
      switch (pass) {
        case 0:
        case 1:
        case 4:
        case 5: w[i] = -32768; break;
        case 2:
        case 3:
        case 6:
        case 7: w[i] = 32767; break;
        case 8:
        case 9: w[i] = sign_mix(i); break;
        case 10:
        case 11:
        case 12:
        case 13: w[i] = edge(); break;
        default: w[i] = r16(); break;
      }
    }
    for (std::size_t i = 0; i < In; ++i) {
      switch (pass) {
        case 0:
        case 2:
        case 14: x[i] = -32768; break;
        case 1:
        case 3:
        case 15: x[i] = 32767; break;
        case 4:
        case 6: x[i] = r16(); break;
        case 5:
        case 7:
        case 8: x[i] = sign_mix(i + 1); break;
        case 9: x[i] = sign_mix(i); break;
        case 10:
        case 11:
        case 16: x[i] = edge(); break;
        case 17: x[i] = 255; break;   // lo part only
        case 18: x[i] = -256; break;  // hi part only
        default: x[i] = r16(); break;
      }
    }
    for (std::size_t j = 0; j < Out; ++j) {
      ref[j] = 0;
      for (std::size_t i = 0; i < In; ++i) ref[j] += std::int64_t{w[j * In + i]} * x[i];
    }
    const auto check = [&](const char* name) {
      for (std::size_t j = 0; j < Out; ++j)
        ASSERT_EQ(y[j], ref[j]) << name << " " << In << "x" << Out << " pass " << pass << " row " << j;
      std::fill(y.begin(), y.end(), 0x5A5A5A5A);
    };
#define MATVEC(ns)                              \
  k::ns::matvec_exact<In, Out>(w, x, y.data()); \
  check(#ns);
    EACH_BACKEND(MATVEC)
#undef MATVEC
  }
}

TEST(Kernels, MatvecIsExactAtExtremesForEveryLayerShape) {
  matvec_case<200, 200>(8);  // Dense2
  matvec_case<20, 200>(9);   // ARC Dense1
  matvec_case<12, 200>(10);  // DDPG Dense1
  matvec_case<200, 1>(11);   // Dense3
  matvec_case<12, 80>(12);   // LSTM Wx
  matvec_case<20, 80>(13);   // LSTM Wh
  // Shapes past the network's, for the kernels' block and tail paths:
  // Out % 4 != 0 with In % 16 == 12 (over-read rows then single rows), In = 4, 16, 256.
  matvec_case<12, 7>(14);
  matvec_case<28, 5>(15);
  matvec_case<4, 9>(16);
  matvec_case<16, 4>(17);
  matvec_case<256, 6>(18);
}

// Requantisation over shifts, signs and sums that saturate either way or sit
// at the rounding boundary.
template <std::size_t N, bool Relu>
void requantize_case(std::uint64_t seed) {
  tools::Rng rng(seed);
  std::vector<std::int64_t> a(N), a2(N);
  std::vector<std::int16_t> b(N), want(N), got(N);
  for (int pass = 0; pass < 400; ++pass) {
    const int from = static_cast<int>(rng.uniform_int(0, 45)), to = static_cast<int>(rng.uniform_int(0, 15));
    const int ka = static_cast<int>(rng.uniform_int(0, 8)), ka2 = static_cast<int>(rng.uniform_int(0, 8));
    int kb = static_cast<int>(rng.uniform_int(0, 30));
    int mag = static_cast<int>(rng.uniform_int(0, 50));  // |a| up to 2^mag
    // A left shift (to > from) must keep |v| * 2^(to - from) below 2^63, as
    // requantize's callers do (the sums stay exact in int64).
    if (const int left = to - from; left > 0) {
      mag = std::min(mag, 61 - left - 10);
      kb = std::min(kb, 61 - left - 16);
    }
    for (std::size_t j = 0; j < N; ++j) {
      const std::int64_t m = std::int64_t{1} << mag;
      a[j] = rng.uniform_int(-m, m);
      a2[j] = rng.uniform_int(-m, m);
      if (j % 7 == 0 && from > to) a[j] = (std::int64_t{1} << (from - to - 1)) * (2 * rng.uniform_int(-20, 20) + 1);
      b[j] = static_cast<std::int16_t>(rng.uniform_int(-32768, 32767));
    }
    const std::int64_t* second = pass % 2 == 0 ? a2.data() : nullptr;
    for (std::size_t j = 0; j < N; ++j) {
      const std::int64_t v = a[j] * (std::int64_t{1} << ka) +
                             (second != nullptr ? a2[j] * (std::int64_t{1} << ka2) : 0) +
                             b[j] * (std::int64_t{1} << kb);
      const std::int16_t q = fw::fx::requantize(v, from, to);
      want[j] = Relu && q < 0 ? std::int16_t{0} : q;
    }
#define REQUANT(ns)                                                                               \
  k::ns::requantize_sums<N, Relu>(a.data(), ka, second, ka2, b.data(), kb, from, to, got.data()); \
  ASSERT_EQ(got, want) << #ns << " N " << N << " pass " << pass << " from " << from << " to " << to;
    EACH_BACKEND(REQUANT)
#undef REQUANT
  }
}

TEST(Kernels, RequantizeSumsAgree) {
  requantize_case<200, true>(31);
  requantize_case<80, false>(32);
  requantize_case<1, false>(33);
  requantize_case<8, true>(34);
  requantize_case<12, false>(35);  // N % 8 != 0: the AVX2 kernel hands it to the scalar one
}

// The layer activations against tanh_q15 / sigmoid_q15 at every int16 input
// and fraction: in place (as the LSTM cell calls them; the AVX2 loop writes
// its last eight values last) at the cell's sizes and short ones, and over all
// inputs at once.
template <std::size_t N>
void activate_case() {
  std::vector<std::int16_t> in(N), v(N);
  const auto check = [&](const char* name, bool sigmoid, int frac) {
    for (std::size_t i = 0; i < N; ++i) {
      const std::int16_t want = sigmoid ? fw::act::sigmoid_q15(in[i], frac) : fw::act::tanh_q15(in[i], frac);
      ASSERT_EQ(v[i], want) << name << (sigmoid ? " sigmoid " : " tanh ") << N << " " << in[i] << " " << frac;
    }
  };
  for (int frac = 0; frac <= 16; ++frac) {
    for (std::int32_t start = -32768; start < 32768; start += static_cast<std::int32_t>(N)) {
      for (std::size_t i = 0; i < N; ++i)
        in[i] = static_cast<std::int16_t>((start + static_cast<std::int32_t>(i) + 32768) % 65536 - 32768);
#define ACTIVATE(ns)                                        \
  v = in;                                                   \
  k::ns::activate_q15<N, false>(v.data(), v.data(), frac);  \
  check(#ns, false, frac);                                  \
  if (frac <= 15) {                                         \
    v = in;                                                 \
    k::ns::activate_q15<N, true>(v.data(), v.data(), frac); \
    check(#ns, true, frac);                                 \
  }
      EACH_BACKEND(ACTIVATE)
#undef ACTIVATE
      if (N > 1000) break;  // one window covers every input
    }
  }
}

TEST(Kernels, ActivationsMatchTheScalarFunctions) {
  activate_case<40>();
  activate_case<20>();
  activate_case<12>();
  activate_case<8>();
  activate_case<5>();
  activate_case<65536 + 5>();  // every input in one call, a tail past the blocks
}

// The fixed LSTM cell update at gates as the activations make them (i, f, o
// in [0, 32767], g in [-32767, 32767]), extreme ones, and any cell state.
template <std::size_t U>
void lstm_update_case(std::uint64_t seed) {
  tools::Rng rng(seed);
  const auto r16 = [&] { return static_cast<std::int16_t>(rng.uniform_int(-32768, 32767)); };
  std::vector<std::int16_t> z(4 * U), c0(U), c_want(U), h_want(U), c(U), h(U);
  for (int pass = 0; pass < 3000; ++pass) {
    const int pre = static_cast<int>(rng.uniform_int(0, 15));
    const int cell = static_cast<int>(rng.uniform_int(0, 15)), hidden = static_cast<int>(rng.uniform_int(0, 15));
    const bool first = pass % 5 == 0;
    for (std::size_t j = 0; j < 4 * U; ++j) {
      const std::int16_t x =
          pass % 7 == 1 ? static_cast<std::int16_t>(rng.uniform_int(0, 1) != 0 ? 32767 : -32768) : r16();
      z[j] = j / U == 2 ? fw::act::tanh_q15(x, pre) : fw::act::sigmoid_q15(x, pre);
    }
    for (auto& v : c0) v = pass % 7 == 2 ? std::int16_t{-32768} : r16();
    c_want = c0;
    k::scalar::lstm_update_q15<U>(z.data(), c_want.data(), h_want.data(), first, cell, hidden);
#define UPDATE(ns)                                                              \
  c = c0;                                                                       \
  k::ns::lstm_update_q15<U>(z.data(), c.data(), h.data(), first, cell, hidden); \
  ASSERT_EQ(c, c_want) << #ns << " U " << U << " pass " << pass;                \
  ASSERT_EQ(h, h_want) << #ns << " U " << U << " pass " << pass;
    EACH_BACKEND(UPDATE)
#undef UPDATE
  }
}

TEST(Kernels, LstmUpdateQ15Agrees) {
  lstm_update_case<arch::kLstmUnits>(41);
  lstm_update_case<8>(42);
  lstm_update_case<4>(43);
}

}  // namespace
