// The Gmsh layer's translation, without the core's numerics: classification
// from Gmsh's entities, CAD queries and their orientation, write-back with
// parametric coordinates (through substitute optimizers), discrete and
// partitioned models, locked nodes of mixed meshes.
#include <Eigen/Geometry>
#include <algorithm>
#include <string>
#include <set>

#include "gmsh_plugin/gmsh_fixtures.h"
#include "hexframe_gmsh/cad_surface.h"
#include "hexframe_gmsh/model_mesh.h"
#include "hexframe_gmsh/optimize.h"

namespace hexframe::test {
namespace {

namespace hg = hexframe::gmsh;

using GmshTranslation = GmshTest;

Report identity_core(HexMesh& mesh, const Options&, const ProgressFn&, const BoundaryClasses*,
                     const ReferenceSurface*) {
  Report r;
  r.nhexes = mesh.nhexes();
  r.nverts = mesh.nverts();
  return r;
}

TEST_F(GmshTranslation, ClassesFollowGmshEntities) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const hg::ModelMesh mm = hg::read_model_mesh();
  ASSERT_GT(mm.mesh.nhexes(), 100);

  // Every hex node of each entity gets the class of the entity's dimension.
  const VertClass expected[4] = {VertClass::Corner, VertClass::Feature, VertClass::Surface,
                                 VertClass::Interior};
  std::map<std::size_t, int> index;
  for (int v = 0; v < mm.mesh.nverts(); ++v) index[mm.node_tags[v]] = v;
  int seen = 0;
  for (int dim = 0; dim <= 3; ++dim) {
    ::gmsh::vectorpair ents;
    ::gmsh::model::getEntities(ents, dim);
    for (const auto& e : ents) {
      std::vector<std::size_t> tags;
      std::vector<double> x, p;
      ::gmsh::model::mesh::getNodes(tags, x, p, dim, e.second, false, false);
      for (std::size_t i = 0; i < tags.size(); ++i) {
        auto it = index.find(tags[i]);
        if (it == index.end()) continue;
        const int v = it->second;
        ++seen;
        EXPECT_EQ(mm.mesh.points[v], Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]));
        EXPECT_EQ(mm.classes.vert_class[v], expected[dim]) << "node " << tags[i];
        EXPECT_EQ(mm.entity[v].dim, dim);
        EXPECT_EQ(mm.entity[v].tag, e.second);
        if (dim == 1) {
          EXPECT_EQ(mm.curve_tag[mm.classes.vert_entity[v]], e.second);
        }
        if (dim == 2) {
          EXPECT_EQ(mm.patch_tag[mm.classes.vert_entity[v]], e.second);
        }
      }
    }
  }
  EXPECT_EQ(seen, mm.mesh.nverts());
  EXPECT_EQ(mm.classes.npatches, 7);  // 6 box faces and the hole's wall
  EXPECT_EQ(mm.classes.ncurves, 15);

  // Each boundary quad's patch is the surface its surface nodes are on, and
  // every vertex of the quad lies on that surface.
  ASSERT_EQ(static_cast<int>(mm.classes.quad_patch.size()), mm.topo.nboundary());
  for (int q = 0; q < mm.topo.nboundary(); ++q) {
    const int patch = mm.classes.quad_patch[q];
    ASSERT_GE(patch, 0);
    const int tag = mm.patch_tag[patch];
    ASSERT_GT(tag, 0);
    for (int v : mm.topo.boundary[q].verts) {
      if (mm.entity[v].dim == 2) {
        EXPECT_EQ(mm.entity[v].tag, tag);
      }
      std::vector<double> closest, uv;
      const auto& p = mm.mesh.points[v];
      ::gmsh::model::getClosestPoint(2, tag, {p.x(), p.y(), p.z()}, closest, uv);
      EXPECT_LT((Eigen::Vector3d(closest[0], closest[1], closest[2]) - p).norm(), 1e-9);
    }
  }
  EXPECT_TRUE(mm.periodic.empty());
  EXPECT_EQ(mm.nlocked, 0);
  EXPECT_FALSE(mm.partitioned);
}

