#include "hexframe/optimize/boundary_release.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

TEST(BoundaryRelease, LevelsGoFromSlidingToOffTheSurface) {
  EXPECT_EQ(release_levels(true),
            (std::vector<ReleaseLevel>{ReleaseLevel::CornersSlide, ReleaseLevel::CornersAndFeaturesSlide,
                                       ReleaseLevel::OffSurface}));
  EXPECT_EQ(release_levels(false),
            (std::vector<ReleaseLevel>{ReleaseLevel::OffSurface, ReleaseLevel::OffPointOrCurve}));
}

TEST(BoundaryRelease, EachLevelTakesItsClasses) {
  const VertClass all[] = {VertClass::Interior, VertClass::Surface, VertClass::Feature, VertClass::Corner,
                           VertClass::Fixed};
  auto taken = [&](ReleaseLevel level, bool slide) {
    std::vector<VertClass> out;
    for (VertClass c : all)
      if (release_takes(level, slide, c)) out.push_back(c);
    return out;
  };
  using V = std::vector<VertClass>;
  EXPECT_EQ(taken(ReleaseLevel::CornersSlide, true), (V{VertClass::Corner}));
  EXPECT_EQ(taken(ReleaseLevel::CornersAndFeaturesSlide, true), (V{VertClass::Feature, VertClass::Corner}));
  EXPECT_EQ(taken(ReleaseLevel::OffSurface, true),
            (V{VertClass::Surface, VertClass::Feature, VertClass::Corner}));
  EXPECT_EQ(taken(ReleaseLevel::OffSurface, false), (V{VertClass::Surface}));
  EXPECT_EQ(taken(ReleaseLevel::OffPointOrCurve, false), (V{VertClass::Feature, VertClass::Corner}));
}

TEST(BoundaryRelease, OffSurfaceLimitIsNineTenthsOfTheBound) {
  Options o;
  o.max_boundary_deviation = 0.01;
  EXPECT_DOUBLE_EQ(release_off_surface_limit(o, 2.0), 0.018);
  o.max_boundary_deviation = 0;
  EXPECT_EQ(release_off_surface_limit(o, 2.0), 0.0);
  o.max_boundary_deviation = -1;
  EXPECT_EQ(release_off_surface_limit(o, 2.0), kUnboundedRelease);
}

// A 3x3x3 grid: release the vertices of hex 0 (a corner hex) only.
struct GridCase {
  HexMesh mesh = test::make_grid(3, 3, 3);
  HexTopology topo = build_topology(mesh);
  BoundaryClasses classes = classify_boundary(mesh, topo, BoundaryOptions{});
  std::unique_ptr<ReferenceSurface> surface = make_mesh_surface(mesh, mesh.points, topo, classes);
  Options options;
  StageInput in{mesh, topo, classes, *surface, mesh.points, options, 1.0, {}};
  std::vector<double> sj = std::vector<double>(mesh.nhexes(), 1.0);
  GridCase() { sj[0] = 0.1; }
};

TEST(BoundaryRelease, SlidingLevelPutsCornersAndFeaturesOnTheirNearestPatch) {
  GridCase g;
  const std::vector<std::uint8_t> region = release_region_worst(g.mesh, g.sj, 0.2);
  int in_region = 0;
  for (int v = 0; v < g.mesh.nverts(); ++v) in_region += region[v];
  EXPECT_EQ(in_region, 8);
  const std::vector<int> patch = release_nearest_patch(g.in, g.mesh.points, &region);
  std::vector<VertClass> cls = g.classes.vert_class;
  std::vector<int> ent = g.classes.vert_entity;
  std::vector<OffSurfaceBound> off;
  const int n = release_boundary(g.mesh, ReleaseLevel::CornersAndFeaturesSlide, true, region, patch,
                                 g.mesh.points, 0, cls, ent, off);
  int expected = 0;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    const VertClass c = g.classes.vert_class[v];
    if (!region[v]) {
      EXPECT_EQ(patch[v], -1);
      EXPECT_EQ(cls[v], c);
      continue;
    }
    if (c == VertClass::Corner || c == VertClass::Feature) {
      ++expected;
      EXPECT_EQ(cls[v], VertClass::Surface) << v;
      EXPECT_GE(ent[v], 0);
      EXPECT_EQ(ent[v], patch[v]);
    } else {
      EXPECT_EQ(cls[v], c);
    }
  }
  EXPECT_GT(expected, 0);
  EXPECT_EQ(n, expected);
  EXPECT_TRUE(off.empty());
}

TEST(BoundaryRelease, OffSurfaceLevelBoundsEachVertexAndSkipsLockedOnes) {
  GridCase g;
  const std::vector<std::uint8_t> region = release_region_worst(g.mesh, g.sj, 0.2);
  const std::vector<int> patch = release_nearest_patch(g.in, g.mesh.points, &region);
  g.mesh.locked.assign(g.mesh.nverts(), 0);
  g.mesh.locked[g.mesh.hexes[0][0]] = 1;
  std::vector<VertClass> cls = g.classes.vert_class;
  std::vector<int> ent = g.classes.vert_entity;
  std::vector<OffSurfaceBound> off;
  const int n =
      release_boundary(g.mesh, ReleaseLevel::OffSurface, true, region, patch, g.mesh.points, 0.05, cls, ent, off);
  ASSERT_EQ(static_cast<int>(off.size()), g.mesh.nverts());
  int released = 0;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if (off[v].limit == 0) continue;
    ++released;
    EXPECT_EQ(cls[v], VertClass::Interior);
    EXPECT_EQ(ent[v], -1);
    EXPECT_EQ(off[v].limit, 0.05);
    EXPECT_EQ(off[v].patch, patch[v]);
    EXPECT_EQ(off[v].point, g.mesh.points[v]);
  }
  EXPECT_EQ(released, n);
  // Hex 0's boundary vertices but its locked corner (the grid's corner).
  EXPECT_EQ(n, 6);
  EXPECT_EQ(off[g.mesh.hexes[0][0]].limit, 0.0);
  // Released vertices are not released again.
  EXPECT_EQ(release_boundary(g.mesh, ReleaseLevel::OffSurface, true, region, patch, g.mesh.points, 0.05, cls,
                             ent, off),
            0);
}

}  // namespace
}  // namespace hexframe
