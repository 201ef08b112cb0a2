// run_pipeline: stage order, per-stage reports, never-worse guard, boundary
// bound, cancellation, and results on grids and (when present) shared meshes.
#include "hexframe/optimize/pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

double max_move(const std::vector<Vector3d>& a, const std::vector<Vector3d>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

// A tet-subdivision hex mesh, like Gmsh's SubdivisionAlgorithm=2: an
// n x n x n grid of unit cubes, each split into the 6 Kuhn tets along its
// main diagonal (conforming), each tet into 4 hexes (one per tet corner:
// the corner, its 3 edge midpoints, its 3 face centers, the tet center).
// Valid, and almost no interior vertex has 8 hexes.
HexMesh make_subdivided_cubes(int n) {
  HexMesh m;
  std::map<std::vector<int>, int> made;  // sorted grid corners -> vertex
  auto corner = [&](int i, int j, int k) { return i + (n + 1) * (j + (n + 1) * k); };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) m.points.emplace_back(i, j, k);
  auto mid = [&](std::vector<int> ids) {  // the centroid of grid corners `ids`
    std::sort(ids.begin(), ids.end());
    auto it = made.find(ids);
    if (it != made.end()) return it->second;
    Vector3d c = Vector3d::Zero();
    for (int id : ids) c += m.points[id];
    m.points.push_back(c / static_cast<double>(ids.size()));
    return made[ids] = static_cast<int>(m.points.size()) - 1;
  };
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& perm : perms) {
          std::array<int, 4> t;
          int x[3] = {i, j, k};
          t[0] = corner(x[0], x[1], x[2]);
          for (int s = 0; s < 3; ++s) {
            ++x[perm[s]];
            t[s + 1] = corner(x[0], x[1], x[2]);
          }
          const int center = mid({t[0], t[1], t[2], t[3]});
          for (int a = 0; a < 4; ++a) {
            const int b = t[(a + 1) % 4], c = t[(a + 2) % 4], d = t[(a + 3) % 4];
            std::array<int, 8> hex = {t[a],           mid({t[a], b}),    mid({t[a], b, c}),
                                      mid({t[a], c}), mid({t[a], d}),    mid({t[a], b, d}),
                                      center,         mid({t[a], c, d})};
            m.hexes.push_back(hex);
            m.hex_tags.push_back(0);
            if (hex_scaled_jacobian(m, m.points, static_cast<int>(m.hexes.size()) - 1) < 0) {
              std::swap(hex[1], hex[3]);  // mirror: swap the b and c sides
              std::swap(hex[5], hex[7]);
              m.hexes.back() = hex;
            }
          }
        }
  return m;
}

TEST(Pipeline, AutoSkipsTheFrameStageOnAValidIrregularMesh) {
  const HexMesh mesh = make_subdivided_cubes(3);
  const QualityStats in = quality_stats(mesh);
  ASSERT_EQ(in.inverted, 0);
  ASSERT_GT(in.min_sj, 0.0);
  std::vector<Vector3d> pts = mesh.points;
  const Report r = run_pipeline(mesh, pts, Options{}, {}, nullptr, nullptr);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[0].name, "frame");
  EXPECT_EQ(r.stages[0].iterations, 0);
  EXPECT_EQ(r.stages[0].note.rfind("not run: no inverted hex and an irregular mesh", 0), 0u)
      << r.stages[0].note;
  EXPECT_EQ(r.stages[1].note, "not needed");
  EXPECT_GE(r.output.min_sj, r.input.min_sj);
  // The frame stage alone still runs on it when asked for.
  std::vector<Vector3d> pf = mesh.points;
  Options o;
  o.method = "frame";
  const Report rf = run_pipeline(mesh, pf, o, {}, nullptr, nullptr);
  EXPECT_GE(rf.stages[0].iterations, 1);
}

TEST(Pipeline, AutoRunsTheFrameStageOnATangledIrregularMesh) {
  HexMesh mesh = make_subdivided_cubes(3);
  perturb(mesh, 0.6, 5);
  ASSERT_GT(quality_stats(mesh).inverted, 0);
  std::vector<Vector3d> pts = mesh.points;
  const Report r = run_pipeline(mesh, pts, Options{}, {}, nullptr, nullptr);
  EXPECT_GE(r.stages[0].iterations, 1) << r.stages[0].note;
  EXPECT_LE(r.output.inverted, r.input.inverted);
}

