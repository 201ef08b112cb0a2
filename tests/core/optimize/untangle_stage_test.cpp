// Behaviour of the untangle stage (optimize/untangle_stage.h) and of the
// frame helpers it is built on (optimize/hex_jacobian.h), on grids made here
// with a hand-built boundary classification and an exact box surface.
#include "hexframe/optimize/untangle_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "support/box_stage_case.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {
using test::BoxSurface;
using test::GridCase;
using test::box_classes;

int inverted_count(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points) {
  return quality_stats(mesh, points).inverted;
}

// Moves every Surface vertex within its face and every Feature vertex along
// its edge by a deterministic offset of up to `amount` cells.
void slide_boundary(GridCase& g, double amount) {
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    const VertClass c = g.classes.vert_class[v];
    if (c != VertClass::Surface && c != VertClass::Feature) continue;
    const Eigen::Vector3d offset(amount * std::sin(1.7 * v + 0.3), amount * std::cos(2.3 * v),
                                 amount * std::sin(0.9 * v + 1.1));
    const Eigen::Vector3d p = g.mesh.points[v] + offset;
    g.mesh.points[v] = c == VertClass::Surface
                           ? g.surface.closest_on_patch(g.classes.vert_entity[v], p).point
                           : g.surface.closest_on_curve(g.classes.vert_entity[v], p).point;
  }
}

TEST(HexJacobian, FramesGiveVerdictScaledJacobian) {
  HexMesh m = test::make_grid(3, 3, 3);
  perturb(m, 0.4, 7);
  for (int h = 0; h < m.nhexes(); ++h) {
    const auto p = m.hex_corners(h);
    double q = 1.0;
    for (int k = 0; k < kHexNumFrames; ++k) q = std::min(q, frame_scaled_det(hex_frame_matrix(p, k)));
    EXPECT_NEAR(q, hex_scaled_jacobian(p), 1e-14) << "hex " << h;
  }
}

