#pragma once
// Elementary functions computed the same on every platform. The C and C++ libraries' sin, cos, exp,
// atan2... are not correctly rounded and differ in the last bits between glibc, MinGW's UCRT and
// Apple's libm, which would make a texture depend on the platform it was made on (an angle one bit
// off picks another copy, and everything after differs). These use only +, -, *, /, sqrt and exact
// scaling, which IEEE 754 defines bit for bit, so every build gives the same results
// (tests/cpp/test_fingerprints.cpp checks it). Accuracy: within a few units in the last place for the
// arguments the core uses (|x| < 1e5 for sin and cos).
#include <array>
#include <cmath>

namespace surfsynth::pmath {

inline constexpr double kPi = 3.141592653589793;

namespace detail {
// pi/2 and ln 2 as a 33-bit head (k * head is exact for the k used) and the rest.
inline constexpr double kHalfPiHead = 0x1.921fb544p+0, kHalfPiTail = 6.077100506506192e-11;
inline constexpr double kLn2Head = 0x1.62e42fefp-1, kLn2Tail = 7.440617110012397e-11;

// 1/n! for n = 0..17, each rounded once (n! itself is exact in a double), at compile time.
inline constexpr std::array<double, 18> kInverseFactorial = [] {
  std::array<double, 18> inverse{};
  double factorial = 1;
  for (int n = 0; n < 18; ++n) {
    factorial *= n > 1 ? n : 1;
    inverse[n] = 1.0 / factorial;
  }
  return inverse;
}();
// The Taylor terms of sin (odd n) or cos (even n) from 1/lowest! to 1/highest!, in Horner form in r^2:
// sum over n of (-1)^(n/2) r2^((n - lowest)/2) / n!. The first omitted term is below 1e-18 here.
inline double alternating_series(double r2, int lowest, int highest) {
  auto term = [](int n) { return (n / 2) % 2 ? -kInverseFactorial[n] : kInverseFactorial[n]; };
  double p = term(highest);
  for (int n = highest - 2; n >= lowest; n -= 2) p = p * r2 + term(n);
  return p;
}
inline double sin_reduced(double r) {  // |r| <= pi/4
  const double r2 = r * r;
  return r + r * r2 * alternating_series(r2, 3, 17);
}
inline double cos_reduced(double r) {  // |r| <= pi/4
  const double r2 = r * r;
  return 1.0 + r2 * alternating_series(r2, 2, 16);
}
// The quadrant k and the remainder r of x = k pi/2 + r.
inline double reduce_half_pi(double x, long long& k) {
  const double n = std::nearbyint(x * (2.0 / kPi));
  k = static_cast<long long>(n);
  return (x - n * kHalfPiHead) - n * kHalfPiTail;
}
inline double atan_unit(double t) {  // 0 <= t <= 1
  // Two half-angle steps, atan t = 2 atan(t / (1 + sqrt(1 + t^2))), bring t below tan(pi/16).
  t = t / (1.0 + std::sqrt(1.0 + t * t));
  t = t / (1.0 + std::sqrt(1.0 + t * t));
  const double t2 = t * t;
  double p = 1.0 / 25.0;
  for (int n = 23; n >= 3; n -= 2) p = p * -t2 + 1.0 / n;  // alternating odd terms, 1/3 .. 1/25
  return 4.0 * (t - t * t2 * p);
}
}  // namespace detail

inline double sin(double x) {
  long long k = 0;
  const double r = detail::reduce_half_pi(x, k);
  switch (k & 3) {
    case 0: return detail::sin_reduced(r);
    case 1: return detail::cos_reduced(r);
    case 2: return -detail::sin_reduced(r);
    default: return -detail::cos_reduced(r);
  }
}

inline double cos(double x) {
  long long k = 0;
  const double r = detail::reduce_half_pi(x, k);
  switch (k & 3) {
    case 0: return detail::cos_reduced(r);
    case 1: return -detail::sin_reduced(r);
    case 2: return -detail::cos_reduced(r);
    default: return detail::sin_reduced(r);
  }
}

// The angle of (x, y) in [-pi, pi], as std::atan2 for finite arguments (atan2(0, 0) = 0).
inline double atan2(double y, double x) {
  const double ax = std::fabs(x), ay = std::fabs(y);
  double a;
  if (ax == 0 && ay == 0) a = 0;
  else if (ay <= ax) a = detail::atan_unit(ay / ax);
  else a = kPi / 2 - detail::atan_unit(ax / ay);
  if (std::signbit(x)) a = kPi - a;
  return std::copysign(a, y);
}

// acos of x in [-1, 1] (clamped).
inline double acos(double x) {
  x = std::fmax(-1.0, std::fmin(1.0, x));
  return atan2(std::sqrt((1.0 - x) * (1.0 + x)), x);
}

inline double exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.0) return HUGE_VAL;
  if (x < -745.0) return 0.0;
  const double n = std::nearbyint(x * (1.0 / 0.6931471805599453));
  const double r = (x - n * detail::kLn2Head) - n * detail::kLn2Tail;  // |r| <= ln2 / 2
  double p = detail::kInverseFactorial[15];  // the Taylor series to r^15 / 15!, in Horner form
  for (int n = 14; n >= 0; --n) p = p * r + detail::kInverseFactorial[n];
  return std::ldexp(p, static_cast<int>(n));
}

// Natural logarithm of x > 0 (NaN for x < 0, -inf at 0).
inline double log(double x) {
  if (!(x > 0)) return x == 0 ? -HUGE_VAL : std::nan("");
  if (std::isinf(x)) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // x = m 2^e, m in [0.5, 1)
  if (m < 0.7071067811865476) {
    m *= 2;
    --e;
  }
  // log m = 2 atanh s, s = (m - 1) / (m + 1), |s| < 0.172.
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  double p = 1.0 / 23.0;
  for (int n = 21; n >= 3; n -= 2) p = p * s2 + 1.0 / n;
  const double log_m = 2.0 * (s + s * s2 * p);
  return e * detail::kLn2Head + (e * detail::kLn2Tail + log_m);
}

// x^y for x > 0 (and 0^y = 0 for y > 0, x^0 = 1).
inline double pow(double x, double y) {
  if (y == 0) return 1.0;
  if (x == 0) return y > 0 ? 0.0 : HUGE_VAL;
  return exp(y * log(x));
}

inline double hypot(double a, double b) { return std::sqrt(a * a + b * b); }

}  // namespace surfsynth::pmath
