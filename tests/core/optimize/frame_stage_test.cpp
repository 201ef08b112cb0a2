// The frame stage (the paper's method): fixed point, energies, untangling,
// boundary handling, cancellation, scale invariance.
#include "hexframe/optimize/frame_stage.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "hexframe/optimize/linear_solve.h"
#include "hexframe/util/worker_pool.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

// The faces of an axis-aligned box as reference: patch 2a + s is the face
// x_a = lo_a (s = 0) or hi_a (s = 1); curve 4a + 2 s1 + s2 is the edge along
// axis a with x_{a+1} at side s1 and x_{a+2} at side s2.
class BoxSurface final : public ReferenceSurface {
 public:
  BoxSurface(Vector3d lo, Vector3d hi) : lo_(lo), hi_(hi) {}
  SurfacePoint closest_on_patch(int patch, const Vector3d& x) const override {
    const int a = patch / 2;
    Vector3d q = x.cwiseMax(lo_).cwiseMin(hi_);
    q[a] = patch % 2 ? hi_[a] : lo_[a];
    Vector3d n = Vector3d::Zero();
    n[a] = patch % 2 ? 1.0 : -1.0;
    return {q, n};
  }
  SurfacePoint closest_on_curve(int curve, const Vector3d& x) const override {
    const int a = curve / 4, b = (a + 1) % 3, c = (a + 2) % 3;
    Vector3d q = x.cwiseMax(lo_).cwiseMin(hi_);
    q[b] = (curve >> 1) & 1 ? hi_[b] : lo_[b];
    q[c] = curve & 1 ? hi_[c] : lo_[c];
    Vector3d t = Vector3d::Zero();
    t[a] = 1.0;
    return {q, t};
  }

 private:
  Vector3d lo_, hi_;
};

// S / F / C classes of a box-shaped mesh by which box faces a vertex lies on.
BoundaryClasses box_classes(const HexMesh& mesh, const HexTopology& topo, const Vector3d& lo,
                            const Vector3d& hi, BoundaryMode mode) {
  BoundaryClasses c;
  const int nv = mesh.nverts();
  c.vert_class.assign(nv, VertClass::Interior);
  c.vert_entity.assign(nv, -1);
  const double eps = 1e-9 * (hi - lo).norm();
  auto sides = [&](const Vector3d& x, std::array<int, 3>& side) {
    int count = 0;
    for (int a = 0; a < 3; ++a) {
      side[a] = std::abs(x[a] - lo[a]) < eps ? 0 : std::abs(x[a] - hi[a]) < eps ? 1 : -1;
      count += side[a] >= 0;
    }
    return count;
  };
  for (int v = 0; v < nv; ++v) {
    if (!topo.vert_is_boundary[v]) continue;
    std::array<int, 3> side;
    const int count = sides(mesh.points[v], side);
    if (mode == BoundaryMode::Fixed) {
      c.vert_class[v] = VertClass::Fixed;
    } else if (mode == BoundaryMode::Corners || count == 3) {
      c.vert_class[v] = VertClass::Corner;
    } else if (count == 1) {
      c.vert_class[v] = VertClass::Surface;
      for (int a = 0; a < 3; ++a)
        if (side[a] >= 0) c.vert_entity[v] = 2 * a + side[a];
    } else {
      c.vert_class[v] = VertClass::Feature;
      for (int a = 0; a < 3; ++a)
        if (side[a] < 0) c.vert_entity[v] = 4 * a + 2 * side[(a + 1) % 3] + side[(a + 2) % 3];
    }
  }
  for (const auto& q : topo.boundary) {
    Vector3d f = Vector3d::Zero();
    for (int v : q.verts) f += mesh.points[v] / 4.0;
    std::array<int, 3> side;
    sides(f, side);
    int patch = -1;
    for (int a = 0; a < 3; ++a)
      if (side[a] >= 0) patch = 2 * a + side[a];
    c.quad_patch.push_back(patch);
  }
  c.npatches = 6;
  c.ncurves = 12;
  return c;
}