TEST(Pipeline, AutoRunsTheFrameStageOnAValidStructuredMesh) {
  // A graded grid (valid, every interior vertex in 8 hexes): frame runs.
  HexMesh mesh = test::make_grid(5, 5, 5);
  for (auto& p : mesh.points) p.x() = p.x() * p.x() / 5.0 + 0.2 * p.x();
  ASSERT_EQ(quality_stats(mesh).inverted, 0);
  std::vector<Vector3d> pts = mesh.points;
  const Report r = run_pipeline(mesh, pts, Options{}, {}, nullptr, nullptr);
  EXPECT_GE(r.stages[0].iterations, 1) << r.stages[0].note;
  EXPECT_GE(r.output.min_sj, r.input.min_sj);
}

TEST(Pipeline, PerfectGridIsAFixedPointOfTheWholePipeline) {
  const HexMesh mesh = test::make_grid(5, 4, 3, 0.25);
  for (const char* method : {"auto", "frame", "untangle", "polish"}) {
    std::vector<Vector3d> pts = mesh.points;
    Options o;
    o.method = method;
    const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
    EXPECT_LT(max_move(pts, mesh.points), 1e-9) << method;
    EXPECT_FALSE(r.kept_input) << method;
    EXPECT_EQ(r.output.inverted, 0);
    EXPECT_NEAR(r.output.min_sj, 1.0, 1e-9);
  }
}

TEST(Pipeline, AutoRunsFrameUntangleIfNeededThenPolish) {
  const HexMesh mesh = test::make_grid(3, 3, 3);
  std::vector<Vector3d> pts = mesh.points;
  const Report r = run_pipeline(mesh, pts, Options{}, {}, nullptr, nullptr);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[0].name, "frame");
  EXPECT_EQ(r.stages[1].name, "untangle");
  EXPECT_EQ(r.stages[1].note, "not needed");
  EXPECT_EQ(r.stages[2].name, "polish");
  EXPECT_EQ(r.nhexes, 27);
  EXPECT_EQ(r.nverts, 64);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.message.find('\n'), std::string::npos);
}

TEST(Pipeline, PerturbedGridComesBackValid) {
  for (BoundaryMode mode : {BoundaryMode::Corners, BoundaryMode::Features}) {
    HexMesh mesh = test::make_grid(8, 8, 8);
    perturb(mesh, 0.5, 21);
    const QualityStats before = quality_stats(mesh);
    ASSERT_GT(before.inverted, 0);
    std::vector<Vector3d> pts = mesh.points;
    Options o;
    o.boundary.mode = mode;
    const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
    const QualityStats after = quality_stats(mesh, pts);
    EXPECT_EQ(after.inverted, 0);
    EXPECT_EQ(r.output.inverted, 0);
    EXPECT_GT(after.min_sj, before.min_sj);
    EXPECT_NEAR(r.output.min_sj, after.min_sj, 1e-12);
    EXPECT_EQ(r.input.inverted, before.inverted);
    EXPECT_FALSE(r.kept_input);
  }
}

TEST(Pipeline, HexesTheFrameStageHandsOffAreUntangled) {
  // The frame stage's first iteration leaves 12 inverted on this grid
  // (frame_stage_test); with a hand-off budget of 12 the untangle stage
  // takes over from there.
  HexMesh mesh = test::make_grid(10, 10, 10);
  perturb(mesh, 1.5, 3);
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  o.boundary.mode = BoundaryMode::Corners;
  o.frame_handoff_fraction = 12.5 / mesh.nhexes();
  const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[0].iterations, 1);
  EXPECT_EQ(r.stages[0].quality.inverted, 12);
  EXPECT_NE(r.stages[0].note.find("few enough left"), std::string::npos) << r.stages[0].note;
  EXPECT_GT(r.stages[1].iterations, 0);
  EXPECT_EQ(r.stages[1].quality.inverted, 0);
  EXPECT_EQ(r.output.inverted, 0);
  EXPECT_EQ(quality_stats(mesh, pts).inverted, 0);
  // The frame stage alone does not hand off: nothing would finish the rest.
  o.method = "frame";
  std::vector<Vector3d> alone = mesh.points;
  const Report f = run_pipeline(mesh, alone, o, {}, nullptr, nullptr);
  ASSERT_EQ(f.stages.size(), 1u);
  EXPECT_EQ(f.stages[0].iterations, 2);
  EXPECT_EQ(f.stages[0].note.find("few enough left"), std::string::npos) << f.stages[0].note;
  EXPECT_EQ(f.output.inverted, 0);
}

