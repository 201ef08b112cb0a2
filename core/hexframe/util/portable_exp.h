// portable_exp(x), portable_log(x): e^x and the natural logarithm, computed
// with +, -, *, / and exact bit operations only, so they give the same bits
// on every IEEE-754 platform and compiler (no FMA contraction: the builds do
// not enable FMA).
//
// Why: glibc picks FMA variants of exp and log on CPUs that have FMA, and
// those differ from its plain ones (musl, the wasm build's C library, is yet
// another implementation) in the last bit for some arguments
// (bench/results/experiments.md has the counts).
// Polish's soft minimum calls them for every frame of every trial step and
// its accept tests see those bits, so native and wasm output agreed only as
// long as no such argument steered a decision (the wasm test pinned glibc's
// plain variants with GLIBC_TUNABLES). These functions make the agreement
// hold by construction, on any C library and CPU.
//
// Method: exp: x = (64 m + j) ln2/64 + r with |r| <= ln2/128 (Cody-Waite
// split of ln2/64), e^x = 2^m 2^(j/64) (1 + (e^r - 1)), 2^(j/64) from a table
// of correctly rounded values, e^r - 1 by its Taylor series to degree 6
// (truncation below 1e-18 relative), 2^m built from bits. log: x = m 2^e
// with m in [sqrt(1/2), sqrt(2)), log m = 2 atanh(s), s = (m - 1)/(m + 1),
// by its odd series to s^21 (|s| < 0.172, truncation below 1e-17), plus
// e ln2 in two parts.
// Accuracy: within 2 ulp of the correctly rounded value over the ranges
// tested (tests/core/util/portable_exp_test.cpp).
// Special values as the C library: exp(-inf) = 0, exp(+inf) = +inf,
// overflow +inf, underflow 0 or a subnormal; log(0) = -inf, log(x < 0) =
// NaN, log(+inf) = +inf; NaN gives NaN. Never throws. Cost: a table lookup
// and about 8 multiply-adds (exp), one division and about 12 multiply-adds
// (log): somewhat dearer than glibc's, a price paid for identical bits.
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

// 2^(j/64) for j = 0..63, each correctly rounded (computed to 60 digits).
constexpr double kExp2Table[64] = {
    0x1.0000000000000p+0, 0x1.02c9a3e778061p+0, 0x1.059b0d3158574p+0,
    0x1.0874518759bc8p+0, 0x1.0b5586cf9890fp+0, 0x1.0e3ec32d3d1a2p+0,
    0x1.11301d0125b51p+0, 0x1.1429aaea92de0p+0, 0x1.172b83c7d517bp+0,
    0x1.1a35beb6fcb75p+0, 0x1.1d4873168b9aap+0, 0x1.2063b88628cd6p+0,
    0x1.2387a6e756238p+0, 0x1.26b4565e27cddp+0, 0x1.29e9df51fdee1p+0,
    0x1.2d285a6e4030bp+0, 0x1.306fe0a31b715p+0, 0x1.33c08b26416ffp+0,
    0x1.371a7373aa9cbp+0, 0x1.3a7db34e59ff7p+0, 0x1.3dea64c123422p+0,
    0x1.4160a21f72e2ap+0, 0x1.44e086061892dp+0, 0x1.486a2b5c13cd0p+0,
    0x1.4bfdad5362a27p+0, 0x1.4f9b2769d2ca7p+0, 0x1.5342b569d4f82p+0,
    0x1.56f4736b527dap+0, 0x1.5ab07dd485429p+0, 0x1.5e76f15ad2148p+0,
    0x1.6247eb03a5585p+0, 0x1.6623882552225p+0, 0x1.6a09e667f3bcdp+0,
    0x1.6dfb23c651a2fp+0, 0x1.71f75e8ec5f74p+0, 0x1.75feb564267c9p+0,
    0x1.7a11473eb0187p+0, 0x1.7e2f336cf4e62p+0, 0x1.82589994cce13p+0,
    0x1.868d99b4492edp+0, 0x1.8ace5422aa0dbp+0, 0x1.8f1ae99157736p+0,
    0x1.93737b0cdc5e5p+0, 0x1.97d829fde4e50p+0, 0x1.9c49182a3f090p+0,
    0x1.a0c667b5de565p+0, 0x1.a5503b23e255dp+0, 0x1.a9e6b5579fdbfp+0,
    0x1.ae89f995ad3adp+0, 0x1.b33a2b84f15fbp+0, 0x1.b7f76f2fb5e47p+0,
    0x1.bcc1e904bc1d2p+0, 0x1.c199bdd85529cp+0, 0x1.c67f12e57d14bp+0,
    0x1.cb720dcef9069p+0, 0x1.d072d4a07897cp+0, 0x1.d5818dcfba487p+0,
    0x1.da9e603db3285p+0, 0x1.dfc97337b9b5fp+0, 0x1.e502ee78b3ff6p+0,
    0x1.ea4afa2a490dap+0, 0x1.efa1bee615a27p+0, 0x1.f50765b6e4540p+0,
    0x1.fa7c1819e90d8p+0,
};
// ln2/64 = kLn2By64Hi + kLn2By64Lo; the high part has its low 20 mantissa
// bits zero, so n * kLn2By64Hi is exact for every |n| < 2^20.
constexpr double kLn2By64Hi = 0x1.62e42fef00000p-7;
constexpr double kLn2By64Lo = 0x1.473de6af278edp-40;

}  // namespace portable_detail

inline double portable_exp(double x) {
  using namespace portable_detail;
  if (std::isnan(x)) return x;
  if (x > 709.782712893384) return std::numeric_limits<double>::infinity();
  if (x < -745.1332191019412) return 0.0;
  // n = round(64 x / ln2), by truncation (64 x / ln2 + 0.5 lies in
  // [-68800, 65537)); x = (64 m + j) ln2/64 + r with |r| <= ln2/128.
  const double t = x * 92.33248261689366 + 0.5;
  int n = static_cast<int>(t);
  if (static_cast<double>(n) > t) --n;
  const double dn = static_cast<double>(n);
  const double r = (x - dn * kLn2By64Hi) - dn * kLn2By64Lo;
  const int j = n & 63;
  const int m = (n - j) / 64;  // exact: n - j is a multiple of 64
  // e^r - 1 to degree 6 (truncation below 1e-18 relative for |r| <= 0.0055).
  const double p =
      r + (r * r) * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0)))));
  const double y = kExp2Table[j] + kExp2Table[j] * p;
  if (m > 1023) return y * pow2(m - 1) * 2.0;
  if (m < -1022) return y * pow2(m + 54) * (1.0 / 18014398509481984.0);  // 2^-54
  return y * pow2(m);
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
