// Fixed-point layer kernels for x86-64-v3 (AVX2), <immintrin.h> only: the
// integers of scalar_fixed.hpp exactly, sixteen terms per VPMADDWD.
#pragma once

#if !defined(__AVX2__)
#error "kernels/avx2_fixed.hpp needs AVX2 (-march=x86-64-v3)"
#endif

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "arcpilot/fw/activation_tables.hpp"
#include "arcpilot/fw/kernels/scalar_fixed.hpp"

namespace arcpilot::fw::kernels::avx2 {

// Unaligned loads and stores of int16/int64 arrays (through void*: these
// intrinsics accept any alignment).
inline __m256i load256(const void* p) { return _mm256_loadu_si256(static_cast<const __m256i*>(p)); }
inline __m128i load128(const void* p) { return _mm_loadu_si128(static_cast<const __m128i*>(p)); }
inline __m128i load64(const void* p) { return _mm_loadl_epi64(static_cast<const __m128i*>(p)); }  // upper half 0
inline void store256(void* p, __m256i v) { _mm256_storeu_si256(static_cast<__m256i*>(p), v); }
inline void store128(void* p, __m128i v) { _mm_storeu_si128(static_cast<__m128i*>(p), v); }
inline void store64(void* p, __m128i v) { _mm_storel_epi64(static_cast<__m128i*>(p), v); }

// matvec_exact: scalar's hi/lo split, sixteen terms per VPMADDWD. Each int32
// lane (and each sum of lanes in hsum4) of a row's accumulator sums a subset
// of that row's hi (or lo) terms, so scalar's bounds hold for every lane.
//
// Chunk c of a row: 16 terms, or the In % 16 (4, 8 or 12) of the last chunk
// with the upper lanes zero (VEX loads of 64 or 128 bits zero the rest).
// Unless Exact (the row is the matrix's last), a 4- or 12-term tail is read
// as 16 terms in one load instead of one or two narrower ones: the terms past
// the row belong to the next row (when they fit in one: 16 - tail <= In) and
// meet x's zero lanes, so they add 0.
template <std::size_t In, bool Exact>
inline __m256i chunk(const std::int16_t* r, std::size_t c) {
  constexpr std::size_t kTail = In % 16;
  constexpr bool kOverRead = !Exact && kTail != 8 && 16 - kTail <= In;
  if (kTail != 0 && c == In / 16 && !kOverRead) {
    const std::int16_t* p = r + 16 * c;
    if constexpr (kTail == 4) return _mm256_zextsi128_si256(load64(p));
    if constexpr (kTail == 8) return _mm256_zextsi128_si256(load128(p));
    return _mm256_inserti128_si256(_mm256_zextsi128_si256(load128(p)), load64(p + 8), 1);
  }
  return load256(r + 16 * c);
}
// {sum(a), sum(b), sum(c), sum(d)}: unpacks rather than VPHADDD (3 uops
// each; the 20-input layers ran about 4 % faster so).
inline __m128i hsum4(__m256i a, __m256i b, __m256i c, __m256i d) {
  const __m256i ab = _mm256_add_epi32(_mm256_unpacklo_epi32(a, b), _mm256_unpackhi_epi32(a, b));
  const __m256i cd = _mm256_add_epi32(_mm256_unpacklo_epi32(c, d), _mm256_unpackhi_epi32(c, d));
  const __m256i s = _mm256_add_epi32(_mm256_unpacklo_epi64(ab, cd), _mm256_unpackhi_epi64(ab, cd));  // abcd | abcd
  return _mm_add_epi32(_mm256_castsi256_si128(s), _mm256_extracti128_si256(s, 1));
}
inline std::int32_t hsum(__m256i a) {
  __m128i s = _mm_add_epi32(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm_cvtsi128_si32(_mm_add_epi32(s, _mm_shuffle_epi32(s, _MM_SHUFFLE(2, 3, 0, 1))));
}
// y[0..3] = 256 * h + l in int64 (VPMOVSXDQ).
inline void store_combined(__m128i h, __m128i l, std::int64_t* y) {
  store256(y, _mm256_add_epi64(_mm256_slli_epi64(_mm256_cvtepi32_epi64(h), 8), _mm256_cvtepi32_epi64(l)));
}
// Rows r[0 .. 4 * In) into y[0..3]; Exact when the block holds the matrix's last row.
template <std::size_t In, bool Exact>
inline void block4(const std::int16_t* r, const __m256i* xh, const __m256i* xl, std::int64_t* y) {
  __m256i h0 = _mm256_setzero_si256(), h1 = h0, h2 = h0, h3 = h0, l0 = h0, l1 = h0, l2 = h0, l3 = h0;
#pragma GCC unroll 13
  for (std::size_t c = 0; c < (In + 15) / 16; ++c) {
    __m256i w0 = chunk<In, false>(r, c), w1 = chunk<In, false>(r + In, c);
    __m256i w2 = chunk<In, false>(r + 2 * In, c), w3 = chunk<In, Exact>(r + 3 * In, c);
    // Keeps each chunk in a register: GCC would fold it into both VPMADDWDs as a
    // memory operand, loading it twice (10 loads per 8 VPMADDWD instead of 6;
    // the 200x200 layer ran about 20 % slower so).
    __asm__("" : "+x"(w0), "+x"(w1), "+x"(w2), "+x"(w3));
    h0 = _mm256_add_epi32(h0, _mm256_madd_epi16(w0, xh[c]));
    l0 = _mm256_add_epi32(l0, _mm256_madd_epi16(w0, xl[c]));
    h1 = _mm256_add_epi32(h1, _mm256_madd_epi16(w1, xh[c]));
    l1 = _mm256_add_epi32(l1, _mm256_madd_epi16(w1, xl[c]));
    h2 = _mm256_add_epi32(h2, _mm256_madd_epi16(w2, xh[c]));
    l2 = _mm256_add_epi32(l2, _mm256_madd_epi16(w2, xl[c]));
    h3 = _mm256_add_epi32(h3, _mm256_madd_epi16(w3, xh[c]));
    l3 = _mm256_add_epi32(l3, _mm256_madd_epi16(w3, xl[c]));
    // The sums chunk by chunk: the intrinsics add as unsigned, which lets GCC 12
    // reassociate the unrolled chain into a tree that spills (+40 %
    // instructions on the 200x200 layer).
    __asm__("" : "+x"(h0), "+x"(h1), "+x"(h2), "+x"(h3), "+x"(l0), "+x"(l1), "+x"(l2), "+x"(l3));
  }
  store_combined(hsum4(h0, h1, h2, h3), hsum4(l0, l1, l2, l3), y);
}

template <std::size_t In, std::size_t Out>
void matvec_exact(const std::int16_t* __restrict w, const std::int16_t* __restrict x, std::int64_t* __restrict y) {
  static_assert(In <= 256, "int32 headroom of the split sums");
  static_assert(In % 4 == 0, "rows are read in chunks of 16, 8 and 4 terms");
  constexpr std::size_t kChunks = (In + 15) / 16;
  __m256i xh[kChunks], xl[kChunks];
  for (std::size_t c = 0; c < kChunks; ++c) {
    const __m256i v = chunk<In, true>(x, c);
    xh[c] = _mm256_srai_epi16(v, 8);
    xl[c] = _mm256_and_si256(v, _mm256_set1_epi16(0xFF));
  }
  constexpr std::size_t kBlocked = Out / 4 * 4;
  // The matrix's last row sits in the last block when Out % 4 == 0, else in the single rows.
  constexpr bool kLastInBlock = kBlocked == Out && Out >= 4;
  constexpr std::size_t kFollowed = kLastInBlock ? Out - 4 : kBlocked;  // blocks with a row after them
  for (std::size_t j = 0; j < kFollowed; j += 4) block4<In, false>(w + j * In, xh, xl, y + j);
  if constexpr (kLastInBlock) block4<In, true>(w + kFollowed * In, xh, xl, y + kFollowed);
  for (std::size_t j = kBlocked; j < Out; ++j) {
    const std::int16_t* r = w + j * In;
    __m256i h = _mm256_setzero_si256(), l = h;
    for (std::size_t c = 0; c < kChunks; ++c) {
      const __m256i wv = chunk<In, true>(r, c);
      h = _mm256_add_epi32(h, _mm256_madd_epi16(wv, xh[c]));
      l = _mm256_add_epi32(l, _mm256_madd_epi16(wv, xl[c]));
    }
    y[j] = std::int64_t{hsum(h)} * 256 + hsum(l);
  }
}

// v >> r, arithmetic, 1 <= r <= 63 (AVX2 has no 64-bit arithmetic shift): with
// u = v + 2^63 (the sign bit flipped), floor(v / 2^r) = (u >> r) - 2^(63 - r).
inline __m256i sra64(__m256i v, __m128i r) {
  const __m256i sign = _mm256_set1_epi64x(INT64_MIN);
  return _mm256_sub_epi64(_mm256_srl_epi64(_mm256_xor_si256(v, sign), r), _mm256_srl_epi64(sign, r));
}
// Eight int64 to int16, saturating: a value outside int32 (high dword not the
// low dword's sign) becomes INT32_MIN or INT32_MAX by its sign, then PACKSSDW.
// VSHUFPS gathers the dwords in lane order, so the packed words need one VPERMD.
inline __m128i sat16x8(__m256i s0, __m256i s1) {
  const __m256 x0 = _mm256_castsi256_ps(s0), x1 = _mm256_castsi256_ps(s1);
  const __m256i lo = _mm256_castps_si256(_mm256_shuffle_ps(x0, x1, 0x88));  // values 0 1 4 5 | 2 3 6 7
  const __m256i hi = _mm256_castps_si256(_mm256_shuffle_ps(x0, x1, 0xDD));
  const __m256i fits = _mm256_cmpeq_epi32(hi, _mm256_srai_epi32(lo, 31));
  const __m256i sat = _mm256_xor_si256(_mm256_srai_epi32(hi, 31), _mm256_set1_epi32(0x7FFFFFFF));
  const __m256i r = _mm256_blendv_epi8(sat, lo, fits);
  const __m256i p = _mm256_packs_epi32(r, r);  // dwords: 01 45 01 45 | 23 67 23 67
  return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(p, _mm256_setr_epi32(0, 4, 1, 5, 0, 4, 1, 5)));
}

// scalar::requantize_sums eight values at a time.
template <std::size_t N, bool Relu>
void requantize_sums(const std::int64_t* a, int ka, const std::int64_t* a2, int ka2, const std::int16_t* b, int kb,
                     int from_frac, int to_frac, std::int16_t* y) {
  const int right = from_frac - to_frac;
  if (right < 1 || right > 62 || N % 8 != 0) {
    scalar::requantize_sums<N, Relu>(a, ka, a2, ka2, b, kb, from_frac, to_frac, y);
    return;
  }
  const __m128i sa = _mm_cvtsi32_si128(ka), sa2 = _mm_cvtsi32_si128(ka2), sb = _mm_cvtsi32_si128(kb);
  const __m128i sr = _mm_cvtsi32_si128(right);
  const __m256i half = _mm256_set1_epi64x(std::int64_t{1} << (right - 1));
  for (std::size_t j = 0; j < N; j += 8) {
    __m256i s0 = _mm256_sll_epi64(load256(a + j), sa), s1 = _mm256_sll_epi64(load256(a + j + 4), sa);
    if (a2 != nullptr) {
      s0 = _mm256_add_epi64(s0, _mm256_sll_epi64(load256(a2 + j), sa2));
      s1 = _mm256_add_epi64(s1, _mm256_sll_epi64(load256(a2 + j + 4), sa2));
    }
    s0 = _mm256_add_epi64(s0, _mm256_sll_epi64(_mm256_cvtepi16_epi64(load64(b + j)), sb));
    s1 = _mm256_add_epi64(s1, _mm256_sll_epi64(_mm256_cvtepi16_epi64(load64(b + j + 4)), sb));
    __m128i r = sat16x8(sra64(_mm256_add_epi64(s0, half), sr), sra64(_mm256_add_epi64(s1, half), sr));
    if (Relu) r = _mm_max_epi16(r, _mm_setzero_si128());
    store128(y + j, r);
  }
}

// act::tanh_q15 (or sigmoid_q15) of eight values, the scalar steps in 32-bit
// lanes. One VPGATHERDD reads both table entries of a lane: the dword at
// kTanhQ15 + idx is kTanhQ15[idx] (low half) and kTanhQ15[idx + 1] (high
// half, idx + 1 <= 1025), both in [0, 32767]. PACKSSDW is sigmoid's cap at 32767.
template <bool Sigmoid>
inline __m128i activate8(__m128i x, __m128i sh, __m256i lim) {
  const __m256i xi = _mm256_cvtepi16_epi32(x);
  const __m256i sign = _mm256_srai_epi32(xi, 31);
  const __m256i ax = _mm256_min_epi32(_mm256_sub_epi32(_mm256_xor_si256(xi, sign), sign), lim);
  const __m256i pos = _mm256_sll_epi32(ax, sh);  // <= 2^26
  const __m256i idx = _mm256_srli_epi32(pos, 16), f = _mm256_and_si256(pos, _mm256_set1_epi32(0xFFFF));
  const __m256i g = _mm256_i32gather_epi32(static_cast<const int*>(static_cast<const void*>(act::kTanhQ15)), idx, 2);
  const __m256i lo = _mm256_and_si256(g, _mm256_set1_epi32(0xFFFF)), hi = _mm256_srli_epi32(g, 16);
  const __m256i d = _mm256_mullo_epi32(_mm256_sub_epi32(hi, lo), f);  // < 2^24
  __m256i t = _mm256_add_epi32(lo, _mm256_srai_epi32(_mm256_add_epi32(d, _mm256_set1_epi32(0x8000)), 16));
  t = _mm256_sub_epi32(_mm256_xor_si256(t, sign), sign);
  if (Sigmoid) t = _mm256_srai_epi32(_mm256_add_epi32(t, _mm256_set1_epi32(32768 + 1)), 1);
  const __m256i p = _mm256_packs_epi32(t, t);  // dwords 0 1 0 1 | 2 3 2 3
  return _mm256_castsi256_si128(_mm256_permute4x64_epi64(p, _MM_SHUFFLE(0, 0, 2, 0)));
}
// The layer loop, out of line: inlined into the LSTM cell it raised register
// pressure there until GCC's VMOVQ zero-extensions came out in the
// register-to-register 66 0F D6 form, which valgrind 3.19 cannot decode (no
// callgrind counts). A call per layer costs a few instructions. N >= 8: the
// last eight (when N % 8 != 0) are read first and written last, so in place
// they see the inputs too; below eight, the scalar loop.
template <std::size_t N, bool Sigmoid>
[[gnu::noinline]] void activate_q15(const std::int16_t* in, std::int16_t* out, int frac) {
  if constexpr (N < 8) {
    scalar::activate_q15<N, Sigmoid>(in, out, frac);
  } else {
    const int f_tab = Sigmoid ? frac + 1 : frac;
    const __m128i sh = _mm_cvtsi32_si128(act::kTanhStepLog2 + 16 - f_tab);
    const __m256i lim = _mm256_set1_epi32(std::int32_t{1} << (3 + f_tab));
    const __m128i last = load128(in + N - 8);
    for (std::size_t i = 0; i + 8 <= N; i += 8) store128(out + i, activate8<Sigmoid>(load128(in + i), sh, lim));
    if constexpr (N % 8 != 0) store128(out + N - 8, activate8<Sigmoid>(last, sh, lim));
  }
}

// scalar::lstm_update_q15, four units at a time in int32 (128-bit lanes).
// With k = 15 - cell, c = sat16(floor((f*c * 2^k + i*g + 2^(14+k)) / 2^(15+k)))
// = sat16(floor((f*c + floor(i*g / 2^k) + 2^14) / 2^15)) (nested floors; the
// dropped terms are multiples of 2^k). The gates bound the terms: i, f, o are
// sigmoids in [1, 32767], g and tanh(c) in [-32767, 32767], c any int16, so
// |f*c| <= 32767 * 32768, |i*g| <= 32767^2 and the sum plus 2^14 stays below
// 2^31; |o * tanh(c)| + 2^(29 - hidden) < 2^30 + 2^29. PACKSSDW is sat16.
template <std::size_t U>
void lstm_update_q15(const std::int16_t* z, std::int16_t* c, std::int16_t* h, bool first, int cell, int hidden) {
  static_assert(U % 4 == 0);
  // a[k] * b[k] as int32 for the four low lanes: PMADDWD of (a, 0) and (b, 0) pairs.
  const auto mul4 = [](const std::int16_t* a, const std::int16_t* b) {
    const __m128i zero = _mm_setzero_si128();
    return _mm_madd_epi16(_mm_unpacklo_epi16(load64(a), zero), _mm_unpacklo_epi16(load64(b), zero));
  };
  const auto store4 = [](std::int16_t* p, __m128i v) { store64(p, _mm_packs_epi32(v, v)); };
  const __m128i k = _mm_cvtsi32_si128(15 - cell);
  const __m128i round = _mm_set1_epi32(1 << 14);
  for (std::size_t j = 0; j < U; j += 4) {
    const __m128i fc = first ? _mm_setzero_si128() : mul4(z + U + j, c + j);
    const __m128i ig = _mm_sra_epi32(mul4(z + j, z + 2 * U + j), k);
    store4(c + j, _mm_srai_epi32(_mm_add_epi32(_mm_add_epi32(fc, ig), round), 15));
  }
  alignas(16) std::int16_t tc[U];
  activate_q15<U, false>(c, tc, cell);
  const __m128i r = _mm_cvtsi32_si128(30 - hidden);
  const __m128i half = _mm_set1_epi32(std::int32_t{1} << (29 - hidden));
  for (std::size_t j = 0; j < U; j += 4)
    store4(h + j, _mm_sra_epi32(_mm_add_epi32(mul4(z + 3 * U + j, tc + j), half), r));
}

}  // namespace arcpilot::fw::kernels::avx2
