// portable_exp(x), portable_log(x): e^x and the natural logarithm, computed
// with +, -, *, / and exact bit operations only, so they give the same bits
// on every IEEE-754 platform and compiler (no FMA contraction: the builds do
// not enable FMA).
//
// Why: glibc picks FMA variants of exp and log on CPUs that have FMA, and
// those differ from its plain ones (musl, the wasm build's C library, is yet
// another implementation) in the last bit for some arguments: measured here,
// 13,948 of 20M exp values on [-80, 0] and 344 of 20M log values on [1, 50].
// Polish's soft minimum calls them for every frame of every trial step and
// its accept tests see those bits, so native and wasm output agreed only as
// long as no such argument steered a decision (the wasm test pinned glibc's
// plain variants with GLIBC_TUNABLES). These functions make the agreement
// hold by construction, on any C library and CPU.
//
// Method: exp: x = k ln2 + r with |r| <= ln2/2 (Cody-Waite split of ln2),
// e^r by its Taylor series to degree 13 (truncation below 1e-17 relative;
// Estrin's scheme), times 2^k built from bits. log: x = m 2^e with m in
// [sqrt(1/2), sqrt(2)), log m = 2 atanh(s), s = (m - 1)/(m + 1), by its odd
// series to s^21 (|s| < 0.172, truncation below 1e-17), plus e ln2 in two
// parts.
// Accuracy: within 2 ulp of the correctly rounded value over the ranges
// tested (tests/core/util/portable_exp_test.cpp); on 1M random arguments in
// polish's ranges, exp on [-80, 0] 89% and log on [1, 50] 95% exact.
// Special values as the C library: exp(-inf) = 0, exp(+inf) = +inf,
// overflow +inf, underflow 0 or a subnormal; log(0) = -inf, log(x < 0) =
// NaN, log(+inf) = +inf; NaN gives NaN. Never throws. Cost: about 15
// multiply-adds (exp), one division and about 12 multiply-adds (log); polish
// ran about 5% more instructions than with glibc's (callgrind, a 19k-hex
// Gmsh mesh).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace hexframe {

namespace portable_detail {

// ln2 = kLn2Hi + kLn2Lo; kLn2Hi has its low 32 mantissa bits zero, so
// k * kLn2Hi is exact for every |k| < 2^20 (fdlibm's split).
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;

// 2^k for -1022 <= k <= 1023, exactly.
inline double pow2(int k) {
  const std::uint64_t bits = static_cast<std::uint64_t>(k + 1023) << 52;
  double d = 0;
  std::memcpy(&d, &bits, 8);
  return d;
}

}  // namespace portable_detail

inline double portable_exp(double x) {
  using namespace portable_detail;
  if (std::isnan(x)) return x;
  if (x > 709.782712893384) return std::numeric_limits<double>::infinity();
  if (x < -745.1332191019412) return 0.0;
  // k = round(x / ln2), by truncation (x / ln2 + 0.5 lies in [-1075, 1025)).
  const double t = x * 1.4426950408889634 + 0.5;
  int ki = static_cast<int>(t);
  if (static_cast<double>(ki) > t) --ki;
  const double k = static_cast<double>(ki);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  // Taylor series of e^r to degree 13, by Estrin's scheme (short dependency
  // chains: the calls of a soft minimum overlap).
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const double a1 = 0.5 + r * (1.0 / 6.0);
  const double a2 = 1.0 / 24.0 + r * (1.0 / 120.0), a3 = 1.0 / 720.0 + r * (1.0 / 5040.0);
  const double a4 = 1.0 / 40320.0 + r * (1.0 / 362880.0), a5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0);
  const double a6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0);
  const double b0 = r + r2 * a1, b1 = a2 + r2 * a3, b2 = a4 + r2 * a5;
  // The leading 1 last: e^r - 1 keeps its low bits until then.
  const double p = 1.0 + ((b0 + r4 * b1) + r8 * (b2 + r4 * a6));
  if (ki > 1023) return p * pow2(ki - 1) * 2.0;
  if (ki < -1022) return p * pow2(ki + 54) * (1.0 / 18014398509481984.0);  // 2^-54
  return p * pow2(ki);
}

inline double portable_log(double x) {
  using namespace portable_detail;
  if (std::isnan(x) || x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (std::isinf(x)) return x;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, 8);
  int e = static_cast<int>(bits >> 52);
  if (e == 0) {  // subnormal: scale by 2^54 (exact) to get a normal number
    double a = x * 18014398509481984.0;
    std::memcpy(&bits, &a, 8);
    e = static_cast<int>(bits >> 52) - 54;
  }
  e -= 1023;
  // m in [1, 2), then in [sqrt(1/2), sqrt(2)) by moving one factor 2 into e.
  bits = (bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull;
  double m = 0;
  std::memcpy(&m, &bits, 8);
  if (m > 1.4142135623730951) {
    m *= 0.5;
    ++e;
  }
  const double f = m - 1.0;  // exact (Sterbenz)
  const double s = f / (2.0 + f);
  const double s2 = s * s;
  // 2 atanh(s) = 2 s (1 + s^2/3 + s^4/5 + ... + s^20/21), Horner in s^2.
  double p = 1.0 / 21.0;
  p = p * s2 + 1.0 / 19.0;
  p = p * s2 + 1.0 / 17.0;
  p = p * s2 + 1.0 / 15.0;
  p = p * s2 + 1.0 / 13.0;
  p = p * s2 + 1.0 / 11.0;
  p = p * s2 + 1.0 / 9.0;
  p = p * s2 + 1.0 / 7.0;
  p = p * s2 + 1.0 / 5.0;
  p = p * s2 + 1.0 / 3.0;
  const double log_m = 2.0 * s + 2.0 * s * (s2 * p);
  const double de = static_cast<double>(e);
  return de * kLn2Hi + (de * kLn2Lo + log_m);
}

}  // namespace hexframe