TEST(HexJacobian, FrameIsRankOneInEachCorner) {
  auto p = test::unit_cube();
  p[6] += Eigen::Vector3d(0.2, -0.1, 0.3);
  const Eigen::Vector3d dx(0.05, -0.02, 0.07);
  for (int k = 0; k < kHexNumFrames; ++k)
    for (int lv = 0; lv < 8; ++lv) {
      auto q = p;
      q[lv] += dx;
      const Eigen::Matrix3d expect =
          hex_frame_matrix(p, k) + dx * hex_frame_coeff(k, lv).transpose();
      EXPECT_LT((hex_frame_matrix(q, k) - expect).norm(), 1e-14);
      EXPECT_EQ(hex_frame_uses(k, lv), hex_frame_coeff(k, lv).squaredNorm() > 0);
    }
  // The unit cube's centre frame is the identity.
  EXPECT_LT((hex_frame_matrix(test::unit_cube(), 0) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(HexJacobian, ScaledDetGradientMatchesFiniteDifferences) {
  Eigen::Matrix3d m;
  m << 1.0, 0.2, -0.3, 0.1, 0.8, 0.25, -0.2, 0.1, 1.3;
  double q = 0;
  Eigen::Matrix3d dq;
  ASSERT_TRUE(frame_scaled_det_gradient(m, q, dq));
  EXPECT_NEAR(q, frame_scaled_det(m), 1e-15);
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Eigen::Matrix3d a = m, b = m;
      a(i, j) += h;
      b(i, j) -= h;
      EXPECT_NEAR(dq(i, j), (frame_scaled_det(a) - frame_scaled_det(b)) / (2 * h), 1e-8);
    }
  Eigen::Matrix3d z = m;
  z.col(1).setZero();
  EXPECT_FALSE(frame_scaled_det_gradient(z, q, dq));
}

TEST(UntangleStage, PerfectGridIsAFixedPoint) {
  GridCase g(4);
  auto points = g.mesh.points;
  auto stage = make_untangle_stage();
  EXPECT_EQ(stage->name(), "untangle");
  const StageResult r = g.run(*stage, points);
  for (int v = 0; v < g.mesh.nverts(); ++v)
    EXPECT_LE((points[v] - g.mesh.points[v]).norm(), 1e-9) << "vertex " << v;
  EXPECT_FALSE(r.cancelled);
}

TEST(UntangleStage, FixesOneFoldAndLeavesTheRestOfTheMeshAlone) {
  GridCase g(8, true);
  auto id = [](int i, int j, int k) { return i + 9 * (j + 9 * k); };
  const int v0 = id(4, 4, 4);
  g.mesh.points[v0] += Eigen::Vector3d(1.3, 0.9, 0.0);  // past its neighbours: folds its hexes
  ASSERT_GT(inverted_count(g.mesh, g.mesh.points), 0);
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  EXPECT_EQ(inverted_count(g.mesh, points), 0) << r.note;
  // Back inside its cell (it started 1.58 away; untangle stops at valid).
  EXPECT_LT((points[v0] - Eigen::Vector3d(4, 4, 4)).norm(), 1.0);
  // Far from the fold (more than the region's layers plus slack) nothing moves.
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    const Eigen::Vector3d p = test::make_grid(8, 8, 8).points[v];
    if ((p - Eigen::Vector3d(4, 4, 4)).lpNorm<Eigen::Infinity>() >= 4.0) {
      EXPECT_EQ(points[v], g.mesh.points[v]) << "vertex " << v;
    }
  }
}

// The same on a grid whose every interior vertex is a little off (valid,
// but not at the barrier's shape optimum): the vertices that move wake only
// their neighbours inside the region, so the far mesh stays as it was.
TEST(UntangleStage, FixesOneFoldInANoisyGridAndLeavesTheFarMeshAlone) {
  GridCase g(10, true);
  perturb(g.mesh, 0.15, 3);
  ASSERT_EQ(inverted_count(g.mesh, g.mesh.points), 0);
  auto id = [](int i, int j, int k) { return i + 11 * (j + 11 * k); };
  // A tangle that takes the untangler several outer iterations: a 2 x 2 x 2
  // block of vertices pushed across its neighbours.
  for (int k = 5; k <= 6; ++k)
    for (int j = 5; j <= 6; ++j)
      for (int i = 5; i <= 6; ++i) g.mesh.points[id(i, j, k)] += Eigen::Vector3d(1.4, -1.1, 0.9);
  ASSERT_GT(inverted_count(g.mesh, g.mesh.points), 0);
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  EXPECT_EQ(inverted_count(g.mesh, points), 0) << r.note;
  const HexMesh grid = test::make_grid(10, 10, 10);
  int far = 0;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if ((grid.points[v] - Eigen::Vector3d(5.5, 5.5, 5.5)).lpNorm<Eigen::Infinity>() < 4.0) continue;
    ++far;
    EXPECT_EQ(points[v], g.mesh.points[v]) << "vertex " << v;
  }
  EXPECT_GT(far, 0);
}

// The note ends with the number of vertex Newton solves (sweep visits): at
// least every vertex of an inverted hex once (the first sweep), at most every
// interior vertex (the boundary is pinned in the first pass) in every outer
// iteration.
TEST(UntangleStage, NoteCountsVertexSolves) {
  GridCase g(8, true);
  auto id = [](int i, int j, int k) { return i + 9 * (j + 9 * k); };
  g.mesh.points[id(4, 4, 4)] += Eigen::Vector3d(1.3, 0.9, 0.0);
  std::vector<std::uint8_t> in_inverted(g.mesh.nverts(), 0);
  for (int h = 0; h < g.mesh.nhexes(); ++h)
    if (hex_scaled_jacobian(g.mesh, g.mesh.points, h) <= 0)
      for (int v : g.mesh.hexes[h]) in_inverted[v] = 1;
  const long long lower = std::count(in_inverted.begin(), in_inverted.end(), 1);
  ASSERT_GT(lower, 0);
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  ASSERT_EQ(inverted_count(g.mesh, points), 0) << r.note;
  const std::string tail = " vertex solves";
  ASSERT_GE(r.note.size(), tail.size());
  ASSERT_EQ(r.note.substr(r.note.size() - tail.size()), tail) << r.note;
  const std::size_t start = r.note.rfind("; ");
  ASSERT_NE(start, std::string::npos) << r.note;
  const long long solves = std::stoll(r.note.substr(start + 2));
  EXPECT_GE(solves, lower) << r.note;
  EXPECT_LE(solves, static_cast<long long>(r.iterations) * 7 * 7 * 7) << r.note;
  // Nothing inverted: no work, no count.
  GridCase valid(3);
  auto same = valid.mesh.points;
  EXPECT_EQ(valid.run(*make_untangle_stage(), same).note, "not needed: no inverted hex");
}

