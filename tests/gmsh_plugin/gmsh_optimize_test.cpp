// hexframe::gmsh::optimize end to end with the core's optimizer, on models
// the Gmsh API builds and meshes: quality raised with every node kept on its
// CAD entity, perturbed transfinite box made valid, periodicity kept,
// physical groups and entity tags unchanged through gmsh::write.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "gmsh_plugin/gmsh_fixtures.h"
#include "hexframe_gmsh/optimize.h"

namespace hexframe::test {
namespace {

namespace hg = hexframe::gmsh;

using GmshOptimize = GmshTest;

TEST_F(GmshOptimize, BoxMinusCylinderSubdivisionImprovesOnCad) {
  make_box_minus_cylinder();
  mesh_subdivision(0.35);
  const QualityStats before = model_quality();
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info);
  EXPECT_FALSE(info.discrete);
  EXPECT_EQ(info.mesh_only_patches, 0);
  EXPECT_EQ(r.input.min_sj, before.min_sj);
  EXPECT_EQ(r.output.inverted, 0);
  EXPECT_GT(r.output.min_sj, before.min_sj) << r.message;
  EXPECT_GT(info.nodes_written, 0);
  EXPECT_EQ(info.nodes_unparametrized, 0);
  int with_param = 0;
  const int checked = expect_nodes_on_cad(1e-9, &with_param);
  EXPECT_EQ(with_param, checked);
  // What the report says is what Gmsh holds.
  const QualityStats after = model_quality();
  EXPECT_NEAR(after.min_sj, r.output.min_sj, 1e-12);
  EXPECT_EQ(after.inverted, 0);
}

TEST_F(GmshOptimize, PerturbedTransfiniteBoxComesBackValid) {
  make_transfinite_box(6);
  perturb_volume_nodes(0.45, 1.0 / 6, 11);
  const QualityStats before = model_quality();
  ASSERT_GT(before.inverted, 0) << "the perturbation must invert some hexes";
  const auto boundary_before = node_positions();
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info);
  EXPECT_EQ(r.output.inverted, 0) << r.message;
  EXPECT_EQ(model_quality().inverted, 0);
  EXPECT_GT(r.output.min_sj, 0.2);
  expect_nodes_on_cad(1e-9);
  // Box faces stay planar: nodes on x = 0 stay there, and so on.
  for (const auto& [tag, p] : node_positions()) {
    const Eigen::Vector3d& q = boundary_before.at(tag);
    for (int d = 0; d < 3; ++d)
      if (q[d] == 0.0 || q[d] == 1.0) {
        EXPECT_NEAR(p[d], q[d], 1e-12) << "node " << tag;
      }
  }
}

// The box's x = 1 face as the periodic image of x = 0 (translation by +x):
// Gmsh 4.8.4 keeps no node correspondence for transfinite or subdivided
// periodic faces, so the mesh is written, given a $Periodic section, and
// merged back onto the same OpenCASCADE box.
int face_at_x(double x) {
  ::gmsh::vectorpair s;
  ::gmsh::model::getEntitiesInBoundingBox(x - 1e-3, -1e-3, -1e-3, x + 1e-3, 1.001, 1.001, s, 2);
  return s.at(0).second;
}

