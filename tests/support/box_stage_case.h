// A box-shaped grid with its boundary classified by hand and an exact box
// reference surface, for tests that drive one optimizer stage directly
// (without classify_boundary or make_mesh_surface in the way).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/optimize/stage.h"
#include "support/mesh_builders.h"

namespace hexframe::test {

// The box [0, L] of a grid: patches 0..5 are x-, x+, y-, y+, z-, z+ (as the
// local faces of numbering.h); curve 4 a + b is the edge along axis a, with
// the two other axes (in increasing order) at their low (0) or high (1) end
// by bits b.
class BoxSurface : public ReferenceSurface {
 public:
  explicit BoxSurface(const Eigen::Vector3d& size) : size_(size) {}
  SurfacePoint closest_on_patch(int patch, const Eigen::Vector3d& p) const override {
    const int axis = patch / 2;
    SurfacePoint s;
    s.point = clamp(p);
    s.point[axis] = patch % 2 ? size_[axis] : 0.0;
    s.direction = Eigen::Vector3d::Zero();
    s.direction[axis] = patch % 2 ? 1.0 : -1.0;
    return s;
  }
  SurfacePoint closest_on_curve(int curve, const Eigen::Vector3d& p) const override {
    const int axis = curve / 4, bits = curve % 4;
    const int b = axis == 0 ? 1 : 0, c = axis == 2 ? 1 : 2;
    SurfacePoint s;
    s.point = clamp(p);
    s.point[b] = bits & 1 ? size_[b] : 0.0;
    s.point[c] = bits & 2 ? size_[c] : 0.0;
    s.direction = Eigen::Vector3d::Zero();
    s.direction[axis] = 1.0;
    return s;
  }

 private:
  Eigen::Vector3d clamp(const Eigen::Vector3d& p) const {
    return p.cwiseMax(Eigen::Vector3d::Zero()).cwiseMin(size_);
  }
  Eigen::Vector3d size_;
};

// Grid vertex (i, j, k) -> S / F / C by how many of its coordinates are at
// an end, with the entity ids of BoxSurface. `corners_only`: every boundary
// vertex is C (the paper's protocol).
inline BoundaryClasses box_classes(const HexMesh& mesh, const HexTopology& topo, int nx, int ny, int nz,
                                   bool corners_only = false) {
  BoundaryClasses bc;
  const int n[3] = {nx, ny, nz};
  bc.vert_class.assign(mesh.nverts(), VertClass::Interior);
  bc.vert_entity.assign(mesh.nverts(), -1);
  for (int v = 0; v < mesh.nverts(); ++v) {
    const int idx[3] = {v % (nx + 1), (v / (nx + 1)) % (ny + 1), v / ((nx + 1) * (ny + 1))};
    int nend = 0, side[3];
    for (int a = 0; a < 3; ++a) {
      side[a] = idx[a] == 0 ? 0 : (idx[a] == n[a] ? 1 : -1);
      if (side[a] >= 0) ++nend;
    }
    if (nend == 0) continue;
    if (corners_only || nend == 3) {
      bc.vert_class[v] = VertClass::Corner;
    } else if (nend == 1) {
      bc.vert_class[v] = VertClass::Surface;
      for (int a = 0; a < 3; ++a)
        if (side[a] >= 0) bc.vert_entity[v] = 2 * a + side[a];
    } else {
      bc.vert_class[v] = VertClass::Feature;
      for (int a = 0; a < 3; ++a)
        if (side[a] < 0) {
          const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
          bc.vert_entity[v] = 4 * a + side[b] + 2 * side[c];
        }
    }
  }
  for (const auto& q : topo.boundary) bc.quad_patch.push_back(q.lf);
  bc.npatches = 6;
  bc.ncurves = 12;
  return bc;
}

// Everything a stage needs, for a grid.
struct GridCase {
  int nx, ny, nz;
  HexMesh mesh;
  HexTopology topo;
  BoundaryClasses classes;
  BoxSurface surface;
  Options options;
  std::vector<Eigen::Vector3d> input;
  GridCase(int n, bool corners_only = false, double h = 1.0)
      : nx(n), ny(n), nz(n), mesh(test::make_grid(n, n, n, h)), topo(build_topology(mesh)),
        classes(box_classes(mesh, topo, n, n, n, corners_only)),
        surface(Eigen::Vector3d(n * h, n * h, n * h)) {}
  double surface_size() const { return surface.closest_on_patch(1, Eigen::Vector3d::Zero()).point.x(); }
  StageResult run(Stage& stage, std::vector<Eigen::Vector3d>& points,
                  std::function<bool(const Progress&)> progress = {}) {
    input = mesh.points;
    StageInput in{mesh, topo, classes, surface, input, options, std::sqrt(3.0) * surface_size(), progress};
    return stage.run(in, points);
  }
};

}  // namespace hexframe::test