// A corner frame of four pinned boundary vertices turned inside out: no move
// can fix it, so the pass stops once the rest is untangled instead of
// waiting out its patience (20 iterations without progress).
TEST(UntangleStage, StopsWhenEveryInvertedHexIsStuck) {
  GridCase g(3, true);
  g.options.boundary.mode = BoundaryMode::Corners;  // pinned, no rescue
  g.mesh.points[1] = Eigen::Vector3d(-0.5, 0, 0);  // vertex (1, 0, 0), on an edge
  ASSERT_LE(hex_scaled_jacobian(g.mesh, g.mesh.points, 0), 0);
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  EXPECT_NE(r.note.find("stuck"), std::string::npos) << r.note;
  EXPECT_LT(r.iterations, 20) << r.note;
  EXPECT_LE(hex_scaled_jacobian(g.mesh, points, 0), 0);
  EXPECT_EQ(inverted_count(g.mesh, points), 1) << r.note;
}

TEST(UntangleStage, UntanglesHeavilyPerturbedGrid) {
  for (unsigned seed : {1u, 2u, 3u}) {
    GridCase g(5, /*corners_only=*/true);
    perturb(g.mesh, 1.5, seed);
    const int before = inverted_count(g.mesh, g.mesh.points);
    EXPECT_GE(before, 20) << "seed " << seed << ": the input should be badly tangled";
    auto points = g.mesh.points;
    auto stage = make_untangle_stage();
    const StageResult r = g.run(*stage, points);
    EXPECT_EQ(inverted_count(g.mesh, points), 0) << "seed " << seed << ": " << r.note;
    EXPECT_GT(r.iterations, 0);
    // Corners (here every boundary vertex) stay exactly where they were.
    for (int v = 0; v < g.mesh.nverts(); ++v)
      if (g.classes.vert_class[v] == VertClass::Corner) {
        EXPECT_EQ(points[v], g.mesh.points[v]);
      }
  }
}

TEST(UntangleStage, SurfaceVerticesStayOnTheirFaces) {
  GridCase g(5);
  slide_boundary(g, 0.3);
  perturb(g.mesh, 1.2, 11);
  ASSERT_GT(inverted_count(g.mesh, g.mesh.points), 0);
  auto points = g.mesh.points;
  auto stage = make_untangle_stage();
  const StageResult r = g.run(*stage, points);
  EXPECT_EQ(inverted_count(g.mesh, points), 0) << r.note;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    const VertClass c = g.classes.vert_class[v];
    const int e = g.classes.vert_entity[v];
    if (c == VertClass::Corner) {
      EXPECT_EQ(points[v], g.mesh.points[v]);
    }
    if (c == VertClass::Surface) {
      EXPECT_LE((g.surface.closest_on_patch(e, points[v]).point - points[v]).norm(), 1e-12);
    }
    if (c == VertClass::Feature) {
      EXPECT_LE((g.surface.closest_on_curve(e, points[v]).point - points[v]).norm(), 1e-12);
    }
  }
}