void make_periodic_box(const std::string& path) {
  make_transfinite_box(6);
  const int f0 = face_at_x(0), f1 = face_at_x(1);
  ::gmsh::write(path);
  std::vector<std::size_t> t0, t1;
  std::vector<double> x0, x1, p;
  ::gmsh::model::mesh::getNodes(t0, x0, p, 2, f0, true, false);
  ::gmsh::model::mesh::getNodes(t1, x1, p, 2, f1, true, false);
  std::ostringstream per;
  per << "$Periodic\n1\n2 " << f1 << " " << f0 << "\n16 1 0 0 1 0 1 0 0 0 0 1 0 0 0 0 1\n" << t1.size() << "\n";
  for (std::size_t i = 0; i < t1.size(); ++i) {
    std::size_t best = 0;
    double dbest = 1e300;
    for (std::size_t j = 0; j < t0.size(); ++j) {
      const double d = std::abs(x1[3 * i] - 1 - x0[3 * j]) + std::abs(x1[3 * i + 1] - x0[3 * j + 1]) +
                       std::abs(x1[3 * i + 2] - x0[3 * j + 2]);
      if (d < dbest) {
        dbest = d;
        best = j;
      }
    }
    per << t1[i] << " " << t0[best] << "\n";
  }
  per << "$EndPeriodic\n";
  std::ofstream(path, std::ios::app) << per.str();
  ::gmsh::clear();
  ::gmsh::model::add("periodic_box");
  ::gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1);
  ::gmsh::model::occ::synchronize();
  ::gmsh::merge(path);
}

TEST_F(GmshOptimize, PeriodicBoxKeepsPeriodicity) {
  const std::string path = ::testing::TempDir() + "/hexframe_gmsh_periodic.msh";
  make_periodic_box(path);
  const int f0 = face_at_x(0), f1 = face_at_x(1);
  int master = -1;
  std::vector<std::size_t> slaves, masters;
  std::vector<double> affine;
  ::gmsh::model::mesh::getPeriodicNodes(2, f1, master, slaves, masters, affine);
  ASSERT_EQ(master, f0);
  ASSERT_EQ(slaves.size(), 49u);

  // Break the master face's mesh in its plane, and the interior.
  {
    std::vector<std::size_t> tags;
    std::vector<double> x, p;
    ::gmsh::model::mesh::getNodes(tags, x, p, 2, f0, false, false);
    for (std::size_t i = 0; i < tags.size(); ++i)
      ::gmsh::model::mesh::setNode(tags[i], {x[3 * i], x[3 * i + 1] + 0.05 * ((i % 3) - 1.0),
                                             x[3 * i + 2] + 0.04 * ((i % 2) - 0.5)}, {});
  }
  perturb_volume_nodes(0.3, 1.0 / 6, 5);
  const auto perturbed = node_positions();

  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info);
  EXPECT_EQ(info.periodic_slaves, 49);
  EXPECT_TRUE(info.periodic_second_pass);
  EXPECT_FALSE(r.kept_input) << r.message;
  EXPECT_EQ(r.output.inverted, 0);
  const auto after = node_positions();
  int masters_moved = 0;
  for (std::size_t i = 0; i < slaves.size(); ++i) {
    const Eigen::Vector3d& s = after.at(slaves[i]);
    const Eigen::Vector3d& m = after.at(masters[i]);
    EXPECT_LT((s - (m + Eigen::Vector3d(1, 0, 0))).norm(), 1e-12) << "slave " << slaves[i];
    if ((m - perturbed.at(masters[i])).norm() > 1e-6) ++masters_moved;
  }
  EXPECT_GT(masters_moved, 0);
  expect_nodes_on_cad(1e-9);
  std::remove(path.c_str());
}

