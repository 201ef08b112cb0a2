// classify_boundary on boxes, smooth curved parts, tagged regions, and the
// Corners / Fixed modes.
#include "hexframe/analysis/boundary.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "hexframe/io/by_extension.h"
#include "hexframe/io/file_io.h"
#include "hexframe/util/error.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

struct Counts {
  int surface = 0, feature = 0, corner = 0, fixed = 0, interior = 0;
};

Counts count_classes(const BoundaryClasses& c) {
  Counts n;
  for (VertClass k : c.vert_class) switch (k) {
      case VertClass::Surface: ++n.surface; break;
      case VertClass::Feature: ++n.feature; break;
      case VertClass::Corner: ++n.corner; break;
      case VertClass::Fixed: ++n.fixed; break;
      case VertClass::Interior: ++n.interior; break;
    }
  return n;
}

BoundaryClasses classify(const HexMesh& m, BoundaryOptions o = {}) {
  return classify_boundary(m, build_topology(m), o);
}

// A hollow cylinder: nr layers between radii 1 and 2, nt hexes around, nz
// layers of height 1 (a closed ring: no seam).
HexMesh make_ring(int nr, int nt, int nz) {
  HexMesh m;
  auto id = [&](int i, int j, int k) { return i + (nr + 1) * ((j % nt) + nt * k); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j < nt; ++j)
      for (int i = 0; i <= nr; ++i) {
        const double r = 1.0 + static_cast<double>(i) / nr, t = 2 * kPi * j / nt;
        m.points.emplace_back(r * std::cos(t), r * std::sin(t), k);
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nt; ++j)
      for (int i = 0; i < nr; ++i) {
        m.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                           id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                           id(i, j + 1, k + 1)});
        m.hex_tags.push_back(0);
      }
  return m;
}

// The boundary quads of a grid mesh whose vertices all lie on face `axis` = `value`.
std::vector<int> quads_on_plane(const HexMesh& m, const HexTopology& t, int axis, double value) {
  std::vector<int> out;
  for (int q = 0; q < t.nboundary(); ++q) {
    bool on = true;
    for (int v : t.boundary[q].verts) on = on && std::abs(m.points[v][axis] - value) < 1e-9;
    if (on) out.push_back(q);
  }
  return out;
}