// A grid with everything a stage needs, for one boundary mode.
struct GridCase {
  HexMesh mesh;
  HexTopology topo;
  BoundaryClasses classes;
  std::unique_ptr<BoxSurface> surface;
  std::vector<Vector3d> input;
  Options options;
  double diagonal = 0;

  GridCase(HexMesh m, const Vector3d& lo, const Vector3d& hi, BoundaryMode mode)
      : mesh(std::move(m)) {
    topo = build_topology(mesh);
    classes = box_classes(mesh, topo, lo, hi, mode);
    surface = std::make_unique<BoxSurface>(lo, hi);
    input = mesh.points;
    options.boundary.mode = mode;
    diagonal = (hi - lo).norm();
  }
  StageInput stage_input(std::function<bool(const Progress&)> progress = {}) const {
    return StageInput{mesh, topo, classes, *surface, input, options, diagonal, progress};
  }
};

double max_move(const std::vector<Vector3d>& a, const std::vector<Vector3d>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

HexMesh shifted_grid(int nx, int ny, int nz, double h, const Vector3d& origin) {
  HexMesh m = test::make_grid(nx, ny, nz, h);
  for (auto& p : m.points) p += origin;
  return m;
}

TEST(FrameStage, PerfectGridIsAFixedPointInEveryBoundaryMode) {
  const double h = 0.37;
  const Vector3d o(1.3, -2.1, 0.7);
  for (BoundaryMode mode : {BoundaryMode::Features, BoundaryMode::Corners, BoundaryMode::Fixed}) {
    GridCase g(shifted_grid(5, 4, 6, h, o), o, o + Vector3d(5 * h, 4 * h, 6 * h), mode);
    std::vector<Vector3d> pts = g.input;
    auto stage = make_frame_stage();
    const StageResult r = stage->run(g.stage_input(), pts);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_FALSE(r.cancelled);
    EXPECT_LT(max_move(pts, g.input), 1e-9) << "mode " << static_cast<int>(mode);
  }
}

TEST(FrameStage, EnergiesVanishOnAPerfectGrid) {
  const double h = 0.37;
  const Vector3d o(1.3, -2.1, 0.7);
  GridCase g(shifted_grid(5, 4, 6, h, o), o, o + Vector3d(5 * h, 4 * h, 6 * h),
             BoundaryMode::Features);
  const FrameEnergies e = frame_energies(g.stage_input(), g.input);
  EXPECT_NEAR(e.orthogonality, 0.0, 1e-20);
  EXPECT_NEAR(e.orthogonality_cos, 0.0, 1e-20);
  EXPECT_NEAR(e.straightness, 0.0, 1e-20);
  EXPECT_NEAR(e.align, 0.0, 1e-20);
  // z'Az - 2b'z + c is a difference of large terms: what remains is rounding noise, 1.05e-9
  // with scalar Eigen (EIGEN_DONT_VECTORIZE), less with SSE sums; a skewed grid
  // gives over 1e-6 (next test).
  EXPECT_NEAR(e.linearized, 0.0, 1e-8);
}

TEST(FrameStage, EnergiesArePositiveOnASkewedGrid) {
  HexMesh m = test::make_grid(4, 4, 4);
  for (auto& p : m.points) p.x() += 0.3 * p.y() + 0.05 * p.z() * p.z();
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(4, 4, 4), BoundaryMode::Corners);
  const FrameEnergies e = frame_energies(g.stage_input(), g.input);
  EXPECT_GT(e.orthogonality, 1e-3);
  EXPECT_GT(e.orthogonality_cos, 1e-3);
  EXPECT_GT(e.straightness, 1e-6);
  EXPECT_GT(e.linearized, 1e-6);
}