TEST_F(GmshOptimize, PhysicalGroupsAndTagsUnchangedAfterWrite) {
  make_box_minus_cylinder();
  ::gmsh::model::addPhysicalGroup(3, {1}, 10);
  ::gmsh::model::setPhysicalName(3, 10, "part");
  ::gmsh::model::addPhysicalGroup(2, {7}, 20);
  ::gmsh::model::setPhysicalName(2, 20, "hole");
  mesh_subdivision(0.4);
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info);
  ASSERT_GT(info.nodes_written, 0) << r.message;

  ::gmsh::vectorpair ents_before, groups_before;
  ::gmsh::model::getEntities(ents_before);
  ::gmsh::model::getPhysicalGroups(groups_before);
  std::vector<std::size_t> hexes_before, hex_nodes_before;
  ::gmsh::model::mesh::getElementsByType(5, hexes_before, hex_nodes_before);
  const auto positions = node_positions();

  const std::string path = ::testing::TempDir() + "/hexframe_gmsh_groups.msh";
  ::gmsh::write(path);
  ::gmsh::clear();
  ::gmsh::open(path);
  ::gmsh::vectorpair ents_after, groups_after;
  ::gmsh::model::getEntities(ents_after);
  ::gmsh::model::getPhysicalGroups(groups_after);
  EXPECT_EQ(ents_after, ents_before);
  EXPECT_EQ(groups_after, groups_before);
  std::string name;
  ::gmsh::model::getPhysicalName(3, 10, name);
  EXPECT_EQ(name, "part");
  ::gmsh::model::getPhysicalName(2, 20, name);
  EXPECT_EQ(name, "hole");
  std::vector<std::size_t> hexes_after, hex_nodes_after;
  ::gmsh::model::mesh::getElementsByType(5, hexes_after, hex_nodes_after);
  EXPECT_EQ(hexes_after, hexes_before);
  EXPECT_EQ(hex_nodes_after, hex_nodes_before);
  // The written coordinates are the optimized ones (16 significant digits).
  for (const auto& [tag, p] : node_positions()) {
    auto it = positions.find(tag);
    if (it == positions.end()) continue;
    EXPECT_LT((p - it->second).norm(), 1e-13) << "node " << tag;
  }
  std::remove(path.c_str());
}

TEST_F(GmshOptimize, TwoVolumesKeepTheirInterface) {
  ::gmsh::model::add("two_boxes");
  ::gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1, 1);
  ::gmsh::model::occ::addBox(1, 0, 0, 1, 1, 1, 2);
  ::gmsh::vectorpair out;
  std::vector<::gmsh::vectorpair> map;
  ::gmsh::model::occ::fragment({{3, 1}}, {{3, 2}}, out, map);
  ::gmsh::model::occ::synchronize();
  mesh_subdivision(0.35);
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info);
  EXPECT_EQ(r.output.inverted, 0);
  EXPECT_GT(r.output.min_sj, r.input.min_sj);
  // The shared face x = 1 is an interior surface: its nodes stay on it.
  ::gmsh::vectorpair shared;
  ::gmsh::model::getEntitiesInBoundingBox(0.999, -0.01, -0.01, 1.001, 1.01, 1.01, shared, 2);
  ASSERT_EQ(shared.size(), 1u);
  std::vector<std::size_t> tags;
  std::vector<double> x, p;
  ::gmsh::model::mesh::getNodes(tags, x, p, 2, shared[0].second, false, false);
  ASSERT_FALSE(tags.empty());
  for (std::size_t i = 0; i < tags.size(); ++i) EXPECT_NEAR(x[3 * i], 1.0, 1e-12);
  // Each hex keeps its volume (hex_tags are the volume entities).
  std::vector<std::size_t> e1, n1, e2, n2;
  ::gmsh::model::mesh::getElementsByType(5, e1, n1, 1);
  ::gmsh::model::mesh::getElementsByType(5, e2, n2, 2);
  EXPECT_EQ(static_cast<int>(e1.size() + e2.size()), r.nhexes);
  expect_nodes_on_cad(1e-9);
}

TEST_F(GmshOptimize, PartitionedModelStaysOnTheParentsCad) {
  make_box_minus_cylinder();
  mesh_subdivision(0.4);
  ::gmsh::model::mesh::partition(2);
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info);
  EXPECT_TRUE(info.partitioned);
  EXPECT_EQ(info.mesh_only_patches, 0);
  EXPECT_EQ(info.nodes_unparametrized, 0);
  EXPECT_EQ(r.output.inverted, 0);
  EXPECT_GT(r.output.min_sj, r.input.min_sj);
  // Nodes of partition surfaces lie on their parent CAD surface.
  const double tol = 1e-9 * model_diagonal();
  ::gmsh::vectorpair surfaces;
  ::gmsh::model::getEntities(surfaces, 2);
  int checked = 0;
  for (const auto& s : surfaces) {
    int pdim = -1, ptag = -1;
    ::gmsh::model::getParent(2, s.second, pdim, ptag);
    if (pdim != 2) continue;
    std::vector<std::size_t> tags;
    std::vector<double> x, p, closest, uv;
    ::gmsh::model::mesh::getNodes(tags, x, p, 2, s.second, false, false);
    if (tags.empty()) continue;
    ::gmsh::model::getClosestPoint(2, ptag, x, closest, uv);
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(closest[i], x[i], tol);
    checked += static_cast<int>(tags.size());
  }
  EXPECT_GT(checked, 0);
}

