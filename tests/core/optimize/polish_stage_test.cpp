// Behaviour of the polish stage (optimize/polish_stage.h) on grids made
// here, with a hand-built boundary classification and an exact box surface.
#include "hexframe/optimize/polish_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/boundary_deviation.h"
#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "hexframe/util/worker_pool.h"
#include "hexframe/optimize/untangle_stage.h"
#include "support/box_stage_case.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {
using test::BoxSurface;
using test::GridCase;
using test::box_classes;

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

TEST(PolishStage, PerfectGridIsAFixedPoint) {
  for (double h : {1.0, 0.37}) {
    GridCase g(4, false, h);
    auto points = g.mesh.points;
    auto stage = make_polish_stage();
    EXPECT_EQ(stage->name(), "polish");
    const StageResult r = g.run(*stage, points);
    for (int v = 0; v < g.mesh.nverts(); ++v)
      EXPECT_LE((points[v] - g.mesh.points[v]).norm(), 1e-9) << "h " << h << " vertex " << v;
    EXPECT_FALSE(r.cancelled);
    // One round finds nothing to do, then the mean phase's sweep(s).
    EXPECT_LE(r.iterations, 1 + g.options.polish_mean_sweeps) << r.note;
  }
}

TEST(PolishStage, RaisesTheMinimumOfAMildlyDistortedGrid) {
  for (unsigned seed : {1u, 2u}) {
    GridCase g(6, /*corners_only=*/true);
    perturb(g.mesh, 0.35, seed);
    const QualityStats before = quality_stats(g.mesh, g.mesh.points);
    ASSERT_EQ(before.inverted, 0);
    ASSERT_LT(before.min_sj, 0.8);
    auto points = g.mesh.points;
    std::vector<double> mins;
    const StageResult r = g.run(*make_polish_stage(), points, [&](const Progress& p) {
      mins.push_back(p.min_sj);
      return true;
    });
    const QualityStats after = quality_stats(g.mesh, points);
    EXPECT_GT(after.min_sj, before.min_sj + 0.2) << "seed " << seed << ": " << r.note;
    EXPECT_EQ(after.inverted, 0);
    // Every sweep keeps or raises the minimum, and progress tells the truth.
    ASSERT_FALSE(mins.empty());
    EXPECT_GE(mins.front(), before.min_sj);
    for (size_t i = 1; i < mins.size(); ++i) EXPECT_GE(mins[i], mins[i - 1]);
    EXPECT_DOUBLE_EQ(mins.back(), after.min_sj);
  }
}

TEST(PolishStage, ResultDoesNotDependOnScale) {
  // The same distorted grid at cell sizes 1, 3, 1e-5 and 1e5 (not powers of
  // two, so coordinates round differently): the same vertices up to scale
  // (1e-9 of a cell) and the same minimum SJ. Polish decides by
  // accept/reject tests; round-off used to flip them within a few sweeps.
  std::vector<std::vector<Eigen::Vector3d>> results;
  std::vector<double> mins;
  const double scales[] = {1.0, 3.0, 1e-5, 1e5};
  GridCase unit(5);
  perturb(unit.mesh, 0.4, 11);
  for (double h : scales) {
    GridCase g(5, false, h);
    for (int v = 0; v < g.mesh.nverts(); ++v) g.mesh.points[v] = unit.mesh.points[v] * h;
    auto points = g.mesh.points;
    g.run(*make_polish_stage(), points);
    for (auto& p : points) p /= h;
    results.push_back(points);
    mins.push_back(quality_stats(g.mesh, points).min_sj);
  }
  for (size_t k = 1; k < results.size(); ++k) {
    double worst = 0;
    for (size_t v = 0; v < results[0].size(); ++v)
      worst = std::max(worst, (results[k][v] - results[0][v]).norm());
    EXPECT_LE(worst, 1e-9) << "scale " << scales[k];
    EXPECT_NEAR(mins[k], mins[0], 1e-9) << "scale " << scales[k];
  }
  EXPECT_NE(results[0], unit.mesh.points);  // polish did move vertices
}