// The rules of boundary.h, checked edge by edge and vertex by vertex against
// an independent re-derivation of the feature edges (angle and tags).
void expect_class_invariants(const HexMesh& m, const HexTopology& t, const BoundaryClasses& c,
                             double angle_deg, const std::string& name) {
  SCOPED_TRACE(name);
  const int nv = m.nverts(), nb = t.nboundary();
  ASSERT_EQ(static_cast<int>(c.vert_class.size()), nv);
  ASSERT_EQ(static_cast<int>(c.vert_entity.size()), nv);
  ASSERT_EQ(static_cast<int>(c.quad_patch.size()), nb);
  ASSERT_EQ(c.edge_curve.size(), c.feature_edges.size());
  std::set<int> patches(c.quad_patch.begin(), c.quad_patch.end());
  EXPECT_EQ(static_cast<int>(patches.size()), c.npatches);
  if (nb > 0) {
    EXPECT_EQ(*patches.begin(), 0);
    EXPECT_EQ(*patches.rbegin(), c.npatches - 1);
  }
  std::set<int> curves(c.edge_curve.begin(), c.edge_curve.end());
  EXPECT_EQ(static_cast<int>(curves.size()), c.ncurves);
  if (c.ncurves > 0) {
    EXPECT_EQ(*curves.begin(), 0);
    EXPECT_EQ(*curves.rbegin(), c.ncurves - 1);
  }
  // Boundary edges and their quads.
  std::map<std::array<int, 2>, std::vector<int>> edge_quads;
  for (int q = 0; q < nb; ++q)
    for (int i = 0; i < 4; ++i) {
      const int a = t.boundary[q].verts[i], b = t.boundary[q].verts[(i + 1) % 4];
      edge_quads[{std::min(a, b), std::max(a, b)}].push_back(q);
    }
  std::map<std::array<int, 4>, int> file_tag;
  for (size_t i = 0; i < m.quads.size(); ++i) {
    std::array<int, 4> key = m.quads[i];
    std::sort(key.begin(), key.end());
    const int tag = m.quad_tags.size() == m.quads.size() ? m.quad_tags[i] : 0;
    auto it = file_tag.find(key);
    if (it == file_tag.end() || tag < it->second) file_tag[key] = tag;
  }
  auto region = [&](int q) {
    std::array<int, 4> key = t.boundary[q].verts;
    std::sort(key.begin(), key.end());
    auto it = file_tag.find(key);
    return it == file_tag.end() ? std::make_pair(0, 0) : std::make_pair(1, it->second);
  };
  auto normal = [&](int q) {
    const auto& v = t.boundary[q].verts;
    return Vector3d((m.points[v[2]] - m.points[v[0]]).cross(m.points[v[3]] - m.points[v[1]]));
  };
  std::map<std::array<int, 2>, int> curve_of_edge;
  for (size_t e = 0; e < c.feature_edges.size(); ++e) curve_of_edge[c.feature_edges[e]] = c.edge_curve[e];
  std::vector<std::vector<std::array<int, 2>>> vert_features(nv);
  for (const auto& [edge, quads] : edge_quads) {
    bool feature = quads.size() != 2;
    if (!feature) {
      const Vector3d n0 = normal(quads[0]), n1 = normal(quads[1]);
      if (n0.norm() > 0 && n1.norm() > 0) {
        const double cosine = std::clamp(n0.normalized().dot(n1.normalized()), -1.0, 1.0);
        // Away from the threshold, where rounding could go either way.
        if (std::abs(std::acos(cosine) * 180 / kPi - angle_deg) < 1e-6) continue;
        feature = std::acos(cosine) * 180 / kPi > angle_deg;
      }
      const bool hex_tags = static_cast<int>(m.hex_tags.size()) == m.nhexes();
      feature = feature || region(quads[0]) != region(quads[1]) ||
                (hex_tags &&
                 m.hex_tags[t.boundary[quads[0]].hex] != m.hex_tags[t.boundary[quads[1]].hex]);
    }
    EXPECT_EQ(feature, curve_of_edge.count(edge) == 1) << edge[0] << "-" << edge[1];
    if (feature) {
      for (int v : edge) vert_features[v].push_back(edge);
    } else {
      EXPECT_EQ(c.quad_patch[quads[0]], c.quad_patch[quads[1]]);
    }
  }
  for (int v = 0; v < nv; ++v) {
    const VertClass k = c.vert_class[v];
    if (!t.vert_is_boundary[v] || t.vert_nhexes(v) == 0 || m.vert_is_locked(v)) continue;
    const auto& fe = vert_features[v];
    if (k == VertClass::Surface) {
      EXPECT_TRUE(fe.empty()) << v;
    } else if (k == VertClass::Feature) {
      ASSERT_EQ(fe.size(), 2u) << v;
      EXPECT_EQ(curve_of_edge[fe[0]], c.vert_entity[v]);
      EXPECT_EQ(curve_of_edge[fe[1]], c.vert_entity[v]);
    } else {
      EXPECT_EQ(k, VertClass::Corner) << v;
      EXPECT_FALSE(fe.empty()) << v;
      // On two feature edges only where the line turns.
      if (fe.size() == 2) {
        const int a = fe[0][0] == v ? fe[0][1] : fe[0][0], b = fe[1][0] == v ? fe[1][1] : fe[1][0];
        const Vector3d d0 = m.points[v] - m.points[a], d1 = m.points[b] - m.points[v];
        const double turn =
            std::acos(std::clamp(d0.normalized().dot(d1.normalized()), -1.0, 1.0)) * 180 / kPi;
        EXPECT_GT(turn, angle_deg - 1e-6) << v;
      }
    }
  }
}

