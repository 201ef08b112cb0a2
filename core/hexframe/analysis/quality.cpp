#include "hexframe/analysis/quality.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "hexframe/mesh/numbering.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

namespace {

// Threads for n hexes: the cores this process may run on, at most one per
// kMinHexesPerThread hexes (below that, starting a thread costs more than it
// saves). The wasm build is single-threaded.
constexpr int kMinHexesPerThread = 20000;

int worker_count(int n, int threads) {
  return std::max(1, std::min(worker_threads(threads), n / kMinHexesPerThread));
}

}  // namespace

double hex_scaled_jacobian(const std::array<Eigen::Vector3d, 8>& p) {
  bool degenerate = false;
  double sj = hex_frame_sj(p, 0, degenerate);
  for (int f = 1; f < 9; ++f) sj = std::min(sj, hex_frame_sj(p, f, degenerate));
  if (degenerate || !std::isfinite(sj)) return -1.0;
  return std::max(-1.0, std::min(1.0, sj));
}

double hex_edge_ratio(const std::array<Eigen::Vector3d, 8>& p) {
  // Edge vectors scaled by their largest coordinate, so the squared lengths
  // neither overflow nor underflow anywhere in the double range.
  std::array<Eigen::Vector3d, 12> e;
  double s = 0;
  for (int le = 0; le < 12; ++le) {
    e[le] = p[kHexEdges[le][1]] - p[kHexEdges[le][0]];
    s = std::max(s, e[le].cwiseAbs().maxCoeff());
  }
  if (!(s > 0) || !std::isfinite(s)) return 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const Eigen::Vector3d& d : e) {
    const double l = (d / s).squaredNorm();
    lo = std::min(lo, l);
    hi = std::max(hi, l);
  }
  return std::sqrt(lo / hi);
}

double hex_condition(const std::array<Eigen::Vector3d, 8>& p) {
  double worst = 0;
  for (int f = 0; f < 9; ++f) {
    Eigen::Vector3d a, b, c;
    hex_frame_columns(p, f, a, b, c);
    // |A^-1|_F = |adj A|_F / det, and adj A's rows are the columns' cross
    // products. The columns are scaled by the frame's largest coordinate
    // first, so the products neither overflow nor underflow.
    const double s = std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()});
    if (!(s > 0) || !std::isfinite(s)) return std::numeric_limits<double>::infinity();
    a /= s;
    b /= s;
    c /= s;
    const double det = a.dot(b.cross(c));
    if (!(det > 0)) return std::numeric_limits<double>::infinity();
    const double frob = a.squaredNorm() + b.squaredNorm() + c.squaredNorm();
    const double adj = b.cross(c).squaredNorm() + c.cross(a).squaredNorm() + a.cross(b).squaredNorm();
    worst = std::max(worst, std::sqrt(frob * adj) / det / 3.0);
  }
  return worst;
}

double hex_scaled_jacobian(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points, int h) {
  std::array<Eigen::Vector3d, 8> c;
  for (int lv = 0; lv < 8; ++lv) c[lv] = points[mesh.hexes[h][lv]];
  return hex_scaled_jacobian(c);
}

QualityStats quality_stats(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points,
                           int nworst, int threads) {
  QualityStats s;
  s.nhexes = mesh.nhexes();
  s.nverts = mesh.nverts();
  s.sj.resize(s.nhexes);
  // Per-hex measures in parallel ranges (each value depends on its hex
  // alone), the SJ sum then serially in hex order; minima, maxima and counts
  // are exact in any order: results do not depend on the thread count.
  WorkerPool pool(worker_count(s.nhexes, threads));
  std::vector<double> ratio_lo(pool.size(), 1.0), cond_hi(pool.size(), 0.0);
  std::vector<int> ncollapsed(pool.size(), 0), nunusable(pool.size(), 0);
  pool.run(s.nhexes, (s.nhexes + pool.size() - 1) / pool.size(), [&](int w, int begin, int end) {
    std::array<Eigen::Vector3d, 8> c;
    for (int h = begin; h < end; ++h) {
      for (int lv = 0; lv < 8; ++lv) c[lv] = points[mesh.hexes[h][lv]];
      s.sj[h] = hex_scaled_jacobian(c);
      const double r = hex_edge_ratio(c);
      ratio_lo[w] = std::min(ratio_lo[w], r);
      if (r < kCollapsedEdgeRatio) ++ncollapsed[w];
      if (r < kCollapsedEdgeRatio || s.sj[h] <= 0) ++nunusable[w];
      cond_hi[w] = std::max(cond_hi[w], hex_condition(c));
    }
  });
  if (s.nhexes == 0) return s;
  s.min_edge_ratio = *std::min_element(ratio_lo.begin(), ratio_lo.end());
  s.max_condition = *std::max_element(cond_hi.begin(), cond_hi.end());
  s.collapsed = std::accumulate(ncollapsed.begin(), ncollapsed.end(), 0);
  s.unusable = std::accumulate(nunusable.begin(), nunusable.end(), 0);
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
  if (nworst <= 0) return s;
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