TEST(PolishStage, ReleasedBoundaryStaysWithinTheDeviationBound) {
  // A grid whose boundary vertices slid far within their faces and edges:
  // boundary hexes stay below the threshold, so polish releases the worst hexes' corners,
  // features and then surface vertices. Every boundary vertex must end
  // within 0.9 of the deviation bound of the box, and the minimum may only
  // rise.
  GridCase g(4);
  slide_boundary(g, 0.3);
  // Every hex counts as bad, so the sweeps stall below the threshold and
  // the release rounds run.
  g.options.polish_sj_threshold = 1.0;
  const QualityStats before = quality_stats(g.mesh, g.mesh.points);
  ASSERT_EQ(before.inverted, 0);
  ASSERT_LT(before.min_sj, g.options.polish_sj_threshold);
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_polish_stage(), points);
  const QualityStats after = quality_stats(g.mesh, points);
  EXPECT_GE(after.min_sj, before.min_sj) << r.note;
  EXPECT_EQ(after.inverted, 0);
  const double bound = 0.9 * g.options.max_boundary_deviation * std::sqrt(3.0) * g.surface_size();
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if (g.classes.vert_class[v] == VertClass::Interior) continue;
    double d = 1e300;
    for (int patch = 0; patch < 6; ++patch)
      d = std::min(d, (g.surface.closest_on_patch(patch, points[v]).point - points[v]).norm());
    EXPECT_LE(d, bound * (1 + 1e-9)) << "vertex " << v << ": " << r.note;
  }
  // With the release off, nothing leaves the box.
  g.options.polish_release = false;
  auto kept = g.mesh.points;
  const StageResult r2 = g.run(*make_polish_stage(), kept);
  EXPECT_EQ(r2.note.find("released"), std::string::npos) << r2.note;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if (g.classes.vert_class[v] == VertClass::Interior) continue;
    double d = 1e300;
    for (int patch = 0; patch < 6; ++patch)
      d = std::min(d, (g.surface.closest_on_patch(patch, kept[v]).point - kept[v]).norm());
    EXPECT_LE(d, 1e-12) << "vertex " << v;
  }
  EXPECT_NE(r.note.find("left the surface"), std::string::npos) << r.note;
}

TEST(PolishStage, NeverIncreasesTheInvertedCountOnATangledInput) {
  for (unsigned seed : {3u, 4u}) {
    GridCase g(6, true);
    perturb(g.mesh, 1.5, seed);
    const QualityStats before = quality_stats(g.mesh, g.mesh.points);
    ASSERT_GT(before.inverted, 20);
    auto points = g.mesh.points;
    std::vector<int> inverted;
    g.run(*make_polish_stage(), points, [&](const Progress& p) {
      inverted.push_back(p.inverted);
      return true;
    });
    const QualityStats after = quality_stats(g.mesh, points);
    EXPECT_LE(after.inverted, before.inverted);
    EXPECT_LT(after.inverted, before.inverted) << "it should help too";
    EXPECT_GE(after.min_sj, before.min_sj);
    for (size_t i = 1; i < inverted.size(); ++i) EXPECT_LE(inverted[i], inverted[i - 1]);
    // No hex that was valid became inverted.
    for (int h = 0; h < g.mesh.nhexes(); ++h) {
      if (before.sj[h] > 0) {
        EXPECT_GT(after.sj[h], 0) << "hex " << h;
      }
    }
  }
}