TEST(ClassifyBoundary, GridBoxHasSixPatchesTwelveCurvesEightCorners) {
  const HexMesh m = test::make_grid(4, 5, 6);
  const HexTopology t = build_topology(m);
  const BoundaryClasses c = classify_boundary(m, t, {});
  EXPECT_EQ(c.npatches, 6);
  EXPECT_EQ(c.ncurves, 12);
  const Counts n = count_classes(c);
  EXPECT_EQ(n.corner, 8);
  EXPECT_EQ(n.feature, 4 * (3 + 4 + 5));  // edge vertices without their ends
  EXPECT_EQ(n.surface, 2 * (3 * 4 + 3 * 5 + 4 * 5));
  EXPECT_EQ(n.interior, 3 * 4 * 5);
  EXPECT_EQ(n.fixed, 0);
  // Each side is one patch, and every quad of a side has the same one.
  for (int axis = 0; axis < 3; ++axis)
    for (double value : {0.0, static_cast<double>(std::array<int, 3>{4, 5, 6}[axis])}) {
      const auto side = quads_on_plane(m, t, axis, value);
      ASSERT_FALSE(side.empty());
      for (int q : side) EXPECT_EQ(c.quad_patch[q], c.quad_patch[side[0]]);
    }
  // Entities: Surface -> a patch, Feature -> a curve, dense ranges.
  for (int v = 0; v < m.nverts(); ++v) {
    if (c.vert_class[v] == VertClass::Surface) {
      EXPECT_GE(c.vert_entity[v], 0);
      EXPECT_LT(c.vert_entity[v], 6);
    } else if (c.vert_class[v] == VertClass::Feature) {
      EXPECT_GE(c.vert_entity[v], 0);
      EXPECT_LT(c.vert_entity[v], 12);
    } else {
      EXPECT_EQ(c.vert_entity[v], -1);
    }
  }
  // The vertices of one box edge share a curve; different edges differ.
  auto id = [](int i, int j, int k) { return i + 5 * (j + 6 * k); };
  EXPECT_EQ(c.vert_entity[id(1, 0, 0)], c.vert_entity[id(3, 0, 0)]);
  EXPECT_NE(c.vert_entity[id(1, 0, 0)], c.vert_entity[id(0, 1, 0)]);
  EXPECT_EQ(c.vert_class[id(0, 0, 0)], VertClass::Corner);
  EXPECT_EQ(c.vert_class[id(4, 5, 6)], VertClass::Corner);
  // Feature edges: sorted pairs, 4 * (4 + 5 + 6) of them, curve ids per edge.
  EXPECT_EQ(c.feature_edges.size(), 4u * (4 + 5 + 6));
  ASSERT_EQ(c.edge_curve.size(), c.feature_edges.size());
  std::map<int, int> edges_per_curve;
  for (size_t e = 0; e < c.feature_edges.size(); ++e) {
    EXPECT_LT(c.feature_edges[e][0], c.feature_edges[e][1]);
    if (e > 0) {
      EXPECT_LT(c.feature_edges[e - 1], c.feature_edges[e]);
    }
    ++edges_per_curve[c.edge_curve[e]];
  }
  EXPECT_EQ(edges_per_curve.size(), 12u);
}

TEST(ClassifyBoundary, FeatureAngleAboveNinetyDegreesSeesNoBoxEdge) {
  const BoundaryClasses c = classify(test::make_grid(3, 3, 3), {BoundaryMode::Features, 95.0});
  EXPECT_EQ(c.npatches, 1);
  EXPECT_EQ(c.ncurves, 0);
  EXPECT_EQ(count_classes(c).surface, 64 - 8);
}