TEST_F(GmshTranslation, CadQueriesAnswerWithOutwardNormals) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const hg::ModelMesh mm = hg::read_model_mesh();
  const hg::CadSurface cad(mm);
  EXPECT_EQ(cad.n_mesh_only_patches(), 0);
  EXPECT_EQ(cad.n_mesh_only_curves(), 0);
  EXPECT_TRUE(cad.any_cad());

  const Eigen::Vector3d centre(1, 0.5, 0.5);
  for (int v = 0; v < mm.mesh.nverts(); ++v) {
    const Eigen::Vector3d& p = mm.mesh.points[v];
    if (mm.classes.vert_class[v] == VertClass::Surface) {
      const int patch = mm.classes.vert_entity[v];
      // A point lifted off the surface comes back to the node.
      const SurfacePoint on = cad.closest_on_patch(patch, p);
      EXPECT_LT((on.point - p).norm(), 1e-9);
      const SurfacePoint off = cad.closest_on_patch(patch, p + 0.01 * on.direction);
      EXPECT_LT((off.point - p).norm(), 1e-9);
      EXPECT_NEAR(on.direction.norm(), 1.0, 1e-12);
      // Outward: box faces point away from the centre, the hole's wall
      // toward the axis.
      const Eigen::Vector3d radial(p.x() - 1, p.y() - 0.5, 0);
      const bool on_hole = std::abs(radial.norm() - 0.25) < 1e-9;
      if (on_hole) {
        EXPECT_LT(on.direction.dot(radial), -0.99 * radial.norm()) << "hole normal at " << p.transpose();
      } else {
        EXPECT_GT(on.direction.dot(p - centre), 0) << "box normal at " << p.transpose();
      }
    } else if (mm.classes.vert_class[v] == VertClass::Feature) {
      const int curve = mm.classes.vert_entity[v];
      const SurfacePoint on = cad.closest_on_curve(curve, p);
      EXPECT_LT((on.point - p).norm(), 1e-9);
      EXPECT_NEAR(on.direction.norm(), 1.0, 1e-12);
      // Off the curve, perpendicular to the tangent: back to the node.
      const Eigen::Vector3d any = std::abs(on.direction.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                                    : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d perp = on.direction.cross(any).normalized();
      const SurfacePoint off = cad.closest_on_curve(curve, p + 1e-3 * perp);
      EXPECT_LT((off.point - p).norm(), 1e-6);
    }
  }
}

// Closed-form answers agree with Gmsh's own at points near the surface and
// curve nodes (every third node, moved by up to 0.03). Points whose closest
// point Gmsh cannot parametrize (past a trimmed face's bounds: it throws)
// are skipped; at least 90% must be compared.
void expect_closed_forms_agree_with_gmsh(const hg::ModelMesh& mm, const hg::CadSurface& cad) {
  int compared = 0, skipped = 0;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  for (int v = 0; v < mm.mesh.nverts(); v += 3) {
    const VertClass c = mm.classes.vert_class[v];
    if (c != VertClass::Surface && c != VertClass::Feature) continue;
    const Eigen::Vector3d p = mm.mesh.points[v] + Eigen::Vector3d(u(rng), u(rng), u(rng));
    const int id = mm.classes.vert_entity[v];
    const int dim = c == VertClass::Surface ? 2 : 1;
    const int tag = dim == 2 ? mm.patch_tag[id] : mm.curve_tag[id];
    const SurfacePoint mine = dim == 2 ? cad.closest_on_patch(id, p) : cad.closest_on_curve(id, p);
    std::vector<double> closest, param, dir;
    ::gmsh::model::getClosestPoint(dim, tag, {p.x(), p.y(), p.z()}, closest, param);
    try {
      ::gmsh::model::getParametrization(dim, tag, closest, param);
    } catch (...) {
      ++skipped;
      continue;
    }
    ++compared;
    if (dim == 2) {
      ::gmsh::model::getNormal(tag, param, dir);
    } else {
      ::gmsh::model::getDerivative(1, tag, param, dir);
    }
    const Eigen::Vector3d gp(closest[0], closest[1], closest[2]);
    const Eigen::Vector3d gd = Eigen::Vector3d(dir[0], dir[1], dir[2]).normalized();
    EXPECT_LT((mine.point - gp).norm(), 1e-9) << "dim " << dim << " tag " << tag;
    const double dot = mine.direction.dot(gd);
    if (dim == 2) {
      EXPECT_NEAR(std::abs(dot), 1.0, 1e-9) << "tag " << tag;
      EXPECT_EQ(dot > 0 ? 1 : -1, cad.patch_sign(id)) << "tag " << tag;
    } else {
      EXPECT_NEAR(dot, 1.0, 1e-9) << "curve " << tag;  // same sense as dC/dt
    }
  }
  EXPECT_GE(compared, 9 * (compared + skipped) / 10) << skipped << " points skipped";
  EXPECT_GT(compared, 50);
}

