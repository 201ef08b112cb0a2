// polish_objective: what polish measures around one vertex (internal to
// the polish stage; optimize/polish_stage.h says how it is used).
//
// - HexFrames: a hex's nine frame values (optimize/hex_jacobian.h's
//   numbering; hex_frame_sj_grad there gives a frame's value and gradient
//   in one corner); its sj() is Verdict's SJ bit for bit.
// - EdgeBound, edge_bound, edge_ratio_at, edge_ratio_ok, ratio_term: the
//   edge-ratio guard (Options::min_edge_ratio) of a hex during a visit of
//   one of its corners, and its term in the soft minimum.
// - SoftTerm, soft_min_grad, soft_min_of: the min phase's soft minimum of
//   a vertex's frames and edge-ratio terms, S = -1/beta log sum exp(-beta
//   q), with its gradient.
// - hex_soft_min, hex_soft_min_const, hex_soft_min_sum_grad: the mean
//   phase's objective, per hex a soft minimum of its nine frames, summed
//   over the visited vertex's hexes, with its gradient.
// - round_half_away, quantize: std::round's values, inline, and the key
//   quantum that makes comparisons the same at every scale.
// All are per hex, O(1), allocation-free and safe to call from any thread;
// defined inline here because they are polish's inner loop.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "hexframe/mesh/numbering.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/portable_exp.h"
#include "hexframe/util/sj_columns.h"