TEST(ClassifyBoundary, IsDeterministic) {
  const HexMesh m = make_ring(2, 24, 3);
  const BoundaryClasses a = classify(m), b = classify(m);
  EXPECT_EQ(a.vert_class, b.vert_class);
  EXPECT_EQ(a.vert_entity, b.vert_entity);
  EXPECT_EQ(a.quad_patch, b.quad_patch);
  EXPECT_EQ(a.edge_curve, b.edge_curve);
  // Patch ids follow the order of the boundary quads: quad 0 is in patch 0
  // and each new id appears after all smaller ones.
  int seen = -1;
  for (int p : a.quad_patch) {
    EXPECT_LE(p, seen + 1);
    seen = std::max(seen, p);
  }
}

TEST(ClassifyBoundary, RingHasSmoothSidesAndFourClosedRims) {
  // 32 hexes around: 11.25 degrees between neighbouring side quads.
  const HexMesh m = make_ring(2, 32, 3);
  const BoundaryClasses c = classify(m);
  EXPECT_EQ(c.npatches, 4);  // inner side, outer side, top, bottom
  EXPECT_EQ(c.ncurves, 4);   // the four circles, each a loop without corners
  const Counts n = count_classes(c);
  EXPECT_EQ(n.corner, 0);
  EXPECT_EQ(n.feature, 4 * 32);
  // Sides: inner and outer rings at z = 1, 2; caps: the middle radius.
  EXPECT_EQ(n.surface, 2 * 32 * 2 + 2 * 32);
  // Rim vertices at the same height and radius share a curve.
  for (int v = 0; v < m.nverts(); ++v) {
    if (c.vert_class[v] != VertClass::Feature) continue;
    const Vector3d& p = m.points[v];
    EXPECT_TRUE(p.z() == 0 || p.z() == 3);
    for (int w = 0; w < m.nverts(); ++w)
      if (c.vert_class[w] == VertClass::Feature) {
        const bool same_rim = m.points[w].z() == p.z() &&
                              std::abs(m.points[w].head<2>().norm() - p.head<2>().norm()) < 1e-9;
        EXPECT_EQ(same_rim, c.vert_entity[w] == c.vert_entity[v]);
      }
  }
  // A coarser ring (8 around, 45 degrees) creases at every column.
  const BoundaryClasses coarse = classify(make_ring(1, 8, 1));
  EXPECT_EQ(coarse.npatches, 2 * 8 + 2);
  EXPECT_EQ(count_classes(coarse).corner, 4 * 8);
}

TEST(ClassifyBoundary, SmoothlyWarpedGridKeepsBoxStructure) {
  // Bulge every face outward a little: dihedral angles between neighbouring
  // quads stay far below 35 degrees, the box edges stay near 90.
  HexMesh m = test::make_grid(8, 8, 8, 0.125);
  for (Vector3d& p : m.points) {
    const Vector3d s(std::sin(kPi * p.x()), std::sin(kPi * p.y()), std::sin(kPi * p.z()));
    p += 0.06 * Vector3d((2 * p.x() - 1) * s.y() * s.z(), (2 * p.y() - 1) * s.x() * s.z(),
                         (2 * p.z() - 1) * s.x() * s.y());
  }
  // The faces really are curved: the center of the x = 0 face moved out.
  EXPECT_NEAR(m.points[0 + 9 * (4 + 9 * 4)].x(), -0.06, 1e-12);
  const BoundaryClasses c = classify(m);
  EXPECT_EQ(c.npatches, 6);
  EXPECT_EQ(c.ncurves, 12);
  EXPECT_EQ(count_classes(c).corner, 8);
  EXPECT_EQ(count_classes(c).feature, 12 * 7);
  // The quads do bend: a 1 degree threshold sees creases everywhere.
  EXPECT_GT(classify(m, {BoundaryMode::Features, 1.0}).npatches, 6 * 16);
}

