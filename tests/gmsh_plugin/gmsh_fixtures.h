// Shared fixtures of the gmsh_plugin tests: a Gmsh session per test, the CAD
// parts the tests mesh (made with the Gmsh API here, no files), and checks
// that every node lies on its CAD entity with consistent parametric
// coordinates.
#pragma once

#include <gmsh.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "hexframe/analysis/quality.h"
#include "hexframe_gmsh/model_mesh.h"

namespace hexframe::test {

class GmshTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::gmsh::initialize(0, nullptr, false);
    ::gmsh::option::setNumber("General.Terminal", 0);
  }
  void TearDown() override { ::gmsh::finalize(); }
};

inline double model_diagonal() {
  double x0, y0, z0, x1, y1, z1;
  ::gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
  return std::sqrt((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0) + (z1 - z0) * (z1 - z0));
}

// A 2 x 1 x 1 box minus a vertical cylinder (r 0.25) through its middle,
// OpenCASCADE, without mesh.
inline void make_box_minus_cylinder() {
  ::gmsh::model::add("box_minus_cylinder");
  const int box = ::gmsh::model::occ::addBox(0, 0, 0, 2, 1, 1);
  const int cyl = ::gmsh::model::occ::addCylinder(1, 0.5, -0.5, 0, 0, 2, 0.25);
  ::gmsh::vectorpair out;
  std::vector<::gmsh::vectorpair> map;
  ::gmsh::model::occ::cut({{3, box}}, {{3, cyl}}, out, map);
  ::gmsh::model::occ::synchronize();
}

// A 2 x 2 x 0.3 plate with a hub (cylinder r 0.4, height 0.5) on top, its
// root edge filleted (r 0.1): the fillet is an OpenCASCADE torus.
inline void make_filleted_hub() {
  ::gmsh::model::add("filleted_hub");
  const int plate = ::gmsh::model::occ::addBox(-1, -1, 0, 2, 2, 0.3);
  const int hub = ::gmsh::model::occ::addCylinder(0, 0, 0.3, 0, 0, 0.5, 0.4);
  ::gmsh::vectorpair out;
  std::vector<::gmsh::vectorpair> map;
  ::gmsh::model::occ::fuse({{3, plate}}, {{3, hub}}, out, map);
  ::gmsh::model::occ::synchronize();
  std::vector<int> root;
  ::gmsh::vectorpair curves;
  ::gmsh::model::getEntities(curves, 1);
  for (const auto& [dim, tag] : curves) {
    double x0, y0, z0, x1, y1, z1;
    ::gmsh::model::getBoundingBox(dim, tag, x0, y0, z0, x1, y1, z1);
    const bool flat = std::abs(z0 - 0.3) < 1e-6 && std::abs(z1 - 0.3) < 1e-6;
    if (flat && std::abs(x1 - x0 - 0.8) < 1e-6 && std::abs(y1 - y0 - 0.8) < 1e-6) root.push_back(tag);
  }
  ::gmsh::vectorpair filleted;
  ::gmsh::model::occ::fillet({out[0].second}, root, {0.1}, filleted);
  ::gmsh::model::occ::synchronize();
}

// A thin plate (2 x 1 x 0.2) with every edge filleted (r 0.05) and a hole
// (r 0.2) through its middle, OpenCASCADE. Subdivided at size 0.3, Gmsh
// leaves hexes with two faces on one fillet or plane: with every node on
// the CAD some of them stay inverted.
inline void make_filleted_thin_plate() {
  ::gmsh::model::add("filleted_thin_plate");
  const int box = ::gmsh::model::occ::addBox(0, 0, 0, 2, 1, 0.2);
  ::gmsh::model::occ::synchronize();
  std::vector<int> edges;
  ::gmsh::vectorpair curves;
  ::gmsh::model::getEntities(curves, 1);
  for (const auto& c : curves) edges.push_back(c.second);
  ::gmsh::vectorpair filleted;
  ::gmsh::model::occ::fillet({box}, edges, {0.05}, filleted);
  const int hole = ::gmsh::model::occ::addCylinder(1, 0.5, -0.5, 0, 0, 1, 0.2);
  ::gmsh::vectorpair out;
  std::vector<::gmsh::vectorpair> map;
  ::gmsh::model::occ::cut(filleted, {{3, hole}}, out, map);
  ::gmsh::model::occ::synchronize();
}