TEST_F(GmshTranslation, ClosedFormsAgreeWithGmsh) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const hg::ModelMesh mm = hg::read_model_mesh();
  const hg::CadSurface cad(mm);
  EXPECT_EQ(cad.n_closed_form_patches(), 7);  // 6 planes and the cylinder
  EXPECT_EQ(cad.n_closed_form_curves(), 15);  // 12 box edges, 2 circles, the seam line
  expect_closed_forms_agree_with_gmsh(mm, cad);
}

TEST_F(GmshTranslation, TorusFilletInClosedForm) {
  make_filleted_hub();
  std::vector<std::string> types;
  ::gmsh::vectorpair surfaces;
  ::gmsh::model::getEntities(surfaces, 2);
  for (const auto& [dim, tag] : surfaces) {
    std::string type;
    ::gmsh::model::getType(dim, tag, type);
    types.push_back(type);
  }
  ASSERT_EQ(std::count(types.begin(), types.end(), "Torus"), 1);
  mesh_subdivision(0.15);
  const hg::ModelMesh mm = hg::read_model_mesh();
  const hg::CadSurface cad(mm);
  // Every patch is a plane, a cylinder or the torus.
  EXPECT_EQ(cad.n_closed_form_patches(), static_cast<int>(types.size()));
  expect_closed_forms_agree_with_gmsh(mm, cad);
}

TEST_F(GmshTranslation, IdentityWritesNothing) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const auto before = node_positions();
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info, &identity_core);
  EXPECT_EQ(info.nodes_written, 0);
  EXPECT_FALSE(r.kept_input);
  EXPECT_EQ(r.input.min_sj, r.output.min_sj);
  EXPECT_EQ(node_positions(), before);
  EXPECT_EQ(info.nhexes, r.nhexes);
  EXPECT_EQ(info.corners + info.features + info.surfaces + info.interior + info.fixed, info.nverts);
}

// A stand-in optimizer that puts interior nodes back where they were before
// a perturbation and slides every surface/feature node along its CAD, a
// little off it: the layer must snap them back with consistent parameters.
struct RestoreAndSlide {
  std::map<std::size_t, Eigen::Vector3d> original;  // by node tag
  const hg::ModelMesh* tags = nullptr;
  Report operator()(HexMesh& mesh, const Options&, const ProgressFn&, const BoundaryClasses* bc,
                    const ReferenceSurface* surface) const {
    const hg::ModelMesh mm = hg::read_model_mesh();  // same numbering
    for (int v = 0; v < mesh.nverts(); ++v) {
      const Eigen::Vector3d p = mesh.points[v];
      switch (bc->vert_class[v]) {
        case VertClass::Interior: mesh.points[v] = original.at(mm.node_tags[v]); break;
        case VertClass::Surface: {
          const SurfacePoint sp = surface->closest_on_patch(bc->vert_entity[v], p);
          const Eigen::Vector3d t = sp.direction.unitOrthogonal();
          mesh.points[v] = p + 2e-3 * t + 1e-3 * sp.direction;
          break;
        }
        case VertClass::Feature: {
          const SurfacePoint sp = surface->closest_on_curve(bc->vert_entity[v], p);
          mesh.points[v] = p + 2e-3 * sp.direction + 1e-3 * sp.direction.unitOrthogonal();
          break;
        }
        default: break;
      }
    }
    Report r;
    r.nhexes = mesh.nhexes();
    return r;
  }
};

TEST_F(GmshTranslation, WriteBackSnapsToCadWithParameters) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  RestoreAndSlide core;
  core.original = node_positions();
  perturb_volume_nodes(0.25, 0.3, 7);
  const QualityStats perturbed = model_quality();
  hg::RunInfo info;
  Options strict;
  strict.max_boundary_deviation = 0;  // no node may leave the CAD
  const Report r = hg::optimize(strict, {}, &info, std::ref(core));
  ASSERT_FALSE(r.kept_input) << r.message;
  EXPECT_EQ(info.nodes_off_cad, 0);
  EXPECT_GT(info.nodes_written, info.interior);
  EXPECT_EQ(info.nodes_unparametrized, 0);
  EXPECT_GT(r.output.min_sj, perturbed.min_sj);
  int with_param = 0;
  const int checked = expect_nodes_on_cad(1e-9, &with_param);
  EXPECT_GT(checked, info.surfaces);
  EXPECT_EQ(with_param, checked);  // every curve/surface node has uv/t
  // Surface nodes really moved along the surface.
  const auto after = node_positions();
  int slid = 0;
  for (const auto& [tag, p] : after)
    if ((p - core.original.at(tag)).norm() > 1e-4) ++slid;
  EXPECT_GT(slid, info.surfaces / 2);
  // The reported output is what Gmsh holds now.
  EXPECT_NEAR(model_quality().min_sj, r.output.min_sj, 1e-12);
}