TEST(ClassifyBoundary, HexTagsSplitTheBoundaryWhereRegionsMeetIt) {
  HexMesh m = test::make_grid(4, 4, 4);
  for (int h = 0; h < m.nhexes(); ++h) m.hex_tags[h] = (h % 4) < 2 ? 1 : 2;  // x < 2
  const BoundaryClasses c = classify(m);
  // The interface x = 2 cuts the four sides around x into two patches each,
  // meets the four x-parallel box edges at new corners, and draws a loop of
  // four curves between them.
  EXPECT_EQ(c.npatches, 6 + 4);
  EXPECT_EQ(c.ncurves, 12 + 4 + 4);
  EXPECT_EQ(count_classes(c).corner, 8 + 4);
  auto id = [](int i, int j, int k) { return i + 5 * (j + 5 * k); };
  EXPECT_EQ(c.vert_class[id(2, 0, 0)], VertClass::Corner);
  EXPECT_EQ(c.vert_class[id(2, 2, 0)], VertClass::Feature);
  EXPECT_EQ(c.vert_class[id(2, 0, 2)], VertClass::Feature);
  EXPECT_NE(c.vert_entity[id(2, 2, 0)], c.vert_entity[id(2, 0, 2)]);
  EXPECT_EQ(c.vert_class[id(1, 2, 0)], VertClass::Surface);
  EXPECT_NE(c.vert_entity[id(1, 2, 0)], c.vert_entity[id(3, 2, 0)]);
  // Tags on the inside only (x = 2 does not reach the boundary) change nothing.
  HexMesh inner = test::make_grid(4, 4, 4);
  inner.hex_tags[1 + 4 * (1 + 4 * 1)] = 5;
  const BoundaryClasses ci = classify(inner);
  EXPECT_EQ(ci.npatches, 6);
  EXPECT_EQ(ci.ncurves, 12);
}

TEST(ClassifyBoundary, FileQuadTagsSplitAFlatFaceWithSharpTurns) {
  // On the flat top of a 4x4x1 box, the quads over [0,2]x[0,2] carry tag 5,
  // every other boundary quad tag 1. The region's outline turns 90 degrees at
  // (2,2,1), a vertex on only two feature edges: a corner by its turn.
  HexMesh m = test::make_grid(4, 4, 1);
  const HexTopology t = build_topology(m);
  for (int q = 0; q < t.nboundary(); ++q) {
    Vector3d c = Vector3d::Zero();
    for (int v : t.boundary[q].verts) c += m.points[v] / 4;
    // The file lists its quads in another vertex order than the topology.
    std::array<int, 4> qv = t.boundary[q].verts;
    std::swap(qv[0], qv[2]);
    m.quads.push_back(qv);
    m.quad_tags.push_back(c.z() == 1 && c.x() < 2 && c.y() < 2 ? 5 : 1);
  }
  const BoundaryClasses c = classify_boundary(m, t, {});
  auto id = [](int i, int j, int k) { return i + 5 * (j + 5 * k); };
  EXPECT_EQ(c.npatches, 7);
  EXPECT_EQ(c.vert_class[id(2, 2, 1)], VertClass::Corner);
  EXPECT_EQ(c.vert_class[id(2, 1, 1)], VertClass::Feature);
  EXPECT_EQ(c.vert_class[id(1, 2, 1)], VertClass::Feature);
  EXPECT_NE(c.vert_entity[id(2, 1, 1)], c.vert_entity[id(1, 2, 1)]);
  EXPECT_EQ(c.vert_class[id(2, 0, 1)], VertClass::Corner);  // meets the box edge
  EXPECT_EQ(c.vert_class[id(1, 1, 1)], VertClass::Surface);
  EXPECT_EQ(c.vert_class[id(3, 3, 1)], VertClass::Surface);
  EXPECT_NE(c.vert_entity[id(1, 1, 1)], c.vert_entity[id(3, 3, 1)]);
  EXPECT_EQ(count_classes(c).corner, 8 + 3);
  EXPECT_EQ(c.ncurves, 12 + 2 + 2);

  // Listing only the top face's quads makes it a region of its own, which it
  // already is: nothing changes.
  HexMesh top = test::make_grid(4, 4, 1);
  for (int q = 0; q < t.nboundary(); ++q) {
    bool on_top = true;
    for (int v : t.boundary[q].verts) on_top = on_top && top.points[v].z() == 1;
    if (on_top) top.quads.push_back(t.boundary[q].verts);
  }
  const BoundaryClasses ct = classify_boundary(top, t, {});
  EXPECT_EQ(ct.npatches, 6);
  EXPECT_EQ(ct.ncurves, 12);
}