TEST_F(GmshOptimize, DiscreteMshTakesTheMeshPath) {
  make_box_minus_cylinder();
  mesh_subdivision(0.4);
  const std::string path = ::testing::TempDir() + "/hexframe_gmsh_discrete2.msh";
  ::gmsh::write(path);
  ::gmsh::clear();
  ::gmsh::open(path);
  const auto before = node_positions();
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info);
  EXPECT_TRUE(info.discrete);
  EXPECT_EQ(r.output.inverted, 0);
  EXPECT_GE(r.output.min_sj, r.input.min_sj);
  // Nodes on the planar faces stay on their planes.
  for (const auto& [tag, p] : node_positions()) {
    const Eigen::Vector3d& q = before.at(tag);
    if (q.x() == 0.0 || q.x() == 2.0) {
      EXPECT_NEAR(p.x(), q.x(), 1e-9) << "node " << tag;
    }
    if (q.y() == 0.0 || q.y() == 1.0) {
      EXPECT_NEAR(p.y(), q.y(), 1e-9) << "node " << tag;
    }
    if (q.z() == 0.0 || q.z() == 1.0) {
      EXPECT_NEAR(p.z(), q.z(), 1e-9) << "node " << tag;
    }
  }
  std::remove(path.c_str());
}

// Issue 22, option (a): where a hex cannot be valid with every node on the
// CAD, nodes leave it within max_boundary_deviation, each one reported.
TEST_F(GmshOptimize, NodesLeaveTheCadWithinTheBoundToEndValid) {
  make_filleted_thin_plate();
  mesh_subdivision(0.3);
  const auto input = node_positions();
  Options strict;
  strict.max_boundary_deviation = 0;
  hg::RunInfo strict_info;
  const Report on_cad = hg::optimize(strict, {}, &strict_info);
  EXPECT_EQ(strict_info.nodes_off_cad, 0);
  ASSERT_GT(on_cad.output.inverted, 0) << "the part no longer needs nodes off the CAD: " << on_cad.message;
  expect_nodes_on_cad(1e-9);

  // The same mesh again, with the default bound.
  ::gmsh::model::mesh::clear();
  mesh_subdivision(0.3);
  ASSERT_EQ(node_positions(), input);
  const Options options;
  hg::RunInfo info;
  const Report r = hg::optimize(options, {}, &info);
  EXPECT_LT(r.output.inverted, on_cad.output.inverted) << r.message;
  EXPECT_EQ(r.output.inverted, 0) << r.message;
  ASSERT_GT(info.nodes_off_cad, 0);
  ASSERT_EQ(static_cast<int>(info.off_cad.size()), info.nodes_off_cad);
  EXPECT_NE(r.message.find(std::to_string(info.nodes_off_cad) + " nodes left the CAD"), std::string::npos)
      << r.message;
  // Each listed node is where the report says: off its entity by the
  // distance given, within the bound.
  const double diagonal = model_diagonal();
  const auto now = node_positions();
  double largest = 0;
  for (const hg::OffCadRecord& o : info.off_cad) {
    ASSERT_GE(o.dim, 0);
    ASSERT_LE(o.dim, 2);
    EXPECT_LE(o.distance, options.max_boundary_deviation * (1 + 1e-9));
    const Eigen::Vector3d x = now.at(o.node);
    // A node of a model point (the rescue's last level may move it) is
    // measured against the point itself.
    std::vector<double> closest, junk;
    if (o.dim == 0)
      ::gmsh::model::getValue(0, o.tag, {}, closest);
    else
      ::gmsh::model::getClosestPoint(o.dim, o.tag, {x.x(), x.y(), x.z()}, closest, junk);
    const double d = (x - Eigen::Vector3d(closest[0], closest[1], closest[2])).norm() / diagonal;
    EXPECT_NEAR(d, o.distance, 1e-6) << "node " << o.node;
    largest = std::max(largest, o.distance);
  }
  EXPECT_DOUBLE_EQ(info.cad_deviation, largest);
  EXPECT_DOUBLE_EQ(r.boundary_deviation, largest);
  // The report is what Gmsh holds.
  const QualityStats after = model_quality();
  EXPECT_EQ(after.inverted, r.output.inverted);
  EXPECT_NEAR(after.min_sj, r.output.min_sj, 1e-12);
}

