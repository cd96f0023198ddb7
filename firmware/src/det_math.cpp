#include "arcpilot/fw/det_math.hpp"

#include <cmath>

namespace arcpilot::fw::det {
namespace {

// pi / 2 in three parts (Cody-Waite): the first two have few enough bits that
// k * part is exact for |k| < 2^8, so the reduction keeps its precision.
constexpr float kPio2Hi = 1.5703125f;
constexpr float kPio2Mid = 4.83751296997070312e-4f;
constexpr float kPio2Lo = 7.54978995489188216e-8f;
constexpr float kTwoOverPi = 0.636619772367581343f;
constexpr float kPi = 3.14159265358979324f;
constexpr float kPio2 = 1.57079632679489662f;
constexpr float kPio6 = 0.523598775598298873f;
constexpr float kSqrt3 = 1.73205080756887729f;
constexpr float kTanPio12 = 0.267949192431122706f;

// Taylor series on |r| <= pi / 4: the first omitted terms are below 1e-11.
float sin_poly(float r) {
  const float z = r * r;
  return r + r * z * (-1.0f / 6 + z * (1.0f / 120 + z * (-1.0f / 5040 + z * (1.0f / 362880 + z * (-1.0f / 39916800)))));
}
float cos_poly(float r) {
  const float z = r * r;
  return 1.0f +
         z * (-0.5f + z * (1.0f / 24 + z * (-1.0f / 720 + z * (1.0f / 40320 + z * (-1.0f / 3628800 + z / 479001600)))));
}

// x = k pi / 2 + r, |r| <= pi / 4 (a little more for huge x, where the result is
// still finite and bounded).
float reduce(float x, int& quadrant) {
  const float kf = std::nearbyint(x * kTwoOverPi);
  quadrant = static_cast<int>(kf) & 3;
  return ((x - kf * kPio2Hi) - kf * kPio2Mid) - kf * kPio2Lo;
}

// Taylor series of atan on |t| <= tan(pi / 12): the first omitted term is below 1e-10.
float atan_poly(float t) {
  const float z = t * t;
  return t + t * z *
                 (-1.0f / 3 +
                  z * (1.0f / 5 + z * (-1.0f / 7 + z * (1.0f / 9 + z * (-1.0f / 11 + z * (1.0f / 13 - z / 15))))));
}

}  // namespace

float sin(float x) {
  if (!std::isfinite(x)) return x - x;  // NaN
  int q = 0;
  const float r = reduce(x, q);
  switch (q) {
    case 0: return sin_poly(r);
    case 1: return cos_poly(r);
    case 2: return -sin_poly(r);
    default: return -cos_poly(r);
  }
}

float cos(float x) {
  if (!std::isfinite(x)) return x - x;
  int q = 0;
  const float r = reduce(x, q);
  switch (q) {
    case 0: return cos_poly(r);
    case 1: return -sin_poly(r);
    case 2: return -cos_poly(r);
    default: return sin_poly(r);
  }
}

float tan(float x) { return sin(x) / cos(x); }

float atan(float t) {
  if (std::isnan(t)) return t;
  const bool neg = t < 0.0f;
  float a = neg ? -t : t;
  float base = 0.0f;
  if (a > 1.0f) {  // atan t = pi / 2 - atan(1 / t)
    a = 1.0f / a;
    base = kPio2;
  }
  float off = 0.0f;
  if (a > kTanPio12) {  // atan a = pi / 6 + atan((a sqrt 3 - 1) / (sqrt 3 + a))
    a = (a * kSqrt3 - 1.0f) / (kSqrt3 + a);
    off = kPio6;
  }
  float r = off + atan_poly(a);
  if (base != 0.0f) r = base - r;
  return neg ? -r : r;
}

float atan2(float y, float x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  if (x == 0.0f && y == 0.0f) return 0.0f;
  if (std::fabs(x) >= std::fabs(y)) {
    const float a = atan(y / x);
    if (x > 0.0f) return a;
    return y >= 0.0f ? a + kPi : a - kPi;
  }
  const float a = atan(x / y);
  return y > 0.0f ? kPio2 - a : -kPio2 - a;
}

float asin(float x) {
  if (std::isnan(x)) return x;
  const float c = x < -1.0f ? -1.0f : (x > 1.0f ? 1.0f : x);
  return atan2(c, std::sqrt((1.0f - c) * (1.0f + c)));
}

}  // namespace arcpilot::fw::det