TEST(ClassifyBoundary, NonManifoldEdgeIsAFeature) {
  // Two cubes sharing only the edge x = y = 1; with a 180 degree feature
  // angle no dihedral counts, so the shared edge is the only feature.
  HexMesh m = test::make_grid(2, 2, 1);
  m.hexes = {m.hexes[0], m.hexes[3]};
  m.hex_tags = {0, 0};
  const BoundaryClasses c = classify(m, {BoundaryMode::Features, 180.0});
  EXPECT_EQ(c.npatches, 2);
  EXPECT_EQ(c.ncurves, 1);
  ASSERT_EQ(c.feature_edges.size(), 1u);
  auto id = [](int i, int j, int k) { return i + 3 * (j + 3 * k); };
  EXPECT_EQ(c.feature_edges[0], (std::array<int, 2>{id(1, 1, 0), id(1, 1, 1)}));
  EXPECT_EQ(c.vert_class[id(1, 1, 0)], VertClass::Corner);
  EXPECT_EQ(c.vert_class[id(1, 1, 1)], VertClass::Corner);
  EXPECT_EQ(c.vert_class[id(0, 0, 0)], VertClass::Surface);
  // Vertices of no hex (the grid's unused ones) are Fixed.
  EXPECT_EQ(c.vert_class[id(2, 0, 0)], VertClass::Fixed);
  EXPECT_EQ(count_classes(c).fixed, 18 - 14);
}

TEST(ClassifyBoundary, CornersAndFixedModes) {
  const HexMesh m = test::make_grid(3, 3, 3);
  const BoundaryClasses cc = classify(m, {BoundaryMode::Corners, 35.0});
  EXPECT_EQ(count_classes(cc).corner, 64 - 8);
  EXPECT_EQ(count_classes(cc).interior, 8);
  for (int e : cc.vert_entity) EXPECT_EQ(e, -1);
  // Patches and curves are still found, for the reference surface.
  EXPECT_EQ(cc.npatches, 6);
  EXPECT_EQ(cc.ncurves, 12);
  const BoundaryClasses cf = classify(m, {BoundaryMode::Fixed, 35.0});
  EXPECT_EQ(count_classes(cf).fixed, 64 - 8);
  EXPECT_EQ(count_classes(cf).interior, 8);
}

TEST(ClassifyBoundary, LockedAndUnreferencedVerticesAreFixedInEveryMode) {
  HexMesh m = test::make_grid(3, 3, 3);
  auto id = [](int i, int j, int k) { return i + 4 * (j + 4 * k); };
  m.locked.assign(m.nverts(), 0);
  m.locked[id(1, 1, 0)] = 1;  // surface
  m.locked[id(1, 0, 0)] = 1;  // feature
  m.locked[id(0, 0, 0)] = 1;  // corner
  m.locked[id(1, 1, 1)] = 1;  // interior
  m.points.emplace_back(9, 9, 9);  // no hex
  m.locked.push_back(0);
  for (BoundaryMode mode : {BoundaryMode::Features, BoundaryMode::Corners, BoundaryMode::Fixed}) {
    const BoundaryClasses c = classify(m, {mode, 35.0});
    for (int v : {id(1, 1, 0), id(1, 0, 0), id(0, 0, 0), id(1, 1, 1), 64}) {
      EXPECT_EQ(c.vert_class[v], VertClass::Fixed) << "vertex " << v;
      EXPECT_EQ(c.vert_entity[v], -1);
    }
  }
  // Locking does not cut the curve it sits on.
  const BoundaryClasses c = classify(m);
  EXPECT_EQ(c.ncurves, 12);
  EXPECT_EQ(c.vert_class[id(2, 0, 0)], VertClass::Feature);
}