namespace hexframe {
namespace polish {

// Sort keys (the lowest incident SJ of a vertex) and the bad-level test are
// rounded to this quantum, so values that differ only by round-off (e.g.
// two perfect hexes, SJ 1 - 1e-16 and 1) compare equal at every scale.
constexpr double kKeyQuantum = 1e-9;

// std::round, inline: libm's is a call, and polish rounds three coordinates
// per trial (snap) and every hex's SJ in its per-round scans. For |y| < 2^52
// the truncation is exact, and so is y - t: the same value as std::round,
// ties and zeros included (checked bit for bit on many millions of values).
inline double round_half_away(double y) {
  if (!(std::abs(y) < 4503599627370496.0)) return std::round(y);
  double t = static_cast<double>(static_cast<long long>(y));
  if (std::abs(y - t) >= 0.5) t += y > 0 ? 1.0 : -1.0;
  return std::copysign(t, y);  // round's zero keeps y's sign
}

inline double quantize(double q) { return round_half_away(q / kKeyQuantum); }

// The nine frame values of one hex and which are degenerate (bit f).
struct HexFrames {
  std::array<double, 9> q;
  unsigned deg = 0;
  // Verdict's SJ, folded in quality.cpp's order (same value bit for bit).
  double sj() const {
    double s = q[0];
    for (int f = 1; f < 9; ++f) s = std::min(s, q[f]);
    if (deg || !std::isfinite(s)) return -1.0;
    return std::max(-1.0, std::min(1.0, s));
  }
};

// The edge-ratio guard of one incident hex during a visit of its corner lv.
// The nine edges that do not use lv stay as they are; only the three that
// do are measured per trial. Squared lengths are in units of the vertex's
// edge length (so they neither overflow nor underflow at any scale).
struct EdgeBound {
  double fixed_lo = 0, fixed_hi = 0;  // squared lengths, edges without lv
  double floor = 0;                   // quantized ratio a trial may not go below
};

// Squared length of each edge of p, in units of `size`, split by whether the
// edge uses corner lv.
inline EdgeBound edge_bound(const std::array<Eigen::Vector3d, 8>& p, int lv, double size,
                            double ratio_floor) {
  EdgeBound e;
  e.fixed_lo = std::numeric_limits<double>::infinity();
  double lo = e.fixed_lo, hi = 0;
  for (const auto& ed : kHexEdges) {
    const double l = ((p[ed[1]] - p[ed[0]]) / size).squaredNorm();
    lo = std::min(lo, l);
    hi = std::max(hi, l);
    if (ed[0] == lv || ed[1] == lv) continue;
    e.fixed_lo = std::min(e.fixed_lo, l);
    e.fixed_hi = std::max(e.fixed_hi, l);
  }
  const double now = hi > 0 ? std::sqrt(lo / hi) : 0.0;
  e.floor = quantize(std::min(now, ratio_floor));
  return e;
}

// The hex's edge ratio with corner lv at p[lv] (p already moved), and, when
// g is given, its gradient in p[lv]: r = sqrt(lo / hi) of the squared
// lengths (units of `size`), where only the extremes among lv's three edges
// move. -1 when no edge has length.
inline double edge_ratio_at(const std::array<Eigen::Vector3d, 8>& p, int lv, double size,
                            const EdgeBound& e, Eigen::Vector3d* g = nullptr) {
  double lo = e.fixed_lo, hi = e.fixed_hi;
  int klo = -1, khi = -1;
  for (int k : kHexCornerFrame[lv]) {  // lv's three neighbours
    const double l = ((p[k] - p[lv]) / size).squaredNorm();
    if (l < lo) lo = l, klo = k;
    if (l > hi) hi = l, khi = k;
  }
  if (g) g->setZero();
  if (!(hi > 0)) return -1.0;
  if (!(lo > 0)) return 0.0;
  const double r = std::sqrt(lo / hi);
  if (g) {
    // dr = r / 2 (dlo / lo - dhi / hi), d|x - p_k|^2 / size^2 = 2 (x - p_k) / size^2.
    const double u = r / (size * size);
    if (klo >= 0) *g += (u / lo) * (p[lv] - p[klo]);
    if (khi >= 0) *g -= (u / hi) * (p[lv] - p[khi]);
  }
  return r;
}

// Whether an edge ratio from edge_ratio_at keeps the bound's floor.
inline bool edge_ratio_ok(double r, const EdgeBound& e) { return r >= 0 && quantize(r) >= e.floor; }

// The edge-ratio term of the soft minimum for a ratio from edge_ratio_at (a
// hex without edge length weighs as a perfect one: the SJ frames see it).
inline double ratio_term(double r) { return r < 0 ? 1.0 : r; }

// One term of a vertex's soft minimum: a frame's scaled determinant (or an
// edge-ratio term) q and its gradient g in the vertex.
struct SoftTerm {
  double q;
  Eigen::Vector3d g;
};

// The soft minimum S = qmin - log(sum exp(-beta (q - qmin))) / beta of the
// terms (qmin their minimum) and its gradient: the terms' gradients weighed
// by exp(-beta (q - qmin)). 1 with a zero gradient for no term.
inline double soft_min_grad(const std::vector<SoftTerm>& terms, double qmin, double beta,
                            Eigen::Vector3d& grad) {
  grad.setZero();
  if (terms.empty()) return 1.0;
  double wsum = 0;
  for (const SoftTerm& t : terms) {
    const double w = portable_exp(-beta * (t.q - qmin));
    wsum += w;
    grad += w * t.g;
  }
  grad /= wsum;
  return qmin - portable_log(wsum) / beta;
}

// The soft minimum of the values qs (1 for none).
inline double soft_min_of(const std::vector<double>& qs, double beta) {
  if (qs.empty()) return 1.0;
  double qmin = 1e300;
  for (double q : qs) qmin = std::min(qmin, q);
  double wsum = 0;
  for (double q : qs) wsum += portable_exp(-beta * (q - qmin));
  return qmin - portable_log(wsum) / beta;
}

// Mean phase: a hex's nine frames' soft minimum, with the five that use the
// visited corner in q5 (kFramesOfCorner order) and the four others' weights,
// relative to `ref` (the hex's SJ at the start of the visit), summed once
// per visit in zconst (hex_soft_min_const). Smooth where the SJ (their hard
// minimum) has a kink at every tie between two frames: ascent on the sum of
// hard minima zigzags across those kinks and gained a third as much per
// sweep (bench/results/experiments.md). Relative to ref, the four constant
// frames' exponentials are computed once; a frame more than 700 / beta
// below it would overflow: -infinity then, and the trial is refused (in
// this phase no hex drops by more than 1).
inline double hex_soft_min(const double* q5, double zconst, double ref, double beta) {
  double z = zconst;
  for (int j = 0; j < 5; ++j) z += portable_exp(-beta * (q5[j] - ref));
  if (!(z <= std::numeric_limits<double>::max())) return -std::numeric_limits<double>::infinity();
  return ref - portable_log(z) / beta;
}

// The weights of the four frames of fr that do not use the visited corner
// (bits `uses` of kFramesOfCorner), relative to ref; a degenerate frame weighs
// as SJ -1.
inline double hex_soft_min_const(const HexFrames& fr, unsigned uses, double ref, double beta) {
  double z = 0;
  for (int f = 0; f < 9; ++f)
    if (!(uses >> f & 1u)) z += portable_exp(-beta * ((fr.deg >> f & 1u ? -1.0 : fr.q[f]) - ref));
  return z;
}

// The gradient of the sum over ninc hexes of hex_soft_min, from five terms
// per hex (in incidence order) and each hex's zconst and ref; `sum` gets
// the sum itself.
inline Eigen::Vector3d hex_soft_min_sum_grad(const SoftTerm* terms, const double* zconst, const double* ref,
                                             int ninc, double beta, double& sum) {
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  sum = 0;
  for (int i = 0; i < ninc; ++i) {
    const SoftTerm* t = terms + 5 * i;
    double z = zconst[i];
    Eigen::Vector3d gh = Eigen::Vector3d::Zero();
    for (int j = 0; j < 5; ++j) {
      const double w = portable_exp(-beta * (t[j].q - ref[i]));
      z += w;
      gh += w * t[j].g;
    }
    grad += gh / z;
    sum += ref[i] - portable_log(z) / beta;
  }
  return grad;
}

}  // namespace polish
}  // namespace hexframe