// Issue 22 item 3: a result with fewer inverted hexes is written even when
// its minimum SJ is lower than the input's.
TEST_F(GmshOptimize, FewerInvertedWinsOverAHigherMinimum) {
  make_transfinite_box(4);
  const auto grid = node_positions();
  // Input: two interior nodes pushed past the plane of their neighbours
  // (t > h/3 along the diagonal inverts the hex on that side).
  std::vector<std::size_t> tags;
  std::vector<double> x, p;
  ::gmsh::model::mesh::getNodes(tags, x, p, 3, -1, false, false);
  ASSERT_GE(tags.size(), 27u);
  auto node_near = [&](double cx, double cy, double cz) {
    std::size_t best = 0;
    double bd = 1e300;
    for (std::size_t i = 0; i < tags.size(); ++i) {
      const double d = std::hypot(x[3 * i] - cx, x[3 * i + 1] - cy, x[3 * i + 2] - cz);
      if (d < bd) {
        bd = d;
        best = tags[i];
      }
    }
    return best;
  };
  const std::size_t a = node_near(0.25, 0.25, 0.25), b = node_near(0.75, 0.75, 0.75);
  auto shift = [&](std::size_t tag, const Eigen::Vector3d& d) {
    const Eigen::Vector3d q = grid.at(tag) + d;
    ::gmsh::model::mesh::setNode(tag, {q.x(), q.y(), q.z()}, {});
  };
  shift(a, {0.1, 0.1, 0.1});  // one hex, SJ about -0.36
  shift(b, {0.1, 0.1, 0.1});
  const QualityStats input = model_quality();
  // The "optimizer" fixes b and makes a worse: one inverted region fewer,
  // a lower minimum.
  auto fix_one = [&](HexMesh& mesh, const Options&, const ProgressFn&, const BoundaryClasses*,
                     const ReferenceSurface*) {
    const gmsh::ModelMesh mm = gmsh::read_model_mesh();
    for (int v = 0; v < mesh.nverts(); ++v) {
      if (mm.node_tags[v] == b) mesh.points[v] = grid.at(b);
      if (mm.node_tags[v] == a) mesh.points[v] = grid.at(a) + Eigen::Vector3d(0.15, 0.15, 0.15);
    }
    return Report{};
  };
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info, fix_one);
  ASSERT_LT(r.output.inverted, input.inverted) << r.message;
  ASSERT_LT(r.output.min_sj, input.min_sj) << "the test needs a lower minimum";
  EXPECT_FALSE(r.kept_input) << r.message;
  EXPECT_EQ(model_quality().inverted, r.output.inverted);
  // The list of remaining inverted hexes describes the nodes as written.
  EXPECT_EQ(static_cast<int>(r.remaining_inverted.size()), r.output.inverted);
}

}  // namespace
}  // namespace hexframe::test