TEST(ClassifyBoundary, SyntheticMeshesSatisfyTheClassInvariants) {
  HexMesh tagged = test::make_grid(4, 4, 4);
  for (int h = 0; h < tagged.nhexes(); ++h) tagged.hex_tags[h] = (h % 4) < 2 ? 1 : 2;
  for (const auto& [name, mesh] : std::vector<std::pair<std::string, HexMesh>>{
           {"grid", test::make_grid(3, 4, 5)}, {"ring", make_ring(2, 32, 3)},
           {"coarse ring", make_ring(1, 8, 2)}, {"tagged", tagged}})
    for (double angle : {10.0, 35.0, 60.0}) {
      const HexTopology t = build_topology(mesh);
      expect_class_invariants(mesh, t, classify_boundary(mesh, t, {BoundaryMode::Features, angle}),
                              angle, name);
    }
}

TEST(ClassifyBoundary, PublishedMeshesSatisfyTheClassInvariants) {
  namespace fs = std::filesystem;
  const fs::path dir = HEXFRAME_SHARED_DATA;
  if (!fs::exists(dir)) GTEST_SKIP() << "no " << dir;
  int checked = 0;
  for (const char* file : {"block_in.mesh", "cap_in.mesh", "dragon_in.mesh", "hanger.mesh",
                           "Double_hinge_NH.mesh", "joint.vtk", "hex_N4.msh", "mesh_hexa_3.msh"}) {
    const fs::path path = dir / file;
    if (!fs::exists(path)) continue;
    const HexMesh m = read_by_format(format_of_name(path.string()), read_file(path.string()),
                                     path.string());
    const HexTopology t = build_topology(m, path.string());
    const BoundaryClasses c = classify_boundary(m, t, {});
    expect_class_invariants(m, t, c, 35.0, file);
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "none of the meshes is in " << dir;
}

TEST(ClassifyBoundary, ResultDoesNotDependOnScale) {
  const HexMesh ring = make_ring(2, 20, 2);
  const BoundaryClasses ref = classify(ring);
  for (double scale : {1e-5, 1e5}) {
    HexMesh m = ring;
    for (Vector3d& p : m.points) p = scale * p + Vector3d(3 * scale, -scale, 0);
    const BoundaryClasses c = classify(m);
    EXPECT_EQ(c.vert_class, ref.vert_class) << scale;
    EXPECT_EQ(c.vert_entity, ref.vert_entity) << scale;
    EXPECT_EQ(c.quad_patch, ref.quad_patch) << scale;
  }
}

TEST(ClassifyBoundary, CollapsedMeshHasNoAngleFeatures) {
  // Every vertex at one point: no quad has a normal, so no dihedral feature.
  HexMesh m = test::make_grid(2, 2, 2);
  for (Vector3d& p : m.points) p = Vector3d(1, 2, 3);
  const BoundaryClasses c = classify(m);
  EXPECT_EQ(c.npatches, 1);
  EXPECT_EQ(c.ncurves, 0);
  EXPECT_EQ(count_classes(c).surface, 27 - 1);
}

TEST(ClassifyBoundary, RejectsMismatchedInput) {
  const HexMesh m = test::make_grid(2, 2, 2);
  const HexTopology other = build_topology(test::make_grid(3, 2, 2));
  EXPECT_THROW(classify_boundary(m, other, {}), Error);
  EXPECT_THROW(classify(m, {BoundaryMode::Features, -1.0}), Error);
  EXPECT_THROW(classify(m, {BoundaryMode::Features, std::nan("")}), Error);
}

}  // namespace
}  // namespace hexframe