TEST(PolishStage, BoundaryStaysOnTheBoxAndPinnedVerticesDoNotMove) {
  GridCase g(5);
  slide_boundary(g, 0.35);
  perturb(g.mesh, 0.3, 8);
  std::vector<int> pinned;
  for (int v = 0; v < g.mesh.nverts(); ++v)
    if (g.classes.vert_class[v] == VertClass::Interior && v % 4 == 1) {
      g.classes.vert_class[v] = VertClass::Fixed;
      pinned.push_back(v);
    }
  const QualityStats before = quality_stats(g.mesh, g.mesh.points);
  auto points = g.mesh.points;
  g.run(*make_polish_stage(), points);
  const QualityStats after = quality_stats(g.mesh, points);
  EXPECT_GT(after.min_sj, before.min_sj);
  bool surface_moved = false, feature_moved = false;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    const VertClass c = g.classes.vert_class[v];
    const int e = g.classes.vert_entity[v];
    if (c == VertClass::Corner || c == VertClass::Fixed) {
      EXPECT_EQ(points[v], g.mesh.points[v]);
    }
    if (c == VertClass::Surface) {
      EXPECT_LE((g.surface.closest_on_patch(e, points[v]).point - points[v]).norm(), 1e-12);
      surface_moved |= (points[v] - g.mesh.points[v]).norm() > 1e-6;
    }
    if (c == VertClass::Feature) {
      EXPECT_LE((g.surface.closest_on_curve(e, points[v]).point - points[v]).norm(), 1e-12);
      feature_moved |= (points[v] - g.mesh.points[v]).norm() > 1e-6;
    }
  }
  EXPECT_TRUE(surface_moved);
  EXPECT_TRUE(feature_moved);
  EXPECT_FALSE(pinned.empty());
}

// The box's faces tilted by 0.1 rad about their centres: a reference the
// exact box (where polish projects) sits off away from the face centres, as
// the Gmsh path's fitted curves sit off its fitted patches.
class TiltedFaces : public ReferenceSurface {
 public:
  explicit TiltedFaces(double size) : box_(Eigen::Vector3d::Constant(size)), size_(size) {}
  SurfacePoint closest_on_patch(int patch, const Eigen::Vector3d& p) const override {
    const int axis = patch / 2;
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Constant(0.5 * size_);
    n[axis] = std::cos(0.1);
    n[(axis + 2) % 3] = std::sin(0.1);
    c[axis] = patch % 2 ? size_ : 0.0;
    SurfacePoint s;
    s.point = p - (p - c).dot(n) * n;
    s.direction = n;
    return s;
  }
  SurfacePoint closest_on_curve(int curve, const Eigen::Vector3d& p) const override {
    return box_.closest_on_curve(curve, p);
  }

 private:
  BoxSurface box_;
  double size_;
};

TEST(PolishStage, BoundaryMovesKeepTheBoundTheyAreMeasuredBy) {
  GridCase g(5);
  slide_boundary(g, 0.35);
  perturb(g.mesh, 0.3, 8);
  const TiltedFaces tilted(g.surface_size());
  WorkerPool pool(1);
  const BoundaryDeviation meter(g.mesh, g.topo, g.classes, tilted, g.mesh.points, pool);
  const double bound = 0.01;
  auto worst = [&](const std::vector<Eigen::Vector3d>& p) {
    double w = 0;
    for (int v = 0; v < g.mesh.nverts(); ++v) w = std::max(w, meter.vertex(v, p));
    return w;
  };
  // Without the meter, polish slides the boundary past the bound.
  auto unbounded = g.mesh.points;
  g.run(*make_polish_stage(), unbounded);
  ASSERT_GT(worst(unbounded), bound);
  const std::vector<Eigen::Vector3d> input = g.mesh.points;
  StageInput in{g.mesh, g.topo, g.classes, g.surface, input, g.options,
                std::sqrt(3.0) * g.surface_size(), {}, &meter, bound};
  auto points = g.mesh.points;
  make_polish_stage()->run(in, points);
  EXPECT_LE(worst(points), bound);
  EXPECT_GT(quality_stats(g.mesh, points).min_sj, quality_stats(g.mesh, input).min_sj);
}

TEST(PolishStage, IsDeterministic) {
  GridCase g(5, true);
  perturb(g.mesh, 0.5, 6);
  auto a = g.mesh.points, b = g.mesh.points;
  g.run(*make_polish_stage(), a);
  g.run(*make_polish_stage(), b);
  EXPECT_EQ(a, b);
}

