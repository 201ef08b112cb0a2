// untangle_barrier: the untangler's per-frame energy and its derivatives.
//
// For a frame J (3x3, normalized by the hex's target edge length):
//   f(J) = tr(J^T J) / chi(det J)^(2/3) + lambda (det^2 J + 1) / chi(det J)
//   chi(D) = (D + sqrt(eps^2 + D^2)) / 2
// (Garanzha, Kaporin, Kudryavtseva, Protais, Ray, Sokolov 2021), finite for
// inverted frames while eps > 0. With t = tr(J^T J) and d = det J,
//   df/dJ = phi b + s1 a,   a = cof(J) = d det/dJ,  b = 2 J = d t/dJ,
// phi = chi^(-2/3), s1 = t phi' + lambda psi', psi = (d^2 + 1) / chi, the
// primes being derivatives in d. The second derivative is
//   2 phi I + phi' (a b^T + b a^T) + s2 a a^T + s1 d^2det/dJ^2,
// s2 = t phi'' + lambda psi''. The per-vertex solver needs no last term
// (det is affine in one corner); the global solver drops it.
// Pure functions, same bits on every platform (util/portable_cbrt.h).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "hexframe/util/portable_cbrt.h"

namespace hexframe {

// chi(D, eps) and its first two derivatives in D, without cancellation.
struct Chi {
  double c, c1, c2;
};
inline Chi chi_of(double d, double eps) {
  const double r = std::sqrt(eps * eps + d * d);
  const double r_minus_d = d >= 0 ? eps * eps / (r + d) : r - d;
  const double c = d >= 0 ? 0.5 * (d + r) : eps * eps / (2.0 * r_minus_d);
  return {c, c / r, c * r_minus_d / (r * r * r)};
}

// chi(D, eps) alone, the same bits as chi_of(d, eps).c.
inline double chi_value(double d, double eps) {
  const double r = std::sqrt(eps * eps + d * d);
  return d >= 0 ? 0.5 * (d + r) : eps * eps / (2.0 * (r - d));
}

// f(J) from t = tr(J^T J) and d = det J.
inline double barrier_value(double t, double d, double eps, double lambda) {
  const double c = chi_value(d, eps);
  return t / portable_cbrt(c * c) + lambda * (d * d + 1.0) / c;
}

// f and the scalar factors of its derivatives (see the header comment).
struct BarrierTerms {
  double f;    // the energy
  double phi;  // chi^(-2/3)
  double phi1; // d phi / dd
  double s1;   // t phi' + lambda psi'
  double s2;   // t phi'' + lambda psi''
};
inline BarrierTerms barrier_terms(double t, double d, double eps, double lambda) {
  const Chi ch = chi_of(d, eps);
  const double phi = 1.0 / portable_cbrt(ch.c * ch.c);
  const double psi = (d * d + 1.0) / ch.c;
  // phi' = -(2/3) phi chi'/chi, phi'' = (10/9) phi chi'^2/chi^2 - (2/3) phi chi''/chi
  // ((2/3) phi / chi computed once: negating it is exact).
  const double q = (2.0 / 3.0) * phi / ch.c;
  const double phi1 = -q * ch.c1;
  const double phi2 = (10.0 / 9.0) * phi / (ch.c * ch.c) * ch.c1 * ch.c1 - q * ch.c2;
  const double psi1 = 2.0 * d / ch.c - (d * d + 1.0) * ch.c1 / (ch.c * ch.c);
  const double psi2 = 2.0 / ch.c - 4.0 * d * ch.c1 / (ch.c * ch.c) +
                      (d * d + 1.0) * (2.0 * ch.c1 * ch.c1 / (ch.c * ch.c * ch.c) - ch.c2 / (ch.c * ch.c));
  return {t * phi + lambda * psi, phi, phi1, t * phi1 + lambda * psi1, t * phi2 + lambda * psi2};
}

}  // namespace hexframe