TEST(UntangleStage, SlidesTheBoundaryWhenPinningCannotUntangle) {
  // One layer of hexes: every vertex is on the boundary, so only sliding
  // surface and feature vertices can undo a fold.
  HexMesh mesh = test::make_grid(4, 4, 1);
  const HexTopology topo = build_topology(mesh);
  BoundaryClasses classes = box_classes(mesh, topo, 4, 4, 1);
  const BoxSurface surface(Eigen::Vector3d(4, 4, 1));
  auto id = [](int i, int j, int k) { return i + 5 * (j + 5 * k); };
  ASSERT_EQ(classes.vert_class[id(2, 2, 0)], VertClass::Surface);
  ASSERT_EQ(classes.vert_class[id(2, 0, 1)], VertClass::Feature);
  mesh.points[id(2, 2, 0)] = Eigen::Vector3d(3.4, 3.3, 0);  // folds the quads around it
  mesh.points[id(2, 0, 1)] = Eigen::Vector3d(3.5, 0, 1);    // past its neighbour on the edge
  ASSERT_GT(inverted_count(mesh, mesh.points), 0);
  Options options;
  const std::vector<Eigen::Vector3d> input = mesh.points;
  StageInput in{mesh, topo, classes, surface, input, options, 6.0, {}};
  auto points = mesh.points;
  const StageResult r = make_untangle_stage()->run(in, points);
  EXPECT_EQ(inverted_count(mesh, points), 0) << r.note;
  EXPECT_NE(r.note.find("sliding"), std::string::npos) << r.note;
  EXPECT_EQ(points[id(2, 2, 0)].z(), 0.0);
  // It slid back most of the way (it started 1.9 away; untangle stops at valid).
  EXPECT_LT((points[id(2, 2, 0)] - Eigen::Vector3d(2, 2, 0)).norm(), 1.2);
  EXPECT_EQ(points[id(2, 0, 1)].y(), 0.0);
  EXPECT_EQ(points[id(2, 0, 1)].z(), 1.0);
  for (int v = 0; v < mesh.nverts(); ++v) {
    if (classes.vert_class[v] == VertClass::Corner) {
      EXPECT_EQ(points[v], mesh.points[v]);
    }
  }
}

TEST(UntangleStage, RescueReleasesACornerWhenNothingElseCanUntangle) {
  // A 5^3 box whose corner vertex (0,0,0) was dragged across its face x = 0
  // to (0, 1.8, 1.8): the corner frame there has det = x ((y - 1.8)(z - 1.8)
  // - 3.24), <= 0 unless both Feature neighbours on the y and z edges slide
  // past 3.6, so neither the pinned nor the sliding pass untangles it; only
  // letting the Corner slide on its face does.
  const int n = 5;
  GridCase g(n);
  ASSERT_EQ(g.classes.vert_class[0], VertClass::Corner);
  g.mesh.points[0] = Eigen::Vector3d(0, 1.8, 1.8);
  ASSERT_GT(inverted_count(g.mesh, g.mesh.points), 0);

  g.options.untangle_rescue = false;
  auto pinned = g.mesh.points;
  const StageResult r0 = g.run(*make_untangle_stage(), pinned);
  EXPECT_GT(inverted_count(g.mesh, pinned), 0) << r0.note;

  g.options.untangle_rescue = true;
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  EXPECT_EQ(inverted_count(g.mesh, points), 0) << r.note;
  EXPECT_NE(r.note.find("rescue: corners slide on the surface"), std::string::npos) << r.note;
  // The corner stayed on its face x = 0 and moved back toward the origin.
  EXPECT_EQ(points[0].x(), 0.0);
  EXPECT_LT(points[0].norm(), Eigen::Vector3d(0, 1.8, 1.8).norm());
  // Every boundary vertex is still on the box.
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if (g.classes.vert_class[v] == VertClass::Interior) continue;
    double d = 1e300;
    for (int patch = 0; patch < 6; ++patch)
      d = std::min(d, (g.surface.closest_on_patch(patch, points[v]).point - points[v]).norm());
    EXPECT_LE(d, 1e-12) << "vertex " << v;
  }
  // The far corner (5,5,5) is outside the released region: it stays.
  const int far = (n + 1) * (n + 1) * (n + 1) - 1;
  EXPECT_EQ(points[far], g.mesh.points[far]);
}