// All-hex by subdivision (tets split into hexes).
inline void mesh_subdivision(double size) {
  ::gmsh::option::setNumber("Mesh.SubdivisionAlgorithm", 2);
  ::gmsh::option::setNumber("Mesh.MeshSizeMax", size);
  ::gmsh::model::mesh::generate(3);
}

// A unit box meshed transfinite (n cells a side), all hexes.
inline void make_transfinite_box(int n) {
  ::gmsh::model::add("transfinite_box");
  ::gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1);
  ::gmsh::model::occ::synchronize();
  ::gmsh::vectorpair curves;
  ::gmsh::model::getEntities(curves, 1);
  for (const auto& c : curves) ::gmsh::model::mesh::setTransfiniteCurve(c.second, n + 1);
  ::gmsh::vectorpair surfaces;
  ::gmsh::model::getEntities(surfaces, 2);
  for (const auto& s : surfaces) {
    ::gmsh::model::mesh::setTransfiniteSurface(s.second);
    ::gmsh::model::mesh::setRecombine(2, s.second);
  }
  ::gmsh::model::mesh::setTransfiniteVolume(1);
  ::gmsh::model::mesh::generate(3);
}

// Moves the nodes classified on volumes by random offsets of up to `amount`
// times `h`, with setNode (fixed seed).
inline void perturb_volume_nodes(double amount, double h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ::gmsh::vectorpair vols;
  ::gmsh::model::getEntities(vols, 3);
  for (const auto& v : vols) {
    std::vector<std::size_t> tags;
    std::vector<double> x, p;
    ::gmsh::model::mesh::getNodes(tags, x, p, 3, v.second, false, false);
    for (std::size_t i = 0; i < tags.size(); ++i) {
      ::gmsh::model::mesh::setNode(tags[i],
                                   {x[3 * i] + amount * h * u(rng), x[3 * i + 1] + amount * h * u(rng),
                                    x[3 * i + 2] + amount * h * u(rng)},
                                   {});
    }
  }
}

// Every node on a curve or surface lies on that entity (closest-point
// distance) and, when it has parametric coordinates, getValue(param) is its
// position; both below rel_tol times the diagonal. Returns the number of
// nodes checked; `with_param` counts those that had parametric coordinates.
inline int expect_nodes_on_cad(double rel_tol, int* with_param = nullptr) {
  const double tol = rel_tol * model_diagonal();
  int checked = 0, params = 0;
  for (int dim = 1; dim <= 2; ++dim) {
    ::gmsh::vectorpair ents;
    ::gmsh::model::getEntities(ents, dim);
    for (const auto& e : ents) {
      std::vector<std::size_t> tags;
      std::vector<double> x, p, closest, junk, value;
      ::gmsh::model::mesh::getNodes(tags, x, p, dim, e.second, false, true);
      if (tags.empty()) continue;
      ::gmsh::model::getClosestPoint(dim, e.second, x, closest, junk);
      for (std::size_t i = 0; i < tags.size(); ++i) {
        const Eigen::Vector3d xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        const Eigen::Vector3d ci(closest[3 * i], closest[3 * i + 1], closest[3 * i + 2]);
        EXPECT_LE((xi - ci).norm(), tol) << "node " << tags[i] << " off entity (" << dim << ", "
                                         << e.second << ")";
        ++checked;
      }
      if (p.size() == dim * tags.size()) {
        ::gmsh::model::getValue(dim, e.second, p, value);
        for (std::size_t i = 0; i < tags.size(); ++i) {
          const Eigen::Vector3d xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
          const Eigen::Vector3d vi(value[3 * i], value[3 * i + 1], value[3 * i + 2]);
          EXPECT_LE((xi - vi).norm(), tol) << "node " << tags[i] << " param inconsistent on ("
                                           << dim << ", " << e.second << ")";
          ++params;
        }
      }
    }
  }
  if (with_param) *with_param = params;
  return checked;
}

// Quality of the model's hexes as they are in Gmsh now.
inline QualityStats model_quality() {
  const gmsh::ModelMesh mm = gmsh::read_model_mesh();
  return quality_stats(mm.mesh);
}

// Node positions by tag, for before/after comparisons.
inline std::map<std::size_t, Eigen::Vector3d> node_positions() {
  std::vector<std::size_t> tags;
  std::vector<double> x, p;
  ::gmsh::model::mesh::getNodes(tags, x, p, -1, -1, false, false);
  std::map<std::size_t, Eigen::Vector3d> out;
  for (std::size_t i = 0; i < tags.size(); ++i) out[tags[i]] = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
  return out;
}

}  // namespace hexframe::test