TEST(PolishStage, StopsWhenProgressSaysSo) {
  GridCase g(5, true);
  perturb(g.mesh, 0.4, 2);
  auto points = g.mesh.points;
  int calls = 0;
  const StageResult r = g.run(*make_polish_stage(), points, [&](const Progress& p) {
    EXPECT_EQ(p.stage, "polish");
    EXPECT_EQ(p.iteration, calls + 1);
    ++calls;
    return calls < 2;
  });
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(r.iterations, 2);
}

TEST(PolishStage, RespectsTheIterationLimit) {
  GridCase g(5, true);
  perturb(g.mesh, 0.4, 2);
  g.options.polish_max_iter = 1;
  g.options.polish_mean_sweeps = 0;
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_polish_stage(), points);
  EXPECT_EQ(r.iterations, 1);
  // The mean phase has its own budget, on top of the min phase's rounds.
  g.options.polish_mean_sweeps = 2;
  auto more = g.mesh.points;
  const StageResult m = g.run(*make_polish_stage(), more);
  EXPECT_GT(m.iterations, 1);
  EXPECT_LE(m.iterations, 3);
  g.options.polish_max_iter = 0;
  auto untouched = g.mesh.points;
  g.run(*make_polish_stage(), untouched);
  EXPECT_EQ(untouched, g.mesh.points);
}

TEST(PolishStage, ResultDoesNotDependOnTheThreadCount) {
  // Large enough that colour classes of interior vertices are split over
  // threads, and that the mean phase queues more than kMinOverlap vertices
  // (17^3 interior), so its colour 0 runs while the colouring goes on.
  GridCase g(18, false);
  perturb(g.mesh, 0.4, 3);
  // The mean phase's first sweep visits every vertex, the later ones its
  // active set.
  g.options.polish_mean_sweeps = 4;
  const double before = quality_stats(g.mesh, g.mesh.points).min_sj;
  std::vector<std::vector<Eigen::Vector3d>> results;
  for (int threads : {1, 2, 3}) {
    g.options.threads = threads;
    auto points = g.mesh.points;
    g.run(*make_polish_stage(), points);
    results.push_back(points);
  }
  EXPECT_GT(quality_stats(g.mesh, results[0]).min_sj, before + 0.1);
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
}

TEST(PolishStage, MeanPhaseRaisesTheMeanAndKeepsTheMinimum) {
  // The boundary slid along the box faces, then pinned: its hexes cap the
  // minimum, so there is mean left to gain inside.
  for (unsigned seed : {4u, 5u}) {
    GridCase g(8, false);
    slide_boundary(g, 0.3);
    g.classes = test::box_classes(g.mesh, g.topo, 8, 8, 8, /*corners_only=*/true);
    g.options.polish_release = false;  // the pinned boundary stays pinned
    perturb(g.mesh, 0.4, seed);
    auto base = g.mesh.points;
    g.options.polish_mean_sweeps = 0;
    g.run(*make_polish_stage(), base);
    const QualityStats q0 = quality_stats(g.mesh, base);
    ASSERT_GT(q0.min_sj, 0);
    auto with_mean = g.mesh.points;
    g.options.polish_mean_sweeps = 3;
    const StageResult r = g.run(*make_polish_stage(), with_mean);
    const QualityStats q1 = quality_stats(g.mesh, with_mean);
    EXPECT_GE(q1.min_sj, q0.min_sj) << "seed " << seed << ": " << r.note;
    EXPECT_GT(q1.mean_sj, q0.mean_sj + 1e-3) << "seed " << seed << ": " << r.note;
    EXPECT_EQ(q1.inverted, 0);
    for (int v = 0; v < g.mesh.nverts(); ++v)
      if (g.classes.vert_class[v] == VertClass::Corner) {
        EXPECT_EQ(with_mean[v], g.mesh.points[v]);
      }
  }
}