TEST(UntangleStage, RescueWithoutSlidingKeepsCornersAndFeaturesNearTheirEntity) {
  // The fold above, with the rescue's sliding levels off (the Gmsh path's
  // off-CAD pass): a corner or feature vertex may then leave its point or
  // curve only at the last level, within 0.9 x max_boundary_deviation x
  // diagonal of it, never slide along a face.
  const int n = 5;
  GridCase g(n);
  g.mesh.points[0] = Eigen::Vector3d(0, 1.8, 1.8);
  g.options.untangle_rescue_slide = false;
  g.options.max_boundary_deviation = 0.06;
  const std::vector<Eigen::Vector3d> start = g.mesh.points;
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  EXPECT_EQ(r.note.find("corners slide"), std::string::npos) << r.note;
  EXPECT_EQ(r.note.find("features leave"), std::string::npos) << r.note;
  EXPECT_NE(r.note.find("corners and features move off their point or curve"), std::string::npos)
      << r.note;
  EXPECT_EQ(inverted_count(g.mesh, points), 0) << r.note;
  const double limit = 0.9 * 0.06 * std::sqrt(3.0) * g.surface_size() * (1 + 1e-12);
  bool corner_moved = false;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    const VertClass c = g.classes.vert_class[v];
    if (c == VertClass::Corner) {
      EXPECT_LE((points[v] - start[v]).norm(), limit) << "corner " << v;
      corner_moved |= points[v] != start[v];
    } else if (c == VertClass::Feature) {
      const int curve = g.classes.vert_entity[v];
      EXPECT_LE((g.surface.closest_on_curve(curve, points[v]).point - points[v]).norm(), limit)
          << "feature " << v;
    }
  }
  // Only moving the dragged corner itself undoes this fold (the last
  // level). Clamped to its face instead of its start point, it slides past
  // this bound (checked by hand: the corner and two features fail then).
  EXPECT_TRUE(corner_moved);
}

TEST(UntangleStage, RescueOnlySkipsThePinnedAndSlidingPasses) {
  // The corner fold again: the pinned and sliding passes cannot undo it, so
  // starting with the rescue reaches the same end with fewer solves.
  GridCase g(5);
  g.mesh.points[0] = Eigen::Vector3d(0, 1.8, 1.8);
  auto full = g.mesh.points;
  const StageResult rf = g.run(*make_untangle_stage(), full);
  ASSERT_EQ(inverted_count(g.mesh, full), 0) << rf.note;
  ASSERT_NE(rf.note.find("boundary pinned"), std::string::npos) << rf.note;

  g.options.untangle_rescue_only = true;
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  EXPECT_EQ(inverted_count(g.mesh, points), 0) << r.note;
  EXPECT_EQ(r.note.find("boundary pinned"), std::string::npos) << r.note;
  EXPECT_NE(r.note.find("rescue: corners slide on the surface"), std::string::npos) << r.note;
  EXPECT_LT(r.iterations, rf.iterations);

  // It needs the rescue: in the Corners mode the option changes nothing.
  GridCase c(5);
  c.mesh.points[0] = Eigen::Vector3d(0, 1.8, 1.8);
  c.options.boundary.mode = BoundaryMode::Corners;
  auto a = c.mesh.points, b = c.mesh.points;
  c.run(*make_untangle_stage(), a);
  c.options.untangle_rescue_only = true;
  c.run(*make_untangle_stage(), b);
  EXPECT_EQ(a, b);
}

TEST(UntangleStage, RescueIsOffInTheCornersMode) {
  // Same fold, every boundary vertex a corner as the user asked (the
  // paper's protocol): no rescue, the corners stay.
  GridCase g(3, /*corners_only=*/true);
  g.options.boundary.mode = BoundaryMode::Corners;
  g.mesh.points[0] = Eigen::Vector3d(0, 1.8, 1.8);
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_untangle_stage(), points);
  EXPECT_EQ(r.note.find("rescue"), std::string::npos) << r.note;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if (g.classes.vert_class[v] == VertClass::Corner) {
      EXPECT_EQ(points[v], g.mesh.points[v]);
    }
  }
}