TEST(FrameStage, OneDisplacedVertexIsUntangledByTheFrameStageAlone) {
  for (int variant = 0; variant < 3; ++variant) {
    const BoundaryMode mode = variant == 1 ? BoundaryMode::Features : BoundaryMode::Corners;
    HexMesh m = test::make_grid(6, 6, 6);
    const int v = 3 + 7 * (3 + 7 * 3);
    m.points[v] += Vector3d(0.9, 0.8, 0.85);
    GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(6, 6, 6), mode);
    g.options.frame_step_control = variant != 2;  // 2: the paper's method alone
    ASSERT_GT(quality_stats(g.mesh, g.input).inverted, 0);
    std::vector<Vector3d> pts = g.input;
    const StageResult r = make_frame_stage()->run(g.stage_input(), pts);
    const QualityStats after = quality_stats(g.mesh, pts);
    EXPECT_EQ(after.inverted, 0);
    EXPECT_GT(after.min_sj, 0.5);
    EXPECT_LE(r.iterations, 2);
  }
}

TEST(FrameStage, PerturbedGridHalfAmountBecomesValidInCornersMode) {
  HexMesh m = test::make_grid(8, 8, 8);
  perturb(m, 0.5, 7);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(8, 8, 8), BoundaryMode::Corners);
  std::vector<Vector3d> pts = g.input;
  make_frame_stage()->run(g.stage_input(), pts);
  EXPECT_EQ(quality_stats(g.mesh, pts).inverted, 0);
}

TEST(FrameStage, CornersModeNeverMovesBoundaryVertices) {
  HexMesh m = test::make_grid(6, 5, 4);
  perturb(m, 0.6, 3);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(6, 5, 4), BoundaryMode::Corners);
  std::vector<Vector3d> pts = g.input;
  make_frame_stage()->run(g.stage_input(), pts);
  int moved_interior = 0;
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if (g.topo.vert_is_boundary[v])
      EXPECT_EQ(pts[v], g.input[v]) << "boundary vertex " << v;
    else
      moved_interior += pts[v] != g.input[v];
  }
  EXPECT_GT(moved_interior, 0);
}

TEST(FrameStage, FeaturesModeKeepsBoundaryOnTheBoxAndCornersInPlace) {
  // Slide surface vertices inside their faces: the reference is unchanged.
  HexMesh m = test::make_grid(6, 6, 6);
  for (auto& p : m.points) {
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const bool on_face = p[a] == 0 || p[a] == 6;
      const bool inside = p[b] > 0 && p[b] < 6 && p[c] > 0 && p[c] < 6;
      if (on_face && inside) p[b] += 0.3 * std::sin(3.0 * p[c] + p[b]);
    }
  }
  perturb(m, 0.3, 11);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(6, 6, 6), BoundaryMode::Features);
  std::vector<Vector3d> pts = g.input;
  make_frame_stage()->run(g.stage_input(), pts);
  EXPECT_EQ(quality_stats(g.mesh, pts).inverted, 0);
  for (int v = 0; v < g.mesh.nverts(); ++v) {
    if (!g.topo.vert_is_boundary[v]) continue;
    int on = 0;
    for (int a = 0; a < 3; ++a) on += std::abs(pts[v][a]) < 1e-12 || std::abs(pts[v][a] - 6) < 1e-12;
    EXPECT_GE(on, 1) << "vertex " << v << " left the box";
    if (g.classes.vert_class[v] == VertClass::Corner) {
      EXPECT_EQ(pts[v], g.input[v]);
    }
    if (g.classes.vert_class[v] == VertClass::Feature) {
      EXPECT_GE(on, 2);
    }
  }
}

TEST(FrameStage, SameBitsOnAnyThreadCount) {
  // Over a chunk of the assembly (1024 hexes) and big enough for CG, with
  // Surface and Feature unknowns (their closest points run side by side).
  HexMesh m = test::make_grid(13, 12, 11);
  perturb(m, 0.45, 5);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(13, 12, 11), BoundaryMode::Features);
  g.options.max_iter = 3;
  std::vector<Vector3d> serial;
  StageResult first;
  for (int threads : {1, 2, 3}) {
    g.options.threads = threads;
    std::vector<Vector3d> pts = g.input;
    const StageResult r = make_frame_stage()->run(g.stage_input(), pts);
    ASSERT_GE(r.iterations, 1);
    if (threads == 1) {
      serial = pts;
      first = r;
      EXPECT_GT(max_move(pts, g.input), 0.01);
      continue;
    }
    EXPECT_EQ(r.solver_iterations, first.solver_iterations) << threads << " threads";
    EXPECT_TRUE(pts == serial) << threads << " threads: largest difference " << max_move(pts, serial);
  }
}