TEST(Pipeline, OneDisplacedVertexIsFixedByTheFrameStageAlone) {
  HexMesh mesh = test::make_grid(6, 6, 6);
  mesh.points[3 + 7 * (3 + 7 * 3)] += Vector3d(0.9, 0.8, 0.85);
  ASSERT_GT(quality_stats(mesh).inverted, 0);
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  o.method = "frame";
  const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_EQ(r.stages[0].quality.inverted, 0);
  EXPECT_LE(r.stages[0].iterations, 2);
  EXPECT_EQ(quality_stats(mesh, pts).inverted, 0);
}

TEST(Pipeline, CornersModeKeepsEveryBoundaryVertex) {
  HexMesh mesh = test::make_grid(6, 5, 4);
  perturb(mesh, 0.6, 4);
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  o.boundary.mode = BoundaryMode::Corners;
  const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
  const HexTopology topo = build_topology(mesh);
  for (int v = 0; v < mesh.nverts(); ++v)
    if (topo.vert_is_boundary[v]) {
      EXPECT_EQ(pts[v], mesh.points[v]) << v;
    }
  EXPECT_EQ(r.boundary_deviation, 0.0);
}

TEST(Pipeline, FeaturesModeStaysWithinTheDeviationBound) {
  // A grid bent into a quarter annulus: curved boundary patches.
  HexMesh mesh = test::make_grid(4, 6, 3);
  for (auto& p : mesh.points) {
    const double r = 2.0 + p.x() * 0.5, a = p.y() / 6.0 * 1.5707963;
    p = Vector3d(r * std::cos(a), r * std::sin(a), p.z() * 0.5);
  }
  ASSERT_EQ(quality_stats(mesh).inverted, 0);
  perturb(mesh, 0.4, 8);
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
  EXPECT_LE(r.boundary_deviation, o.max_boundary_deviation);
  for (const auto& s : r.stages) EXPECT_LE(s.boundary_deviation, o.max_boundary_deviation);
  EXPECT_EQ(r.output.inverted, 0) << r.message << " | " << r.stages[0].note << " | "
                                  << r.stages[1].note << " | " << r.stages[2].note;
}

TEST(Pipeline, NeverWorseReturnsAnUnimprovableInputUnchanged) {
  // One hex, every vertex on the boundary, Fixed mode: nothing can move, and
  // the hex is inverted (a vertex pushed through the opposite face).
  auto c = test::unit_cube();
  c[6] = Vector3d(0.2, 0.2, -0.5);
  const HexMesh mesh = test::make_hex(c);
  ASSERT_EQ(quality_stats(mesh).inverted, 1);
  for (const char* method : {"auto", "frame", "untangle", "polish"}) {
    std::vector<Vector3d> pts = mesh.points;
    Options o;
    o.method = method;
    o.boundary.mode = BoundaryMode::Fixed;
    const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
    EXPECT_EQ(pts, mesh.points) << method;
    EXPECT_EQ(r.output.inverted, 1);
    EXPECT_EQ(r.output.min_sj, r.input.min_sj);
    EXPECT_TRUE(r.kept_input || r.message.rfind("unchanged", 0) == 0) << r.message;
  }
}

TEST(Pipeline, ResultIsNeverWorseOnASingleInvertedHex) {
  // Features mode, default options: whatever the stages do, the result is
  // not worse than the input.
  auto c = test::unit_cube();
  c[6] = Vector3d(0.3, 0.3, 0.3);
  const HexMesh mesh = test::make_hex(c);
  std::vector<Vector3d> pts = mesh.points;
  const Report r = run_pipeline(mesh, pts, Options{}, {}, nullptr, nullptr);
  EXPECT_LE(quality_stats(mesh, pts).inverted, quality_stats(mesh).inverted);
  EXPECT_GE(quality_stats(mesh, pts).min_sj, quality_stats(mesh).min_sj);
  EXPECT_FALSE(r.message.empty());
}

TEST(Pipeline, ProgressCanCancel) {
  HexMesh mesh = test::make_grid(6, 6, 6);
  perturb(mesh, 0.8, 2);
  std::vector<Vector3d> pts = mesh.points;
  int calls = 0;
  const Report r = run_pipeline(
      mesh, pts, Options{},
      [&](const Progress&) {
        ++calls;
        return false;
      },
      nullptr, nullptr);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.stages.size(), 3u);
  EXPECT_EQ(r.stages[2].note, "skipped: cancelled");
  // Never worse holds for a cancelled run too.
  EXPECT_LE(r.output.inverted, r.input.inverted);
  EXPECT_GE(r.output.min_sj, r.input.min_sj);
}

TEST(Pipeline, TimeLimitStopsTheRun) {
  HexMesh mesh = test::make_grid(6, 6, 6);
  perturb(mesh, 0.8, 2);
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  o.time_limit_s = 1e-9;
  const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
  EXPECT_TRUE(r.cancelled);
}