TEST(UntangleStage, FixedVerticesDoNotMove) {
  GridCase g(5);
  perturb(g.mesh, 1.2, 5);
  // Pin a third of the interior vertices.
  std::vector<int> pinned;
  for (int v = 0; v < g.mesh.nverts(); ++v)
    if (g.classes.vert_class[v] == VertClass::Interior && v % 3 == 0) {
      g.classes.vert_class[v] = VertClass::Fixed;
      pinned.push_back(v);
    }
  ASSERT_FALSE(pinned.empty());
  // With the boundary rescue (default), which releases Corner vertices near
  // the inverted hexes and here keeps its last level: Fixed ones stay.
  auto points = g.mesh.points;
  g.run(*make_untangle_stage(), points);
  for (int v : pinned) EXPECT_EQ(points[v], g.mesh.points[v]) << "vertex " << v;
  // Without the rescue, Corner vertices stay as well.
  g.options.untangle_rescue = false;
  points = g.mesh.points;
  g.run(*make_untangle_stage(), points);
  for (int v : pinned) EXPECT_EQ(points[v], g.mesh.points[v]) << "vertex " << v;
  for (int v = 0; v < g.mesh.nverts(); ++v)
    if (g.classes.vert_class[v] == VertClass::Corner) {
      EXPECT_EQ(points[v], g.mesh.points[v]) << "corner " << v;
    }
}

TEST(UntangleStage, IsDeterministic) {
  GridCase g(4, true);
  perturb(g.mesh, 1.5, 9);
  auto a = g.mesh.points, b = g.mesh.points;
  auto stage = make_untangle_stage();
  g.run(*stage, a);
  g.run(*make_untangle_stage(), b);
  EXPECT_EQ(a, b);
}

TEST(UntangleStage, ResultDoesNotDependOnTheThreadCount) {
  // 12^3 hexes, badly tangled: the first sweeps' colour classes hold
  // hundreds of vertices each, so they go to the worker pool.
  GridCase g(12, true);
  perturb(g.mesh, 1.5, 4);
  ASSERT_GE(inverted_count(g.mesh, g.mesh.points), 200);
  std::vector<std::vector<Eigen::Vector3d>> results;
  std::vector<std::string> notes;
  for (int threads : {1, 2, 3}) {
    g.options.threads = threads;
    auto points = g.mesh.points;
    notes.push_back(g.run(*make_untangle_stage(), points).note);
    results.push_back(points);
  }
  EXPECT_EQ(inverted_count(g.mesh, results[0]), 0) << notes[0];
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
  EXPECT_EQ(notes[0], notes[1]);
}

TEST(UntangleStage, ReportsProgressAndStopsWhenToldTo) {
  GridCase g(5, true);
  perturb(g.mesh, 1.5, 4);
  const int before = inverted_count(g.mesh, g.mesh.points);
  auto points = g.mesh.points;
  std::vector<Progress> seen;
  const StageResult r = g.run(*make_untangle_stage(), points, [&](const Progress& p) {
    seen.push_back(p);
    return false;
  });
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.iterations, 1);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].stage, "untangle");
  EXPECT_EQ(seen[0].iteration, 1);
  EXPECT_EQ(seen[0].max_iter, g.options.untangle_max_iter);
  // The stage returns its best state: never more inverted than the input.
  EXPECT_LE(seen[0].inverted, before);
  EXPECT_LE(quality_stats(g.mesh, points).inverted, before);
}

TEST(UntangleStage, UntanglesPublishedStressTests) {
  const std::string dir = HEXFRAME_SHARED_DATA;
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no shared data at " << dir;
  for (const char* name : {"block_stresstest_in.mesh", "hanger_stresstest_in.mesh"}) {
    const HexMesh mesh = read_mesh(dir + "/" + name);
    const HexTopology topo = build_topology(mesh);
    const BoundaryClasses classes = classify_boundary(mesh, topo, BoundaryOptions{});
    const auto surface = make_mesh_surface(mesh, mesh.points, topo, classes);
    const QualityStats before = quality_stats(mesh, mesh.points);
    ASSERT_GT(before.inverted, 1000) << name;
    Options options;
    StageInput in{mesh, topo, classes, *surface, mesh.points, options, 1.0, {}};
    auto points = mesh.points;
    const StageResult r = make_untangle_stage()->run(in, points);
    EXPECT_EQ(quality_stats(mesh, points).inverted, 0) << name << ": " << r.note;
    for (int v = 0; v < mesh.nverts(); ++v) {
      const VertClass c = classes.vert_class[v];
      if (c == VertClass::Corner || c == VertClass::Fixed) {
        EXPECT_EQ(points[v], mesh.points[v]);
      } else if (c == VertClass::Surface) {
        EXPECT_LE((surface->closest_on_patch(classes.vert_entity[v], points[v]).point - points[v]).norm(), 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace hexframe
