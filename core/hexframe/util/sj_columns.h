// Scaled determinants det[a, b, c] / (|a| |b| |c|) over the whole double
// range.
//
// The plain formula multiplies three squared norms: at edge lengths beyond
// about 1e51 the product overflows (SJ 0), below about 1e-51 it underflows
// (SJ -1 or NaN). Within sj_norms_in_range (each squared norm in
// [2^-300, 2^300]) it is exact enough and is used unchanged, so results at
// ordinary scales are bit for bit what they were. Outside it, each column
// is first scaled by a power of two (sj_normalize_column) that brings its
// largest component into [1, 2): the scaled determinant does not depend on
// a column's length, and scaling by 2^k is exact, so the value is the one
// the same frame has at unit scale. A derivative with respect to a scaled
// column is 2^-e times the one with respect to the scaled column (scalbn
// again, exact). std::ilogb and std::scalbn round nothing, so glibc and
// musl (wasm) agree bit for bit. analysis/quality.h's hex_frame_sj applies
// the same rule inline (its header must stand alone).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hexframe {

inline constexpr double kSjNormSqLow = 0x1p-300;
inline constexpr double kSjNormSqHigh = 0x1p300;

inline bool sj_norms_in_range(double la, double lb, double lc) {
  return la >= kSjNormSqLow && la <= kSjNormSqHigh && lb >= kSjNormSqLow && lb <= kSjNormSqHigh &&
         lc >= kSjNormSqLow && lc <= kSjNormSqHigh;
}

enum class SjColumn { Scaled, Zero, NonFinite };

// v *= 2^-e with e = ilogb(max |v_i|); Zero for the zero vector (a
// degenerate frame), NonFinite for inf or NaN (v and e then unspecified).
inline SjColumn sj_normalize_column(Eigen::Vector3d& v, int& e) {
  const double x = std::abs(v[0]), y = std::abs(v[1]), z = std::abs(v[2]);
  const double m = x > y ? (x > z ? x : z) : (y > z ? y : z);
  if (!std::isfinite(m) || !std::isfinite(v[0] + v[1] + v[2])) return SjColumn::NonFinite;
  if (m == 0) return SjColumn::Zero;
  e = std::ilogb(m);
  for (int i = 0; i < 3; ++i) v[i] = std::scalbn(v[i], -e);
  return SjColumn::Scaled;
}

}  // namespace hexframe