TEST(PolishStage, MeanPhaseKeepsEachHexAtItsSecuredLevel) {
  // As above, with the default sweeps: the mean phase may lower a hex only
  // down to the final bad level L of the min phase, and one below L not at
  // all. L >= max(polish_sj_threshold, min after the min phase + 0.02), so
  // every hex must end at or above min(its SJ after the min phase, that).
  for (unsigned seed : {4u, 5u}) {
    GridCase g(8, false);
    slide_boundary(g, 0.3);
    g.classes = test::box_classes(g.mesh, g.topo, 8, 8, 8, /*corners_only=*/true);
    g.options.polish_release = false;
    perturb(g.mesh, 0.4, seed);
    auto base = g.mesh.points;
    const int sweeps = g.options.polish_mean_sweeps;
    ASSERT_GT(sweeps, 1);
    g.options.polish_mean_sweeps = 0;
    g.run(*make_polish_stage(), base);
    const QualityStats q0 = quality_stats(g.mesh, base);
    ASSERT_GT(q0.min_sj, 0);
    g.options.polish_mean_sweeps = sweeps;
    auto with_mean = g.mesh.points;
    const StageResult r = g.run(*make_polish_stage(), with_mean);
    const QualityStats q1 = quality_stats(g.mesh, with_mean);
    EXPECT_GE(q1.min_sj, q0.min_sj) << "seed " << seed << ": " << r.note;
    const double level = std::max(g.options.polish_sj_threshold, q0.min_sj + 0.02);
    int lowered = 0;
    for (int h = 0; h < g.mesh.nhexes(); ++h) {
      EXPECT_GE(q1.sj[h], std::min(q0.sj[h], level) - 1e-12) << "seed " << seed << " hex " << h;
      lowered += q1.sj[h] < q0.sj[h];
    }
    EXPECT_GT(lowered, 0) << "the mean phase should trade some hexes above the level for others";
    EXPECT_GT(q1.mean_sj, q0.mean_sj + 0.01) << "seed " << seed << ": " << r.note;
  }
}

TEST(PolishStage, MeanPhaseConvergesAndStopsByItself) {
  // A perturbed grid whose boundary slid and was then pinned: its hexes
  // hold the minimum, and the min phase leaves the rest of the mean to the
  // mean phase. Run to convergence, the mean phase must gain well beyond
  // its first sweep and end by its own test (the mean gain or an empty
  // active set), not by the sweep limit.
  GridCase g(8, false);
  slide_boundary(g, 0.3);
  g.classes = test::box_classes(g.mesh, g.topo, 8, 8, 8, /*corners_only=*/true);
  g.options.polish_release = false;
  perturb(g.mesh, 0.45, 9);
  g.options.polish_mean_sweeps = 0;
  auto none = g.mesh.points;
  g.run(*make_polish_stage(), none);
  const QualityStats q0 = quality_stats(g.mesh, none);
  g.options.polish_mean_sweeps = 1;
  auto one = g.mesh.points;
  g.run(*make_polish_stage(), one);
  const QualityStats q1 = quality_stats(g.mesh, one);
  g.options.polish_mean_sweeps = 400;
  g.options.polish_max_iter = 1000;
  auto many = g.mesh.points;
  const StageResult r = g.run(*make_polish_stage(), many);
  const QualityStats qn = quality_stats(g.mesh, many);
  EXPECT_GE(qn.min_sj, q0.min_sj) << r.note;
  // Measured: 0.712 without the mean phase, 0.791 after one sweep, 0.818
  // after nine.
  EXPECT_GT(q1.mean_sj, q0.mean_sj + 0.05) << r.note;
  EXPECT_GT(qn.mean_sj, q1.mean_sj + 0.015) << r.note;
  EXPECT_LT(r.iterations, 400) << r.note;
  EXPECT_EQ(r.note.find("sweep limit"), std::string::npos) << r.note;
  EXPECT_NE(r.note.find("mean phase"), std::string::npos) << r.note;
}