TEST(Pipeline, TimeLimitStopsInsideTheFrameStage) {
  // 40^3 hexes, tangled. The limit is set past the pipeline's setup (timed
  // here with a frame stage that does nothing) but well inside the first
  // frame iteration (about 10x the setup), so it is met inside that
  // iteration, where the stage polls (construction, assembly, every CG
  // iteration). Stopped, reported, never worse.
  HexMesh mesh = test::make_grid(40, 40, 40);
  perturb(mesh, 0.6, 11);
  const QualityStats in = quality_stats(mesh);
  ASSERT_GT(in.inverted, 0);
  Options setup_only;
  setup_only.method = "frame";
  setup_only.max_iter = 0;
  std::vector<Vector3d> p0 = mesh.points;
  const double setup = run_pipeline(mesh, p0, setup_only, {}, nullptr, nullptr).seconds;
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  o.time_limit_s = 2 * setup + 0.05;
  const Report r = run_pipeline(mesh, pts, o, {}, nullptr, nullptr);
  EXPECT_TRUE(r.cancelled);
  ASSERT_EQ(r.stages.size(), 3u);
  EXPECT_NE(r.stages[0].note, "skipped: cancelled");  // the frame stage was entered
  EXPECT_NE(r.stages[0].note.find("cancelled"), std::string::npos) << r.stages[0].note;
  EXPECT_LT(r.stages[0].iterations, o.max_iter);
  EXPECT_EQ(r.stages[2].note, "skipped: cancelled");
  EXPECT_NE(r.message.find("stopped early"), std::string::npos) << r.message;
  const QualityStats out = quality_stats(mesh, pts);
  EXPECT_LE(out.inverted, in.inverted);
  EXPECT_GE(out.min_sj, in.min_sj);
}

TEST(Pipeline, PollsDoNotReachTheCallersCallback) {
  // The frame stage polls inside its iterations; the caller's callback sees
  // only per-iteration reports (figures set, poll false).
  HexMesh mesh = test::make_grid(12, 12, 12);
  perturb(mesh, 0.6, 13);
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  o.method = "frame";
  int calls = 0;
  const Report r = run_pipeline(
      mesh, pts, o,
      [&](const Progress& p) {
        EXPECT_FALSE(p.poll);
        EXPECT_GE(p.iteration, 1);
        ++calls;
        return true;
      },
      nullptr, nullptr);
  EXPECT_EQ(calls, r.stages[0].iterations);
  EXPECT_EQ(static_cast<int>(r.stages[0].solver_iterations.size()), r.stages[0].iterations);
}

TEST(Pipeline, AGivenTopologyGivesTheSameResultAndAForeignOneThrows) {
  HexMesh mesh = test::make_grid(6, 6, 6);
  perturb(mesh, 0.5, 17);
  const HexTopology topo = build_topology(mesh);
  std::vector<Vector3d> a = mesh.points, b = mesh.points;
  const Report ra = run_pipeline(mesh, a, Options{}, {}, nullptr, nullptr);
  const Report rb = run_pipeline(mesh, b, Options{}, {}, nullptr, nullptr, &topo);
  EXPECT_EQ(a, b);
  EXPECT_EQ(ra.output.min_sj, rb.output.min_sj);
  const HexTopology other = build_topology(test::make_grid(2, 2, 2));
  std::vector<Vector3d> c = mesh.points;
  EXPECT_THROW(run_pipeline(mesh, c, Options{}, {}, nullptr, nullptr, &other), Error);
}

TEST(Pipeline, RejectsAnUnknownMethod) {
  const HexMesh mesh = test::make_grid(1, 1, 1);
  std::vector<Vector3d> pts = mesh.points;
  Options o;
  o.method = "laplace";
  EXPECT_THROW(run_pipeline(mesh, pts, o, {}, nullptr, nullptr), Error);
}

TEST(Pipeline, SharedEdgeConeInputComesBackValid) {
  const std::string path = std::string(HEXFRAME_SHARED_DATA) + "/block_in.mesh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data";
  const HexMesh mesh = read_mesh(path);
  std::vector<Vector3d> pts = mesh.points;
  const Report r = run_pipeline(mesh, pts, Options{}, {}, nullptr, nullptr);
  EXPECT_GT(r.input.inverted, 0);
  EXPECT_EQ(r.output.inverted, 0);
  EXPECT_LE(r.boundary_deviation, 0.005);
}

}  // namespace
}  // namespace hexframe
