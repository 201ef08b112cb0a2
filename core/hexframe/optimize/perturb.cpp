// perturb (declared in api.h): the paper's test protocol.
#include <random>

#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"

namespace hexframe {

void perturb(HexMesh& mesh, double amount, unsigned seed) {
  const HexTopology topo = build_topology(mesh);
  std::vector<double> edge_sum(mesh.nverts(), 0.0);
  std::vector<int> edge_count(mesh.nverts(), 0);
  for (const auto& e : mesh_edges(mesh)) {
    const double len = (mesh.points[e[0]] - mesh.points[e[1]]).norm();
    for (int v : e) {
      edge_sum[v] += len;
      edge_count[v]++;
    }
  }
  // mt19937 with explicit transforms (not std:: distributions, whose output
  // differs between standard libraries) so a seed gives the same mesh on
  // every platform, wasm included.
  std::mt19937 rng(seed);
  auto uniform = [&]() { return (rng() + 0.5) / 4294967296.0; };
  for (int v = 0; v < mesh.nverts(); ++v) {
    if (topo.vert_is_boundary[v] || mesh.vert_is_locked(v) || edge_count[v] == 0) continue;
    Eigen::Vector3d dir;
    do {
      dir = Eigen::Vector3d(2 * uniform() - 1, 2 * uniform() - 1, 2 * uniform() - 1);
    } while (dir.squaredNorm() > 1.0 || dir.squaredNorm() < 1e-12);
    const double radius = amount * (edge_sum[v] / edge_count[v]) * uniform();
    mesh.points[v] += radius * dir.normalized();
  }
}

}  // namespace hexframe