TEST(FrameStage, FixedVerticesNeverMove) {
  HexMesh m = test::make_grid(5, 5, 5);
  perturb(m, 0.5, 5);
  m.locked.assign(m.nverts(), 0);
  const int locked = 2 + 6 * (2 + 6 * 2);
  m.locked[locked] = 1;
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(5, 5, 5), BoundaryMode::Fixed);
  g.classes.vert_class[locked] = VertClass::Fixed;
  std::vector<Vector3d> pts = g.input;
  make_frame_stage()->run(g.stage_input(), pts);
  EXPECT_EQ(pts[locked], g.input[locked]);
  for (int v = 0; v < g.mesh.nverts(); ++v)
    if (g.topo.vert_is_boundary[v]) {
      EXPECT_EQ(pts[v], g.input[v]);
    }
}

TEST(FrameStage, ResultDoesNotDependOnScale) {
  std::vector<Vector3d> result[2];
  const double scales[2] = {1.0, 1000.0};
  for (int s = 0; s < 2; ++s) {
    HexMesh m = test::make_grid(5, 5, 5, scales[s]);
    perturb(m, 0.5, 9);
    GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d::Constant(5 * scales[s]),
               BoundaryMode::Features);
    g.options.max_iter = 2;
    result[s] = g.input;
    make_frame_stage()->run(g.stage_input(), result[s]);
  }
  double worst = 0;
  for (size_t v = 0; v < result[0].size(); ++v)
    worst = std::max(worst, (result[1][v] / scales[1] - result[0][v]).norm());
  EXPECT_LT(worst, 1e-6);
}

TEST(FrameStage, StopsWhenProgressReturnsFalse) {
  HexMesh m = test::make_grid(6, 6, 6);
  perturb(m, 0.9, 1);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(6, 6, 6), BoundaryMode::Corners);
  int calls = 0;
  std::vector<Vector3d> pts = g.input;
  const StageResult r = make_frame_stage()->run(g.stage_input([&](const Progress& p) {
    EXPECT_EQ(p.stage, "frame");
    if (p.poll) return true;  // polls from inside the iteration
    EXPECT_EQ(p.iteration, calls + 1);
    ++calls;
    return false;
  }), pts);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_TRUE(r.cancelled);
  ASSERT_EQ(r.solver_iterations.size(), 1u);
  EXPECT_GT(r.solver_iterations[0], 0);
}

TEST(FrameStage, HandsOffWhenFewEnoughHexesAreLeftInverted) {
  // Measured: 12 hexes left inverted after the first iteration, none after
  // the second.
  HexMesh m = test::make_grid(10, 10, 10);
  perturb(m, 1.5, 3);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(10, 10, 10), BoundaryMode::Corners);
  g.options.frame_handoff_fraction = 0;  // the paper's rule: until none is inverted
  std::vector<int> counts;
  auto record = [&](const Progress& p) {
    if (!p.poll) counts.push_back(p.inverted);
    return true;
  };
  std::vector<Vector3d> full = g.input;
  const StageResult r0 = make_frame_stage()->run(g.stage_input(record), full);
  ASSERT_GE(r0.iterations, 2) << "the case needs several iterations";
  ASSERT_GT(counts[0], 0);
  ASSERT_GT(counts[0], counts.back());
  // A fraction that leaves exactly the first iteration's count: one
  // iteration, and the note says why it stopped.
  g.options.frame_handoff_fraction = (counts[0] + 0.5) / g.mesh.nhexes();
  std::vector<Vector3d> early = g.input;
  const StageResult r1 = make_frame_stage()->run(g.stage_input(), early);
  EXPECT_EQ(r1.iterations, 1);
  EXPECT_EQ(quality_stats(g.mesh, early).inverted, counts[0]);
  EXPECT_NE(r1.note.find("few enough left for the untangle stage"), std::string::npos) << r1.note;
  // Below one hex of budget (a mesh smaller than 1 / fraction) it never
  // stops early.
  g.options.frame_handoff_fraction = 0.9 / g.mesh.nhexes();
  std::vector<Vector3d> same = g.input;
  const StageResult r2 = make_frame_stage()->run(g.stage_input(), same);
  EXPECT_EQ(r2.iterations, r0.iterations);
  EXPECT_EQ(same, full);
}

