#include "hexframe/analysis/boundary_deviation.h"

#include <algorithm>

namespace hexframe {

namespace {
constexpr int kChunk = 8192;
}

BoundaryDeviation::BoundaryDeviation(const HexMesh& mesh, const HexTopology& topo,
                                     const BoundaryClasses& classes, const ReferenceSurface& surface,
                                     const std::vector<Eigen::Vector3d>& input, WorkerPool& pool)
    : topo_(topo), surface_(surface), input_(input), vert_patches_(mesh.nverts()) {
  const bool have_patches = static_cast<int>(classes.quad_patch.size()) == topo.nboundary();
  for (int q = 0; q < topo.nboundary(); ++q) {
    const int patch = have_patches ? classes.quad_patch[q] : -1;
    if (patch < 0) continue;
    for (int v : topo.boundary[q].verts) {
      auto& list = vert_patches_[v];
      if (std::find(list.begin(), list.end(), patch) == list.end()) list.push_back(patch);
    }
  }
  // One query per patch of every boundary vertex: on the pool, each entry
  // its own, so the values do not depend on the thread count.
  input_distance_.assign(mesh.nverts(), 0.0);
  pool.run(mesh.nverts(), kChunk, [&](int, int b, int e) {
    for (int v = b; v < e; ++v)
      if (!vert_patches_[v].empty()) input_distance_[v] = distance(v, input_[v]);
  });
}

// Vertex ranges on `pool` (closest-point queries are thread-safe), a
// maximum per worker: exact in any order.
double BoundaryDeviation::measure(const std::vector<Eigen::Vector3d>& p, WorkerPool& pool) const {
  std::vector<double> worst(pool.size(), 0.0);
  pool.run(static_cast<int>(p.size()), kChunk, [&](int w, int b, int e) {
    for (int v = b; v < e; ++v) worst[w] = std::max(worst[w], vertex(v, p));
  });
  return *std::max_element(worst.begin(), worst.end());
}

double BoundaryDeviation::at(int v, const Eigen::Vector3d& x) const {
  if (!topo_.vert_is_boundary[v] || x == input_[v]) return 0.0;
  if (vert_patches_[v].empty()) return (x - input_[v]).norm();
  return std::max(0.0, distance(v, x) - input_distance_[v]);
}

double BoundaryDeviation::distance(int v, const Eigen::Vector3d& x) const {
  double d = -1.0;
  for (int patch : vert_patches_[v]) {
    const double dp = (x - surface_.closest_on_patch(patch, x).point).norm();
    d = d < 0 ? dp : std::min(d, dp);
  }
  return d;
}

}  // namespace hexframe
