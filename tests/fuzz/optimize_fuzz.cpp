// libFuzzer harness: the optimizer on small random hex meshes.
//
// The bytes choose a grid (1..4 cells a side), then vertex moves (some large
// enough to invert or collapse hexes, some exact duplicates of other
// vertices), the boundary mode and the method. The pipeline must not crash,
// must return finite coordinates, and must honour never-worse: the output's
// min SJ is not below the input's and it has no more inverted hexes.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hexframe/api.h"
#include "support/mesh_builders.h"

namespace {

struct Bytes {
  const uint8_t* p;
  size_t n, at = 0;
  uint8_t next() { return at < n ? p[at++] : 0; }
  double unit() { return next() / 255.0; }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes b{data, size};
  const int nx = 1 + b.next() % 4, ny = 1 + b.next() % 4, nz = 1 + b.next() % 4;
  hexframe::HexMesh mesh = hexframe::test::make_grid(nx, ny, nz);
  const int moves = b.next() % 16;
  for (int i = 0; i < moves; ++i) {
    const int v = b.next() % mesh.nverts();
    if (b.next() % 8 == 0) {
      mesh.points[v] = mesh.points[b.next() % mesh.nverts()];  // coincident vertices
    } else {
      mesh.points[v] += 2.0 * Eigen::Vector3d(b.unit() - 0.5, b.unit() - 0.5, b.unit() - 0.5);
    }
  }
  hexframe::Options o;
  const char* methods[] = {"auto", "frame", "untangle", "polish"};
  o.method = methods[b.next() % 4];
  o.boundary.mode = static_cast<hexframe::BoundaryMode>(b.next() % 3);
  o.max_iter = 3;
  o.untangle_max_iter = 20;
  o.polish_max_iter = 5;
  const auto before = hexframe::quality_stats(mesh);
  const hexframe::Report r = hexframe::optimize(mesh, o);
  for (const auto& p : mesh.points)
    if (!p.allFinite()) std::abort();
  const auto after = hexframe::quality_stats(mesh);
  if (after.min_sj < before.min_sj - 1e-12 || after.inverted > before.inverted) std::abort();
  if (r.output.inverted != after.inverted) std::abort();
  return 0;
}
