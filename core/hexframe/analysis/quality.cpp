#include "hexframe/analysis/quality.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "hexframe/mesh/numbering.h"

namespace hexframe {

namespace {

// det[a, b, c] / (|a| |b| |c|), or nullopt-like NaN flag through `degenerate`.
double normalized_det(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      const Eigen::Vector3d& c, bool& degenerate) {
  const double la = a.squaredNorm(), lb = b.squaredNorm(), lc = c.squaredNorm();
  // Verdict's threshold for a zero-length edge.
  const double tiny = std::numeric_limits<double>::min();
  if (la <= tiny || lb <= tiny || lc <= tiny) {
    degenerate = true;
    return -1.0;
  }
  return a.dot(b.cross(c)) / std::sqrt(la * lb * lc);
}

}  // namespace

double hex_scaled_jacobian(const std::array<Eigen::Vector3d, 8>& p) {
  bool degenerate = false;
  const Eigen::Vector3d x1 = (p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7]);
  const Eigen::Vector3d x2 = (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5]);
  const Eigen::Vector3d x3 = (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3]);
  double sj = normalized_det(x1, x2, x3, degenerate);
  for (int lv = 0; lv < 8; ++lv) {
    const auto& f = kHexCornerFrame[lv];
    sj = std::min(sj, normalized_det(p[f[0]] - p[lv], p[f[1]] - p[lv], p[f[2]] - p[lv], degenerate));
  }
  if (degenerate || !std::isfinite(sj)) return -1.0;
  return std::max(-1.0, std::min(1.0, sj));
}

double hex_scaled_jacobian(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points, int h) {
  std::array<Eigen::Vector3d, 8> c;
  for (int lv = 0; lv < 8; ++lv) c[lv] = points[mesh.hexes[h][lv]];
  return hex_scaled_jacobian(c);
}

QualityStats quality_stats(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                           int nworst) {
  QualityStats s;
  s.nhexes = mesh.nhexes();
  s.nverts = mesh.nverts();
  s.sj.resize(s.nhexes);
  for (int h = 0; h < s.nhexes; ++h) s.sj[h] = hex_scaled_jacobian(mesh, points, h);
  if (s.nhexes == 0) return s;
  s.min_sj = 1.0;
  double sum = 0;
  for (double q : s.sj) {
    s.min_sj = std::min(s.min_sj, q);
    sum += q;
    if (q <= 0) ++s.inverted;
    if (q < 0.2) ++s.below_0_2;
    if (q < 0.5) ++s.below_0_5;
    int bin = static_cast<int>(std::floor((q + 1.0) / 0.1));
    s.histogram[std::max(0, std::min(19, bin))]++;
  }
  s.mean_sj = sum / s.nhexes;
  std::vector<int> order(s.nhexes);
  std::iota(order.begin(), order.end(), 0);
  const int k = std::max(0, std::min(nworst, s.nhexes));
  std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int b) {
    return s.sj[a] < s.sj[b] || (s.sj[a] == s.sj[b] && a < b);
  });
  s.worst.assign(order.begin(), order.begin() + k);
  return s;
}

QualityStats quality_stats(const HexMesh& mesh, int nworst) {
  return quality_stats(mesh, mesh.points, nworst);
}

}  // namespace hexframe