TEST_F(GmshTranslation, NodePushedPastAFaceEdgeComesBackOntoTheFace) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const auto original = node_positions();
  perturb_volume_nodes(0.25, 0.3, 3);
  // The surface node of the y = 0 face nearest to its x = 2 edge.
  const hg::ModelMesh mm = hg::read_model_mesh();
  int target = -1;
  for (int v = 0; v < mm.mesh.nverts(); ++v) {
    const Eigen::Vector3d& p = mm.mesh.points[v];
    if (mm.classes.vert_class[v] == VertClass::Surface && std::abs(p.y()) < 1e-12 &&
        (target < 0 || p.x() > mm.mesh.points[target].x()))
      target = v;
  }
  ASSERT_GE(target, 0);
  const std::size_t tag = mm.node_tags[target];
  const double push = 2.0 - mm.mesh.points[target].x() + 0.02;
  auto core = [&](HexMesh& mesh, const Options&, const ProgressFn&, const BoundaryClasses* bc,
                  const ReferenceSurface*) {
    for (int v = 0; v < mesh.nverts(); ++v)
      if (bc->vert_class[v] == VertClass::Interior) mesh.points[v] = original.at(mm.node_tags[v]);
    mesh.points[target].x() += push;  // 0.02 past the face's edge
    return Report{};
  };
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info, core);
  ASSERT_FALSE(r.kept_input) << r.message;
  EXPECT_EQ(info.nodes_unparametrized, 0);
  const Eigen::Vector3d p = node_positions().at(tag);
  EXPECT_LE(p.x(), 2.0 + 1e-9);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  int with_param = 0;
  const int checked = expect_nodes_on_cad(1e-9, &with_param);
  EXPECT_EQ(with_param, checked);
}

// The unit cylinder along z, over `angle` (OpenCASCADE), subdivided at
// 0.25 with its volume nodes perturbed: the curved-face Surface node,
// away from the ends, that minimizes key(x, y) is moved to (x, y) at its
// height by a substitute core (volume nodes back where they were), every
// node kept on the CAD. Returns the target's height and the position Gmsh
// holds for it after the write-back.
template <typename Key>
std::pair<double, Eigen::Vector3d> snap_one_cylinder_node(double angle, unsigned seed, Key key,
                                                          double x, double y) {
  ::gmsh::model::add("cylinder");
  ::gmsh::model::occ::addCylinder(0, 0, 0, 0, 0, 1, 1, -1, angle);
  ::gmsh::model::occ::synchronize();
  mesh_subdivision(0.25);
  const auto original = node_positions();
  perturb_volume_nodes(0.2, 0.25, seed);
  const hg::ModelMesh mm = hg::read_model_mesh();
  int target = -1;
  double best = 1e300;
  for (int v = 0; v < mm.mesh.nverts(); ++v) {
    const Eigen::Vector3d& p = mm.mesh.points[v];
    const bool curved = std::abs(p.head<2>().norm() - 1) < 1e-9;
    if (!curved || mm.classes.vert_class[v] != VertClass::Surface || p.z() < 0.2 || p.z() > 0.8) continue;
    const double k = key(p.x(), p.y());
    if (k < best) {
      best = k;
      target = v;
    }
  }
  EXPECT_GE(target, 0);
  if (target < 0) return {0, Eigen::Vector3d::Zero()};
  const double z = mm.mesh.points[target].z();
  auto core = [&](HexMesh& mesh, const Options&, const ProgressFn&, const BoundaryClasses* bc,
                  const ReferenceSurface*) {
    for (int v = 0; v < mesh.nverts(); ++v)
      if (bc->vert_class[v] == VertClass::Interior) mesh.points[v] = original.at(mm.node_tags[v]);
    mesh.points[target] = Eigen::Vector3d(x, y, z);
    return Report{};
  };
  Options strict;
  strict.max_boundary_deviation = 0;
  hg::RunInfo info;
  const Report r = hg::optimize(strict, {}, &info, core);
  EXPECT_FALSE(r.kept_input) << r.message;
  int with_param = 0;
  EXPECT_EQ(expect_nodes_on_cad(1e-9, &with_param), with_param);
  return {z, node_positions().at(mm.node_tags[target])};
}