TEST(FrameStage, StopsInsideTheFirstIterationWhenAPollSaysSo) {
  // A poll (assembly, CG) returning false stops the stage before its first
  // iteration ends: nothing computed, points untouched, cancelled.
  HexMesh m = test::make_grid(12, 12, 12);
  perturb(m, 0.6, 3);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(12, 12, 12), BoundaryMode::Corners);
  for (int stop_at : {1, 2, 5}) {
    int polls = 0, reports = 0;
    std::vector<Vector3d> pts = g.input;
    const StageResult r = make_frame_stage()->run(g.stage_input([&](const Progress& p) {
      if (!p.poll) {
        ++reports;
        return true;
      }
      return ++polls < stop_at;
    }), pts);
    EXPECT_EQ(polls, stop_at);
    EXPECT_EQ(reports, 0);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_TRUE(r.cancelled);
    EXPECT_EQ(pts, g.input);
    EXPECT_FALSE(r.note.empty());
  }
}

TEST(FrameStage, ReportsSolverIterationsPerIteration) {
  HexMesh m = test::make_grid(10, 10, 10);
  perturb(m, 0.6, 7);
  GridCase g(std::move(m), Vector3d(0, 0, 0), Vector3d(10, 10, 10), BoundaryMode::Corners);
  std::vector<Vector3d> pts = g.input;
  const StageResult r = make_frame_stage()->run(g.stage_input(), pts);
  ASSERT_GE(r.iterations, 1);
  EXPECT_EQ(static_cast<int>(r.solver_iterations.size()), r.iterations);
  for (int n : r.solver_iterations) EXPECT_GT(n, 0);  // > 1000 unknowns: CG, not LDLT
  EXPECT_GT(r.solver_seconds, 0.0);
  // Deterministic: a second run gives the same counts and the same points.
  std::vector<Vector3d> again = g.input;
  const StageResult r2 = make_frame_stage()->run(g.stage_input(), again);
  EXPECT_EQ(r2.solver_iterations, r.solver_iterations);
  EXPECT_EQ(again, pts);
}

TEST(FrameStage, RejectsClassesOfAnotherMesh) {
  GridCase g(test::make_grid(2, 2, 2), Vector3d(0, 0, 0), Vector3d(2, 2, 2),
             BoundaryMode::Corners);
  g.classes.vert_class.pop_back();
  std::vector<Vector3d> pts = g.input;
  EXPECT_THROW(make_frame_stage()->run(g.stage_input(), pts), Error);
}

// solve_spd, as the frame stage calls it: lower-triangle storage, every
// preconditioner, the stop hook. A: a 3-dof-per-node grid operator (graph
// Laplacian of a 12x12x12 grid coupled between coordinates, plus a shift),
// SPD, 5184 unknowns (CG, not the direct solve).
Eigen::SparseMatrix<double> test_spd(int n, bool lower_only) {
  const int nodes = n * n * n;
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int i, int j, int k) { return i + n * (j + n * k); };
  Eigen::Matrix3d C;
  C << 2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 1.0;  // SPD coupling
  auto add_block = [&](int a, int b, double s) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (!lower_only || 3 * a + r >= 3 * b + c) t.emplace_back(3 * a + r, 3 * b + c, s * C(r, c));
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int a = id(i, j, k);
        add_block(a, a, 0.01);
        const int nb[3] = {i + 1 < n ? id(i + 1, j, k) : -1, j + 1 < n ? id(i, j + 1, k) : -1,
                           k + 1 < n ? id(i, j, k + 1) : -1};
        for (int b : nb) {
          if (b < 0) continue;
          add_block(a, a, 1.0);
          add_block(b, b, 1.0);
          add_block(b, a, -1.0);  // b > a: the lower block
          if (!lower_only) add_block(a, b, -1.0);
        }
      }
  Eigen::SparseMatrix<double> A(3 * nodes, 3 * nodes);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

