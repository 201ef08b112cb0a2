// perturb (declared in api.h): the paper's test protocol.
#include <random>

#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

void perturb(HexMesh& mesh, double amount, unsigned seed) {
  const HexTopology topo = build_topology(mesh);
  WorkerPool pool(worker_threads(0));
  const std::vector<double> edge_mean = vertex_mean_edge_length(mesh, topo, mesh.points, pool);
  // mt19937 with explicit transforms (not std:: distributions, whose output
  // differs between standard libraries) so a seed gives the same mesh on
  // every platform, wasm included.
  std::mt19937 rng(seed);
  auto uniform = [&]() { return (rng() + 0.5) / 4294967296.0; };
  for (int v = 0; v < mesh.nverts(); ++v) {
    if (topo.vert_is_boundary[v] || mesh.vert_is_locked(v) || topo.vert_nhexes(v) == 0) continue;
    Eigen::Vector3d dir;
    do {
      // Drawn one statement at a time: the order of evaluation of function
      // arguments is unspecified (GCC and Clang differ), which would make
      // the same seed give different meshes natively and in wasm.
      const double x = 2 * uniform() - 1;
      const double y = 2 * uniform() - 1;
      const double z = 2 * uniform() - 1;
      dir = Eigen::Vector3d(x, y, z);
    } while (dir.squaredNorm() > 1.0 || dir.squaredNorm() < 1e-12);
    const double radius = amount * edge_mean[v] * uniform();
    mesh.points[v] += radius * dir.normalized();
  }
}

}  // namespace hexframe