// A node whose closest point on its trimmed face lies on the face's edge:
// the half-cylinder's curved face (u in [0, pi]) and its node nearest the
// y = 0 edge at x = 1, moved below that edge, inside the radius. Gmsh
// 4.8.4's getClosestPoint answers with u wrapped by the trimmed range
// (pi - theta, the far side of the face); the snap must land on the edge.
TEST_F(GmshTranslation, NodeBeyondATrimmedFaceSnapsToItsEdgeNotItsFarSide) {
  const double theta = 0.3;
  const auto [z, p] = snap_one_cylinder_node(
      M_PI, 5, [](double x, double y) { return y > 1e-9 && x > 0 ? y : 1e300; }, 0.9 * std::cos(theta),
      -0.9 * std::sin(theta));
  EXPECT_LT((p - Eigen::Vector3d(1, 0, z)).norm(), 1e-6) << p.transpose();
}

// A node moved across the seam of a full cylinder (u in [0, 2 pi], closed):
// the snap carries it over the seam to its closest point instead of holding
// it at the seam. The node of smallest positive angle, moved to -0.2.
TEST_F(GmshTranslation, NodeMovedAcrossACylindersSeamSnapsToItsClosestPoint) {
  const double theta = -0.2;
  const auto [z, p] = snap_one_cylinder_node(
      2 * M_PI, 9,
      [](double x, double y) {
        const double a = std::atan2(y, x);
        return a > 1e-9 ? a : 1e300;
      },
      0.9 * std::cos(theta), 0.9 * std::sin(theta));
  EXPECT_LT((p - Eigen::Vector3d(std::cos(theta), std::sin(theta), z)).norm(), 1e-6) << p.transpose();
}

TEST_F(GmshTranslation, WorseResultIsNotWritten) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const auto before = node_positions();
  auto crush = [](HexMesh& mesh, const Options&, const ProgressFn&, const BoundaryClasses* bc,
                  const ReferenceSurface*) {
    for (int v = 0; v < mesh.nverts(); ++v)
      if (bc->vert_class[v] == VertClass::Interior) mesh.points[v] = Eigen::Vector3d(1, 0.1, 0.5);
    return Report{};
  };
  hg::RunInfo info;
  const Report r = hg::optimize(Options{}, {}, &info, crush);
  EXPECT_TRUE(r.kept_input);
  EXPECT_EQ(info.nodes_written, 0);
  EXPECT_EQ(node_positions(), before);
}

TEST_F(GmshTranslation, DiscreteModelUsesMeshReference) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const std::string path = ::testing::TempDir() + "/hexframe_gmsh_discrete.msh";
  ::gmsh::write(path);
  ::gmsh::clear();
  ::gmsh::open(path);
  std::string type;
  ::gmsh::model::getType(2, 1, type);
  EXPECT_EQ(type, "Discrete surface");
  const hg::ModelMesh mm = hg::read_model_mesh();
  EXPECT_EQ(mm.classes.npatches, 7);
  EXPECT_EQ(mm.classes.ncurves, 15);
  const hg::CadSurface cad(mm);
  EXPECT_FALSE(cad.any_cad());
  EXPECT_EQ(cad.n_mesh_only_patches(), mm.classes.npatches);
  EXPECT_EQ(cad.n_mesh_only_curves(), mm.classes.ncurves);
  // The mesh reference answers: a node lifted off a plane comes back to it.
  for (int v = 0; v < mm.mesh.nverts(); ++v) {
    if (mm.classes.vert_class[v] != VertClass::Surface) continue;
    const Eigen::Vector3d& p = mm.mesh.points[v];
    if (std::abs(p.x()) > 1e-12) continue;  // the x = 0 face
    const SurfacePoint sp = cad.closest_on_patch(mm.classes.vert_entity[v], p + Eigen::Vector3d(0.01, 0, 0));
    EXPECT_NEAR(sp.point.x(), 0.0, 1e-12);
    EXPECT_NEAR(sp.direction.x(), -1.0, 1e-9);
  }
  hg::RunInfo info;
  hg::optimize(Options{}, {}, &info, &identity_core);
  EXPECT_TRUE(info.discrete);
  std::remove(path.c_str());
}