TEST(LinearSolve, EveryPreconditionerSolvesTheLowerStoredSystem) {
  const Eigen::SparseMatrix<double> full = test_spd(12, false), lower = test_spd(12, true);
  ASSERT_LT(lower.nonZeros(), full.nonZeros());
  Eigen::VectorXd b(full.rows());
  for (int i = 0; i < b.size(); ++i) b[i] = std::sin(0.37 * i) + 0.1;
  Eigen::VectorXd y_full, y_lower, probe = b.cwiseProduct(b);
  spd_multiply(full, false, probe, y_full);
  spd_multiply(lower, true, probe, y_lower);
  EXPECT_LT((y_full - y_lower).norm(), 1e-12 * y_full.norm());
  for (Preconditioner pc : {Preconditioner::Diagonal, Preconditioner::BlockJacobi3,
                            Preconditioner::SymmetricGaussSeidel,
                            Preconditioner::IncompleteCholesky}) {
    for (bool lo : {false, true}) {
      SolveOptions so;
      so.preconditioner = pc;
      so.tolerance = 1e-8;
      so.lower_only = lo;
      so.blocks3 = static_cast<int>(full.rows() / 3);
      Eigen::VectorXd x;
      const SolveInfo info = solve_spd(lo ? lower : full, b, x, so);
      EXPECT_TRUE(info.converged) << info.method;
      EXPECT_GT(info.iterations, 0) << info.method;
      Eigen::VectorXd ax;
      spd_multiply(full, false, x, ax);
      EXPECT_LT((b - ax).norm(), 1e-7 * b.norm()) << info.method << " lower " << lo;
      // Deterministic: the same call gives the same bits.
      Eigen::VectorXd x2;
      EXPECT_EQ(solve_spd(lo ? lower : full, b, x2, so).iterations, info.iterations);
      EXPECT_EQ(x2, x) << info.method;
    }
  }
}

TEST(LinearSolve, LowerStoredProductGivesTheSameBitsOnAnyThreadCount) {
  // 31 944 unknowns: several ranges of the vector updates too.
  const Eigen::SparseMatrix<double> lower = test_spd(22, true), full = test_spd(22, false);
  Eigen::VectorXd b(lower.rows());
  for (int i = 0; i < b.size(); ++i) b[i] = std::cos(0.11 * i) - 0.2;
  SolveOptions so;
  so.tolerance = 1e-10;
  so.lower_only = true;
  Eigen::VectorXd serial;
  const SolveInfo base = solve_spd(lower, b, serial, so);
  ASSERT_TRUE(base.converged);
  ASSERT_EQ(base.method, "cg+diag");
  Eigen::VectorXd ax;
  spd_multiply(full, false, serial, ax);
  EXPECT_LT((b - ax).norm(), 1e-9 * b.norm());
  for (int threads : {1, 2, 3, 5}) {
    WorkerPool pool(threads);
    so.pool = &pool;
    Eigen::VectorXd x;
    const SolveInfo info = solve_spd(lower, b, x, so);
    EXPECT_EQ(info.iterations, base.iterations) << threads << " threads";
    EXPECT_EQ(x, serial) << threads << " threads";
  }
}

TEST(LinearSolve, StopHookEndsTheSolveAtTheCurrentIterate) {
  const Eigen::SparseMatrix<double> lower = test_spd(12, true);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(lower.rows());
  SolveOptions so;
  so.tolerance = 1e-10;
  so.lower_only = true;
  int polls = 0;
  so.should_stop = [&] { return ++polls > 3; };
  Eigen::VectorXd x;
  const SolveInfo info = solve_spd(lower, b, x, so);
  EXPECT_TRUE(info.stopped);
  EXPECT_FALSE(info.converged);
  EXPECT_EQ(info.iterations, 3);
  EXPECT_TRUE(x.allFinite());
  EXPECT_TRUE(std::isfinite(info.residual));
  EXPECT_GT(info.residual, so.tolerance);  // three iterations do not converge here
}

}  // namespace
}  // namespace hexframe