TEST(PolishStage, MovesOnlyNearTheBadHexes) {
  // A 12^3 grid with its boundary pinned: one boundary vertex pushed along
  // its face (it may not move back, so the minimum stays well below 1) and
  // one interior vertex pushed off centre. The work queue starts at the
  // hexes near the two and only spreads through hexes that stay bad, so the
  // rest of the grid is left exactly as it was.
  const int n = 12;
  GridCase g(n, /*corners_only=*/true);
  auto id = [n](int i, int j, int k) { return i + (n + 1) * (j + (n + 1) * k); };
  g.mesh.points[id(6, 6, 0)] += Eigen::Vector3d(0.35, 0.3, 0.0);
  g.mesh.points[id(6, 6, 8)] += Eigen::Vector3d(0.45, 0.4, 0.35);
  const QualityStats before = quality_stats(g.mesh, g.mesh.points);
  ASSERT_LT(before.min_sj, 0.5);
  auto points = g.mesh.points;
  const StageResult r = g.run(*make_polish_stage(), points);
  const QualityStats after = quality_stats(g.mesh, points);
  EXPECT_GT(after.min_sj, before.min_sj + 0.05) << r.note;
  EXPECT_LT(after.min_sj, 0.95) << "the pinned distortion should cap the minimum";
  int moved = 0;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const int v = id(i, j, k);
        const int ring = std::max({std::abs(i - 6), std::abs(j - 6), std::min(std::abs(k - 0), std::abs(k - 8))});
        if (points[v] != g.mesh.points[v]) ++moved;
        if (ring > 3) {
          EXPECT_EQ(points[v], g.mesh.points[v]) << "vertex (" << i << " " << j << " " << k << ")";
        }
      }
  EXPECT_GT(moved, 1);
}

TEST(PolishStage, RaisesAnUntangledPublishedMesh) {
  const std::string dir = HEXFRAME_SHARED_DATA;
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no shared data at " << dir;
  const HexMesh mesh = read_mesh(dir + "/block_in.mesh");
  const HexTopology topo = build_topology(mesh);
  const BoundaryClasses classes = classify_boundary(mesh, topo, BoundaryOptions{});
  const auto surface = make_mesh_surface(mesh, mesh.points, topo, classes);
  Options options;
  // Every vertex keeps its class here (released vertices leave their curve
  // or surface by design: their own tests cover that).
  options.polish_release = false;
  StageInput in{mesh, topo, classes, *surface, mesh.points, options, 1.0, {}};
  auto points = mesh.points;
  make_untangle_stage()->run(in, points);
  const QualityStats untangled = quality_stats(mesh, points);
  ASSERT_EQ(untangled.inverted, 0);
  std::vector<double> mins;
  StageInput in2{mesh, topo, classes, *surface, mesh.points, options, 1.0, [&](const Progress& p) {
                   mins.push_back(p.min_sj);
                   return true;
                 }};
  make_polish_stage()->run(in2, points);
  const QualityStats polished = quality_stats(mesh, points);
  EXPECT_EQ(polished.inverted, 0);
  EXPECT_GT(polished.min_sj, untangled.min_sj + 0.2);
  for (size_t i = 1; i < mins.size(); ++i) EXPECT_GE(mins[i], mins[i - 1]);
  for (int v = 0; v < mesh.nverts(); ++v) {
    const VertClass c = classes.vert_class[v];
    if (c == VertClass::Corner || c == VertClass::Fixed) {
      EXPECT_EQ(points[v], mesh.points[v]);
    } else if (c == VertClass::Surface) {
      EXPECT_LE((surface->closest_on_patch(classes.vert_entity[v], points[v]).point - points[v]).norm(), 1e-9);
    } else if (c == VertClass::Feature) {
      EXPECT_LE((surface->closest_on_curve(classes.vert_entity[v], points[v]).point - points[v]).norm(), 1e-9);
    }
  }
}

}  // namespace
}  // namespace hexframe
