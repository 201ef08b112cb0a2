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
  // Per-hex SJ in parallel ranges (each value depends on its hex alone), then
  // a serial reduction in hex order: results do not depend on the thread count.
  WorkerPool pool(worker_count(s.nhexes, threads));
  pool.run(s.nhexes, (s.nhexes + pool.size() - 1) / pool.size(), [&](int, int begin, int end) {
    for (int h = begin; h < end; ++h) s.sj[h] = hex_scaled_jacobian(mesh, points, h);
  });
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
