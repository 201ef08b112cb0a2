// Verdict's hex scaled Jacobian (Knupp 2000) and mesh quality statistics.
//
// hex_scaled_jacobian(corners): the minimum, over the 8 corner frames of
// mesh/numbering.h (kHexCornerFrame) and the centre frame of principal axes,
// of det[a, b, c] / (|a| |b| |c|). In [-1, 1]; a cube is 1; <= 0 is inverted.
// A zero-length edge or principal axis makes the element degenerate and
// returns -1 (Verdict returns +DBL_MAX there, which would call a collapsed
// element perfect). Cost: constant.
//
// hex_edge_ratio(corners): shortest over longest of the 12 edges, in [0, 1]
// (Verdict's hex edge ratio is its reciprocal). The scaled Jacobian
// normalizes every edge and cannot see one shrinking towards zero; this
// can. All edges of length zero give 0. Cost: constant.
//
// hex_condition(corners): Verdict's hex condition number: the largest, over
// the same 9 frames as the SJ, of |A|_F |A^-1|_F / 3 for the frame's matrix
// A = [a b c]. 1 for a cube; +infinity when a frame's determinant is <= 0
// (Verdict returns its DBL_MAX there). Cost: constant.
//
// quality_stats(mesh): per-hex SJ and summary figures, see QualityStats. An
// empty mesh gives min = mean = 0 and nhexes = 0. Cost O(n), on up to
// `threads` threads (one per 20 000 hexes).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/mesh/numbering.h"

namespace hexframe {

double hex_scaled_jacobian(const std::array<Eigen::Vector3d, 8>& corners);
double hex_edge_ratio(const std::array<Eigen::Vector3d, 8>& corners);
double hex_condition(const std::array<Eigen::Vector3d, 8>& corners);

// A hex whose edge ratio is below this counts as collapsed: an edge shorter
// than a thousandth of the longest one, which no solver wants and which the
// scaled Jacobian scores as if it were fine.
inline constexpr double kCollapsedEdgeRatio = 1e-3;

// Frame f of hex_scaled_jacobian, before the minimum: f = 0 the centre frame,
// f = 1 + lv the corner frame of lv. det[a, b, c] / (|a| |b| |c|), or -1 with
// `degenerate` set for a zero-length column. Inline and the one definition,
// so that the polish stage's per-frame trials are bit-identical to
// hex_scaled_jacobian.
// hex_frame_columns: the three columns a, b, c of that frame (the centre
// frame's are sums of opposite edges), shared with polish's gradients.
inline void hex_frame_columns(const std::array<Eigen::Vector3d, 8>& p, int f, Eigen::Vector3d& a,
                              Eigen::Vector3d& b, Eigen::Vector3d& c) {
  if (f == 0) {
    a = (p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7]);
    b = (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5]);
    c = (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3]);
  } else {
    const int lv = f - 1;
    const auto& k = kHexCornerFrame[lv];
    a = p[k[0]] - p[lv];
    b = p[k[1]] - p[lv];
    c = p[k[2]] - p[lv];
  }
}

inline double hex_frame_sj(const std::array<Eigen::Vector3d, 8>& p, int f, bool& degenerate) {
  Eigen::Vector3d a, b, c;
  hex_frame_columns(p, f, a, b, c);
  double la = a.squaredNorm(), lb = b.squaredNorm(), lc = c.squaredNorm();
  // Scale invariance over the whole double range, the rule of
  // util/sj_columns.h written out here: with every squared norm in
  // [2^-300, 2^300] the plain formula (unchanged, bit for bit); otherwise
  // each column is first scaled by the power of two that brings its largest
  // component into [1, 2) (exact: ilogb and scalbn round nothing), so that
  // la * lb * lc neither overflows nor underflows. Only an exactly zero
  // column is degenerate; inf or NaN gives NaN (hex_scaled_jacobian: -1).
  constexpr double lo = 0x1p-300, hi = 0x1p300;
  if (!(la >= lo && la <= hi && lb >= lo && lb <= hi && lc >= lo && lc <= hi)) {
    for (Eigen::Vector3d* v : {&a, &b, &c}) {
      const double x = std::abs((*v)[0]), y = std::abs((*v)[1]), z = std::abs((*v)[2]);
      const double m = x > y ? (x > z ? x : z) : (y > z ? y : z);
      if (!std::isfinite(m) || !std::isfinite((*v)[0] + (*v)[1] + (*v)[2]))
        return std::numeric_limits<double>::quiet_NaN();
      if (m == 0) {
        degenerate = true;
        return -1.0;
      }
      const int e = std::ilogb(m);
      for (int i = 0; i < 3; ++i) (*v)[i] = std::scalbn((*v)[i], -e);
    }
    la = a.squaredNorm();
    lb = b.squaredNorm();
    lc = c.squaredNorm();
  }
  return a.dot(b.cross(c)) / std::sqrt(la * lb * lc);
}

// Scaled Jacobian of hex h of `mesh` with its vertices at `points`.
double hex_scaled_jacobian(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points, int h);

struct QualityStats {
  int nhexes = 0;
  int nverts = 0;
  double min_sj = 0;
  double mean_sj = 0;
  int inverted = 0;   // SJ <= 0 (inverted or degenerate)
  int below_0_2 = 0;  // SJ < 0.2
  int below_0_5 = 0;  // SJ < 0.5
  double min_edge_ratio = 0;  // lowest hex_edge_ratio
  int collapsed = 0;          // hexes with hex_edge_ratio < kCollapsedEdgeRatio
  int unusable = 0;           // hexes inverted or collapsed (either breaks a solver)
  double max_condition = 0;   // largest hex_condition (+infinity if any frame inverts)
  // histogram[i] counts hexes with SJ in [-1 + i*0.1, -1 + (i+1)*0.1); the
  // last bin includes 1.
  std::array<int, 20> histogram{};
  std::vector<int> worst;  // indices of the lowest-SJ hexes, worst first
  std::vector<double> sj;  // per hex
};

// Stats of `mesh` with its vertices at `points` (defaults to mesh.points).
// `nworst` bounds the length of `worst`; `threads` bounds the threads as
// Options::threads does (0: every usable core).
QualityStats quality_stats(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                           int nworst = 10, int threads = 0);
QualityStats quality_stats(const HexMesh& mesh, int nworst = 10);

// Lower edge of histogram bin i, for printing.
inline double histogram_bin_low(int i) { return -1.0 + 0.1 * i; }

}  // namespace hexframe
