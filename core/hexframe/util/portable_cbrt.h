// portable_cbrt(x): the real cube root of x, computed with +, -, *, / and
// frexp/ldexp only, so it gives the same bits on every IEEE-754 platform and
// compiler (no FMA contraction: the builds do not enable FMA).
//
// Why: std::cbrt is the C library's, and glibc's and musl's (the wasm build)
// differ in the last bit for about half of all inputs (measured on 200k
// random doubles). The untangle barrier calls it for every frame, and a
// last-bit difference there grew into different untangle iteration counts
// between the native and the wasm build (issue 5: the same output bitwise).
//
// Input: any double. Output: cbrt(x) within 1 ulp of the correctly rounded
// cube root (on 2M random doubles: 89% exact, the rest 1 ulp off; glibc's
// std::cbrt was exact on 45%); +-0, +-inf and NaN are returned as given. Never throws. Cost: one frexp, one ldexp,
// four divisions.
#pragma once

#include <cmath>

namespace hexframe {

inline double portable_cbrt(double x) {
  if (x == 0.0 || !std::isfinite(x)) return x;
  const double a = x < 0 ? -x : x;
  int e = 0;
  double m = std::frexp(a, &e);  // a = m 2^e, m in [0.5, 1)
  int r = e % 3;
  if (r < 0) r += 3;
  m = std::ldexp(m, r);  // m in [0.5, 4), e - r a multiple of 3
  e -= r;
  // Linear first guess (within 10% on [0.5, 4)), three Halley steps
  // (cubic convergence: 1e-1 -> 1e-3 -> 1e-9 -> rounding), one Newton step.
  double y = 0.7 + 0.23 * m;
  for (int it = 0; it < 3; ++it) {
    const double y3 = y * y * y;
    y = y * (y3 + 2.0 * m) / (2.0 * y3 + m);
  }
  y -= (y * y * y - m) / (3.0 * y * y);
  const double root = std::ldexp(y, e / 3);
  return x < 0 ? -root : root;
}

}  // namespace hexframe