TEST_F(GmshTranslation, PartitionEntitiesResolveToParents) {
  make_box_minus_cylinder();
  mesh_subdivision(0.3);
  const hg::ModelMesh whole = hg::read_model_mesh();
  ::gmsh::model::mesh::partition(2);
  const hg::ModelMesh parts = hg::read_model_mesh();
  EXPECT_TRUE(parts.partitioned);
  ASSERT_EQ(parts.node_tags, whole.node_tags);
  EXPECT_EQ(parts.mesh.nhexes(), whole.mesh.nhexes());
  for (int v = 0; v < whole.mesh.nverts(); ++v) {
    EXPECT_EQ(parts.entity[v].dim, whole.entity[v].dim) << "node " << whole.node_tags[v];
    EXPECT_EQ(parts.entity[v].tag, whole.entity[v].tag) << "node " << whole.node_tags[v];
    EXPECT_EQ(parts.classes.vert_class[v], whole.classes.vert_class[v]);
  }
  std::set<int> tags(parts.mesh.hex_tags.begin(), parts.mesh.hex_tags.end());
  EXPECT_EQ(tags, std::set<int>{1});
  const hg::CadSurface cad(parts);
  EXPECT_EQ(cad.n_mesh_only_patches(), 0);
}

TEST_F(GmshTranslation, NodesSharedWithTetsAreLocked) {
  // Two boxes glued by a face: one transfinite (hexes), one meshed with tets.
  ::gmsh::model::add("mixed");
  ::gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1, 1);
  ::gmsh::model::occ::addBox(1, 0, 0, 1, 1, 1, 2);
  ::gmsh::vectorpair out;
  std::vector<::gmsh::vectorpair> map;
  ::gmsh::model::occ::fragment({{3, 1}}, {{3, 2}}, out, map);
  ::gmsh::model::occ::synchronize();
  ::gmsh::vectorpair surfaces, curves;
  ::gmsh::model::getEntities(curves, 1);
  for (const auto& c : curves) ::gmsh::model::mesh::setTransfiniteCurve(c.second, 5);
  ::gmsh::model::getEntities(surfaces, 2);
  for (const auto& s : surfaces) {
    ::gmsh::model::mesh::setTransfiniteSurface(s.second);
    ::gmsh::model::mesh::setRecombine(2, s.second);
  }
  ::gmsh::model::mesh::setTransfiniteVolume(1);
  ::gmsh::model::mesh::generate(3);
  std::vector<int> types;
  ::gmsh::model::mesh::getElementTypes(types, 3);
  ASSERT_GE(types.size(), 2u) << "expected hexes and other 3D types (tets, pyramids)";
  const hg::ModelMesh mm = hg::read_model_mesh();
  EXPECT_EQ(mm.mesh.nhexes(), 64);
  // The shared face x = 1 has 5 x 5 nodes: all locked and Fixed.
  EXPECT_EQ(mm.nlocked, 25);
  for (int v = 0; v < mm.mesh.nverts(); ++v) {
    const bool shared = std::abs(mm.mesh.points[v].x() - 1) < 1e-12;
    EXPECT_EQ(mm.mesh.vert_is_locked(v), shared);
    if (shared) {
      EXPECT_EQ(mm.classes.vert_class[v], VertClass::Fixed);
    }
  }
}

TEST_F(GmshTranslation, ErrorsAreClearAndLeaveGmshUsable) {
  ::gmsh::model::add("empty");
  ::gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1);
  ::gmsh::model::occ::synchronize();
  try {
    hg::optimize(Options{}, {}, nullptr, &identity_core);
    FAIL() << "no hexes must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no 8-node hexahedra"), std::string::npos) << e.what();
  }
  // Gmsh still answers afterwards.
  make_transfinite_box(2);
  hg::RunInfo info;
  hg::optimize(Options{}, {}, &info, &identity_core);
  EXPECT_EQ(info.nhexes, 8);
}

TEST(GmshNotInitialized, Throws) {
  EXPECT_THROW(hg::optimize(Options{}, {}, nullptr, &identity_core), Error);
}

}  // namespace
}  // namespace hexframe::test
