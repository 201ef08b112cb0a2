// portable_cbrt(x): the real cube root of x, computed with +, -, *, / and
// exact bit operations only, so it gives the same bits on every IEEE-754
// platform and compiler (no FMA contraction: the builds do not enable FMA).
//
// Why: std::cbrt is the C library's, and glibc's and musl's (the wasm build)
// differ in the last bit for a large share of inputs. The untangle barrier
// calls it for every frame, and a
// last-bit difference there grew into different untangle iteration counts
// between the native and the wasm build (issue 5: the same output bitwise).
//
// Input: any double. Output: cbrt(x) within 1 ulp of the correctly rounded
// cube root; +-0, +-inf and NaN are returned as given.
// Never throws. Cost: three divisions, about as fast as glibc's cbrt.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace hexframe {

inline double portable_cbrt(double x) {
  if (x == 0.0 || !std::isfinite(x)) return x;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, 8);
  const bool negative = (bits >> 63) != 0;
  bits &= 0x7fffffffffffffffull;
  int e = static_cast<int>(bits >> 52);
  if (e == 0) {  // subnormal: scale by 2^54 (exact) to get a normal number
    double a = 0;
    std::memcpy(&a, &bits, 8);
    a *= 18014398509481984.0;
    std::memcpy(&bits, &a, 8);
    e = static_cast<int>(bits >> 52) - 54;
  }
  // |x| = m 2^e with m in [1, 8) and e a multiple of 3.
  e -= 1023;
  int r = e % 3;
  if (r < 0) r += 3;
  e -= r;
  const std::uint64_t m_bits =
      (bits & 0x000fffffffffffffull) | (static_cast<std::uint64_t>(1023 + r) << 52);
  double m = 0;
  std::memcpy(&m, &m_bits, 8);
  // Quadratic first guess of m^(1/3) (within 3.7% on [1, 8)), two Halley
  // steps (cubic convergence: 4e-2 -> 1e-5 -> 1e-14), one Newton step.
  double y = 0.80160898 + m * (0.24782041 - m * 0.0127292);
  for (int it = 0; it < 2; ++it) {
    const double y3 = y * y * y;
    y = y * (y3 + 2.0 * m) / (2.0 * y3 + m);
  }
  y -= (y * y * y - m) / (3.0 * y * y);
  // Times 2^(e / 3), exactly (e / 3 is in [-359, 341]).
  const std::uint64_t scale_bits = static_cast<std::uint64_t>(1023 + e / 3) << 52;
  double scale = 0;
  std::memcpy(&scale, &scale_bits, 8);
  const double root = y * scale;
  return negative ? -root : root;
}

}  // namespace hexframe
