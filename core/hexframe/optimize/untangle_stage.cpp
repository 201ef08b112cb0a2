#include "hexframe/optimize/untangle_stage.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hexframe/analysis/folded_hexes.h"
#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/vertex_rings.h"
#include "hexframe/analysis/vertex_colouring.h"
#include "hexframe/optimize/boundary_release.h"
#include "hexframe/optimize/explain_inverted.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "hexframe/optimize/quality_order.h"
#include "hexframe/optimize/untangle_barrier.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/portable_cbrt.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

namespace {

using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;

// eps never goes below this (normalized determinant units: 1 is ideal).
constexpr double kEpsFloor = 1e-9;
// The starting eps makes the worst frame weigh as a frame of this determinant.
constexpr double kChiStart = 0.1;
// Outer iterations without a better (inverted count, smallest determinant)
// before a pass gives up. The boundary rescue's last level (the boundary may
// leave the surface) gets its whole budget instead: its pass restarts the
// barrier at a large eps, which first inverts many more hexes before it
// untangles (several times the count it started from, for tens of outer
// iterations), and kPatience iterations without a new best would give up
// while it is still converging.
constexpr int kPatience = 20;
// The first pass (boundary pinned) gives up sooner: what it cannot untangle
// usually needs the boundary to move, and the later passes start from its
// best iterate either way.
constexpr int kPinnedPatience = 10;
// The rescue's corner and feature levels give up after this many outer
// iterations without a better iterate while none has had fewer inverted
// hexes than the level started with: then it cannot release what the
// inversions need, and the off-surface level after it may. Measured on the
// shared meshes (against kPatience there), vertex solves of the stage:
// dragon_in -20 %, sphinx -62 %, Tic-tac-toe -15 %, motor_tail -23 %;
// min SJ the same on 46 of 48 rows, sphinx 0.311 -> 0.237 and motor_tail
// 0.334 -> 0.421 (the levels end elsewhere and polish starts from there).
constexpr int kHopeless = 6;
// A vertex that moves less than this (times its edge length) does not wake
// its neighbours.
constexpr double kMoveTol = 1e-4;
// The total energy is summed in blocks of kEnergyBlock hexes, block sums in
// order, so its bits do not depend on the thread count.
constexpr int kEnergyBlock = 2048;
// The region worked on grows by one layer after every kGrowEvery outer
// iterations without progress.
constexpr int kGrowEvery = 4;
// Sweeps within an outer iteration stop when one gains less than this
// fraction of the first.
constexpr double kSweepGain = 0.05;

// Per local corner lv, the frames that depend on it (ascending) and the
// corner's coefficients in them: hex_frame_uses / hex_frame_coeff looked up
// once instead of per frame and call.
struct CornerFrames {
  int count = 0;
  std::array<int, kHexNumFrames> frame{};
  std::array<Eigen::Vector3d, kHexNumFrames> coeff;
  std::array<double, kHexNumFrames> coeff_sq{};  // coeff.squaredNorm()
};

std::array<CornerFrames, 8> make_corner_frames() {
  std::array<CornerFrames, 8> cf;
  for (int lv = 0; lv < 8; ++lv)
    for (int k = 0; k < kHexNumFrames; ++k) {
      if (!hex_frame_uses(k, lv)) continue;
      CornerFrames& c = cf[lv];
      c.frame[c.count] = k;
      c.coeff[c.count] = hex_frame_coeff(k, lv);
      c.coeff_sq[c.count] = c.coeff[c.count].squaredNorm();
      ++c.count;
    }
  return cf;
}

// One frame's barrier f(J).
double frame_barrier(const Eigen::Matrix3d& j, double eps, double lambda) {
  return barrier_value(j.squaredNorm(), j.determinant(), eps, lambda);
}

struct Untangler {
  // Inputs.
  const StageInput& in;
  const BoundaryClasses& classes;  // in.classes, or a copy with the boundary pinned
  std::vector<Eigen::Vector3d>& x;
  // Parameters.
  double lambda = 1.0;
  double eps = 1.0;
  // Working state: per hex the target edge length, per vertex its length
  // scale (the (hex, lv) incidences are in.topo.vert_hexes /
  // vert_hex_corner), the vertices that may move.
  std::vector<double> hex_size;
  std::vector<double> inv_hex_size;  // 1 / hex_size
  std::array<CornerFrames, 8> corner_frames = make_corner_frames();
  std::vector<double> vert_size;
  std::vector<int> movable;
  // Vertices to visit in the next sweep (a neighbour moved, or eps changed
  // near them), and per hex its smallest frame determinant (total_energy).
  std::vector<std::uint8_t> dirty;
  std::vector<std::uint8_t> in_region;  // the last mark_region's, per vertex
  std::vector<double> hex_dmin;
  // Threads, and the sweep's scratch: per hex the colours of the sweep's
  // vertices in it, the sweep's vertices by colour, per vertex its energy
  // change and whether it moved.
  std::unique_ptr<WorkerPool> pool;
  std::vector<std::uint64_t> hex_colours;
  ColourClasses sweep_classes;
  std::vector<double> sweep_de;
  std::vector<std::uint8_t> sweep_moved;
  // Rescue (off-surface level): per vertex, when its limit is > 0, the
  // vertex moves in 3D like an interior one but stays within that distance
  // of its own entity (OffSurfaceBound); null when no vertex is released
  // off the surface.
  const std::vector<OffSurfaceBound>* free_bound = nullptr;

  Untangler(const StageInput& input, const BoundaryClasses& cls, std::vector<Eigen::Vector3d>& points)
      : in(input), classes(cls), x(points) {}

  std::array<Eigen::Vector3d, 8> corners(int h) const {
    std::array<Eigen::Vector3d, 8> p;
    for (int lv = 0; lv < 8; ++lv) p[lv] = x[in.mesh.hexes[h][lv]];
    return p;
  }

  // Energy of hex h, and its smallest normalized frame determinant.
  double hex_energy(int h, double& dmin) const {
    const auto p = corners(h);
    const double inv_s = inv_hex_size[h];
    double e = 0;
    for (int k = 0; k < kHexNumFrames; ++k) {
      const Eigen::Matrix3d j = hex_frame_matrix(p, k) * inv_s;
      dmin = std::min(dmin, j.determinant());
      e += frame_barrier(j, eps, lambda);
    }
    return e;
  }

  // Sum of every hex's energy (in blocks of kEnergyBlock hexes, whatever the
  // thread count), and the smallest frame determinant; fills hex_dmin.
  double total_energy(double& dmin) {
    const int nh = in.mesh.nhexes();
    const int nblocks = (nh + kEnergyBlock - 1) / kEnergyBlock;
    hex_dmin.resize(nh);
    std::vector<double> block_e(nblocks, 0.0);
    pool->run(nblocks, 1, [&](int, int b, int e) {
      for (int k = b; k < e; ++k) {
        double sum = 0;
        for (int h = k * kEnergyBlock; h < std::min(nh, (k + 1) * kEnergyBlock); ++h) {
          hex_dmin[h] = std::numeric_limits<double>::infinity();
          sum += hex_energy(h, hex_dmin[h]);
        }
        block_e[k] = sum;
      }
    });
    double e = 0;
    for (double b : block_e) e += b;
    dmin = std::numeric_limits<double>::infinity();
    for (double d : hex_dmin) dmin = std::min(dmin, d);
    return e;
  }

  // Energy of the frames that depend on vertex v, with v at `pos`; with
  // kDerivatives also its gradient and Hessian in pos (grad, hess). The
  // energy has the same bits either way; the line search asks for it alone,
  // which skips chi's derivatives and the cofactors.
  template <bool kDerivatives>
  double vertex_energy(int v, const Eigen::Vector3d& pos, Eigen::Vector3d* grad = nullptr,
                       Eigen::Matrix3d* hess = nullptr) const {
    double e = 0;
    if constexpr (kDerivatives) {
      grad->setZero();
      hess->setZero();
    }
    for (int i = in.topo.vert_hex_start[v]; i < in.topo.vert_hex_start[v + 1]; ++i) {
      const int h = in.topo.vert_hexes[i], lv = in.topo.vert_hex_corner[i];
      auto p = corners(h);
      p[lv] = pos;
      const double inv_s = inv_hex_size[h];
      const CornerFrames& cf = corner_frames[lv];
      for (int f = 0; f < cf.count; ++f) {
        const Eigen::Matrix3d j = hex_frame_matrix(p, cf.frame[f]) * inv_s;
        const double t = j.squaredNorm();
        const double d = j.determinant();
        if constexpr (!kDerivatives) {
          const double c = chi_value(d, eps);
          e += t * (1.0 / portable_cbrt(c * c)) + lambda * ((d * d + 1.0) / c);
        } else {
          const BarrierTerms bt = barrier_terms(t, d, eps, lambda);
          e += bt.f;
          // J = J0 + u g^T with u = pos / s: det J is affine in u with slope
          // a = cof(J) g, tr(J^T J) has gradient b = 2 J g and Hessian 2|g|^2 I.
          const Eigen::Vector3d& g = cf.coeff[f];
          const Eigen::Vector3d a = cofactor(j) * g;
          const Eigen::Vector3d b = 2.0 * j * g;
          *grad += (bt.phi * b + bt.s1 * a) * inv_s;
          Eigen::Matrix3d hu = bt.s2 * (a * a.transpose()) + bt.phi1 * (a * b.transpose() + b * a.transpose());
          hu.diagonal().array() += 2.0 * cf.coeff_sq[f] * bt.phi;
          *hess += hu * (inv_s * inv_s);
        }
      }
    }
    return e;
  }

  // One damped Newton step for vertex v within its allowed directions.
  // Returns the change of the total energy (<= 0); `moved` says whether v
  // moved by more than kMoveTol of its edge length (its star is then
  // revisited). Writes x[v] only, so vertices sharing no hex may run
  // concurrently.
  double relax_vertex(int v, bool& moved) {
    moved = false;
    const VertClass cls = classes.vert_class[v];
    const int entity = classes.vert_entity.empty() ? -1 : classes.vert_entity[v];
    const Eigen::Vector3d x0 = x[v];
    const VertexMotion motion = vertex_motion(cls, entity, in.surface, x0);
    if (motion.dims == 0) return 0;
    Eigen::Vector3d g;
    Eigen::Matrix3d hm;
    const double e0 = vertex_energy<true>(v, x0, &g, &hm);
    if (!std::isfinite(e0) || !g.allFinite() || !hm.allFinite()) return 0;
    const int nd = motion.dims;
    const SmallMat basis = motion.basis.leftCols(nd);
    const SmallMat hr = basis.transpose() * hm * basis;
    const SmallVec gr = basis.transpose() * g;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
// GCC 12 cannot follow the solver's writes into Eigen's fixed-capacity
// storage (dynamic size nd, at most 3) and warns when they are read; the
// solver fills all nd entries, and eig.info() is checked before any use.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
    Eigen::SelfAdjointEigenSolver<SmallMat> eig(hr);
    if (eig.info() != Eigen::Success) return 0;
    SmallVec lam = eig.eigenvalues().cwiseAbs();
    const double lam_max = lam.maxCoeff();
    if (!(lam_max > 0)) return 0;
    for (int i = 0; i < nd; ++i) lam[i] = std::max(lam[i], 1e-6 * lam_max);
    const SmallMat& vecs = eig.eigenvectors();
    const SmallVec coef = vecs * (vecs.transpose() * gr).cwiseQuotient(lam);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
    Eigen::Vector3d step = -(basis * coef);
    const double cap = 0.5 * vert_size[v];
    double len = step.norm();
    if (!(len > 0)) return 0;
    if (len > cap) {
      step *= cap / len;
      len = cap;
    }
    const double slope = g.dot(step);
    if (!(slope < 0)) return 0;
    double alpha = 1.0;
    for (int it = 0; it < 24; ++it, alpha *= 0.5) {
      const Eigen::Vector3d raw = x0 + alpha * step;
      Eigen::Vector3d cand = raw;
      const bool clamped = free_bound && (*free_bound)[v].limit > 0;
      if (clamped) {
        // Released off the surface: keep within the limit of its entity.
        const OffSurfaceBound& b = (*free_bound)[v];
        const Eigen::Vector3d foot = b.foot(in.surface, raw);
        const double off = (raw - foot).norm();
        if (off > b.limit) cand = foot + (raw - foot) * (b.limit / off);
      } else if (cls != VertClass::Interior) {
        cand = vertex_project(cls, entity, in.surface, raw);
        // A projection that takes back much of the step means the patch or
        // curve ends there: parking the vertex on its rim would flatten the
        // hexes around it, so shorten the step instead.
        if ((cand - raw).norm() > 0.25 * alpha * len) continue;
      }
      const double e1 = vertex_energy<false>(v, cand);
      const bool ok = cls == VertClass::Interior && !clamped ? e1 <= e0 + 1e-4 * alpha * slope : e1 < e0;
      if (ok && std::isfinite(e1)) {
        x[v] = cand;
        moved = (cand - x0).norm() > kMoveTol * vert_size[v];
        return e1 - e0;
      }
    }
    return 0;
  }

  // Marks v and every vertex sharing a hex with it for the next sweep,
  // inside the region only: the barrier's shape term moves valid hexes
  // too, and unbounded, the wave of moved neighbours spread over the whole
  // mesh within 20-30 outer iterations (a 15k-vertex Gmsh part: 14.4k
  // vertices a sweep for its 2 inverted hexes). Shape away from the
  // inverted hexes is polish's job.
  void mark_star(int v) {
    for (int i = in.topo.vert_hex_start[v]; i < in.topo.vert_hex_start[v + 1]; ++i)
      for (int w : in.mesh.hexes[in.topo.vert_hexes[i]])
        if (in_region[w]) dirty[w] = 1;
  }

  // Marks the region that needs work: the hexes with an inverted frame
  // (Verdict SJ <= 0), grown by `rings` layers of hexes sharing a vertex.
  // The rest of the mesh is left as it is.
  void mark_region(int rings) {
    std::vector<int> inverted;
    for (int h = 0; h < in.mesh.nhexes(); ++h)
      if (hex_dmin[h] <= 0) inverted.push_back(h);
    in_region = vertex_rings(in.mesh, in.topo, inverted, rings);
    for (int v = 0; v < in.mesh.nverts(); ++v)
      if (in_region[v]) dirty[v] = 1;
  }

  // One sweep over the dirty movable vertices: greedily coloured in index
  // order so that no two vertices of a colour share a hex
  // (analysis/vertex_colouring.h), the colours in turn, the vertices of one
  // colour over the worker pool; after each colour, the stars of the
  // vertices that moved are marked for the next sweep (a vertex of a later
  // colour of this one is still visited once, here). Neither the colouring
  // nor the sums depend on the thread count. Returns the energy change and
  // the number of vertices visited.
  double sweep(int& nvisited) {
    std::vector<int> verts;
    for (int v : movable)
      if (dirty[v]) verts.push_back(v);
    nvisited = static_cast<int>(verts.size());
    colour_by_hexes(verts, in.topo, hex_colours, sweep_classes);
    sweep_de.assign(verts.size(), 0.0);
    sweep_moved.assign(verts.size(), 0);
    double de = 0;
    const std::vector<int>& sweep_verts = sweep_classes.verts;
    for (int c = 0; c < sweep_classes.count(); ++c) {
      const int b = sweep_classes.start[c], e = sweep_classes.start[c + 1];
      for (int i = b; i < e; ++i) dirty[sweep_verts[i]] = 0;
      run_colour(sweep_classes, c, *pool, [&](int, int lo, int hi) {
        for (int i = lo; i < hi; ++i) {
          bool moved = false;
          sweep_de[i] = relax_vertex(sweep_verts[i], moved);
          sweep_moved[i] = moved;
        }
      });
      for (int i = b; i < e; ++i) {
        de += sweep_de[i];
        if (sweep_moved[i]) mark_star(sweep_verts[i]);
      }
    }
    return de;
  }

  void setup() {
    const HexMesh& mesh = in.mesh;
    const int nv = mesh.nverts(), nh = mesh.nhexes();
    HF_ASSERT(static_cast<int>(x.size()) == nv);
    HF_ASSERT(static_cast<int>(classes.vert_class.size()) == nv);
    lambda = in.options.untangle_lambda;
    pool = std::make_unique<WorkerPool>(worker_threads(in.options.threads));
    vert_size = vertex_mean_edge_length(mesh, in.topo, x, *pool);
    const double mean_size = mean_positive_size(vert_size);
    hex_size.assign(nh, mean_size);
    for (int h = 0; h < nh; ++h) {
      double s = 0;
      for (int v : mesh.hexes[h]) s += vert_size[v];
      if (s > 0) hex_size[h] = s / 8.0;
    }
    inv_hex_size.resize(nh);
    for (int h = 0; h < nh; ++h) inv_hex_size[h] = 1.0 / hex_size[h];
    for (int v = 0; v < nv; ++v)
      if (!(vert_size[v] > 0)) vert_size[v] = mean_size;
    movable.clear();
    for (int v = 0; v < nv; ++v) {
      const VertClass c = classes.vert_class[v];
      const bool moves = c == VertClass::Interior || c == VertClass::Surface || c == VertClass::Feature;
      if (moves && !mesh.vert_is_locked(v) && in.topo.vert_nhexes(v) > 0) movable.push_back(v);
    }
    dirty.assign(nv, 0);
    hex_colours.assign(nh, 0);
  }
};

// `classes` with its Feature vertices (and, with `surfaces`, its Surface
// vertices) held still as Corner vertices.
BoundaryClasses held_still(const BoundaryClasses& classes, bool surfaces) {
  BoundaryClasses out = classes;
  for (auto& c : out.vert_class)
    if (c == VertClass::Feature || (surfaces && c == VertClass::Surface)) c = VertClass::Corner;
  return out;
}

// Number of inverted hexes (Verdict SJ <= 0) and the minimum SJ.
int count_inverted(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& x, double& min_sj) {
  int inverted = 0;
  min_sj = 1.0;
  for (int h = 0; h < mesh.nhexes(); ++h) {
    const double q = hex_scaled_jacobian(mesh, x, h);
    min_sj = std::min(min_sj, q);
    if (q <= 0) ++inverted;
  }
  return inverted;
}

// The hexes folded on a patch (analysis/folded_hexes.h, sorted): they
// depend on the input's classes only, so one stage computes them once, on
// the first pass that keeps the boundary on the surface.
struct FoldedHexes {
  const StageInput& in;
  bool done = false;
  std::vector<int> hexes;
  explicit FoldedHexes(const StageInput& input) : in(input) {}
  const std::vector<int>& get() {
    if (!done) hexes = folded_hexes(in.mesh, in.topo, in.classes);
    done = true;
    return hexes;
  }
};

// Whether a pass is stuck: every inverted hex (smallest frame determinant
// <= 0) has an inverted frame of vertices the pass cannot move, or is
// folded on a patch while the boundary stays on the surface (`folded`
// null: the pass releases some of it off the surface): then only a later
// pass that releases more can help.
struct StuckTest {
  const HexMesh& mesh;
  std::vector<std::uint8_t> still;
  const std::vector<int>* folded;
  StuckTest(const StageInput& in, const std::vector<int>& movable, const std::vector<int>* folded_hexes)
      : mesh(in.mesh), still(in.mesh.nverts(), 1), folded(folded_hexes) {
    for (int v : movable) still[v] = 0;
  }
  bool operator()(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& hex_dmin) const {
    for (int h = 0; h < mesh.nhexes(); ++h)
      if (hex_dmin[h] <= 0 && !has_still_inverted_frame(mesh, points, h, still) &&
          !(folded && std::binary_search(folded->begin(), folded->end(), h)))
        return false;
    return true;
  }
};

// One untangling pass from `points` with the given classes: outer
// iterations of (sweeps at fixed eps, eps update) until untangled, stuck or
// out of iterations. Progress iterations are numbered from iter_offset + 1.
struct PassOutcome {
  int iterations = 0;
  int inverted = 0;
  double min_sj = 0;
  bool cancelled = false;
  long long solves = 0;  // vertex Newton solves (sweep visits)
  std::string note;
};

// A pass's limits: its outer iterations (< 0: Options::untangle_max_iter),
// the off-surface bounds of released vertices (null: none), and its
// patience: outer iterations without progress before it gives up, and
// (hopeless > 0) fewer while it has not yet had fewer inverted hexes than
// it started with.
struct PassLimits {
  int max_iter = -1;
  const std::vector<OffSurfaceBound>* free_bound = nullptr;
  int patience = kPatience;
  int hopeless = 0;
};

// The pass's stall test: progress is fewer inverted hexes, or the worst
// frame determinant up by 1 %; after every kGrowEvery outer iterations
// without it the region grows by a ring.
struct PassStall {
  double dmin;
  int inverted;
  int since_best = 0;
  // Updates the test after an outer iteration; true when the pass gives up.
  bool give_up(int now_inverted, double now_dmin, int best_count, int start_count, const PassLimits& lim,
               int& rings) {
    if (now_inverted < inverted ||
        (now_inverted == inverted && now_dmin > dmin + 0.01 * std::abs(dmin) + 1e-12)) {
      inverted = now_inverted;
      dmin = now_dmin;
      since_best = 0;
      return false;
    }
    if (++since_best >= lim.patience ||
        (lim.hopeless > 0 && since_best >= lim.hopeless && best_count >= start_count))
      return true;
    if (since_best % kGrowEvery == 0) ++rings;  // stuck: give the region more room
    return false;
  }
};

// The sweeps of one outer iteration at fixed eps, their vertex solves
// added to `solves`. Later sweeps only revisit the neighbours of vertices
// that moved; they stop when one gains little next to the first.
void outer_sweeps(Untangler& u, int sweeps, long long& solves) {
  double de_first = 0;
  for (int s = 0; s < sweeps; ++s) {
    int nvisited = 0;
    const double de = u.sweep(nvisited);
    solves += nvisited;
    if (s == 0) de_first = de;
    if (nvisited == 0 || -de <= kSweepGain * -de_first) break;
  }
}

// The paper's eps schedule after an outer iteration (untangle_stage.h).
double next_eps(double energy, double e_prev, double dmin, double eps) {
  const double sigma = std::max(1.0 - energy / e_prev, 0.1);
  const double mu = (1.0 - sigma) * chi_of(dmin, eps).c;
  return dmin < mu ? std::max(kEpsFloor, 2.0 * std::sqrt(mu * (mu - dmin))) : kEpsFloor;
}

bool report_iteration(const StageInput& in, int iteration, int max_iter, const PassOutcome& out) {
  Progress pr;
  pr.stage = "untangle";
  pr.iteration = iteration;
  pr.max_iter = max_iter;
  pr.min_sj = out.min_sj;
  pr.inverted = out.inverted;
  return !in.progress || in.progress(pr);
}

PassOutcome untangle_pass(const StageInput& in, const BoundaryClasses& classes,
                          std::vector<Eigen::Vector3d>& points, int iter_offset, int report_max_iter,
                          FoldedHexes& folded, const PassLimits& lim = {}) {
  PassOutcome out;
  out.inverted = count_inverted(in.mesh, points, out.min_sj);
  Untangler u(in, classes, points);
  u.setup();
  u.free_bound = lim.free_bound;
  if (u.movable.empty()) {
    out.note = "nothing can move";
    return out;
  }
  // The best state seen (fewest inverted, then highest min SJ) is what the
  // pass returns if it stops before untangling everything.
  std::vector<Eigen::Vector3d> best_points = points;
  int best_count = out.inverted;
  double best_sj = out.min_sj;

  double dmin = 0;
  u.eps = 1.0;
  u.total_energy(dmin);
  // Start so that the worst frame weighs like one of determinant kChiStart.
  u.eps = dmin < kChiStart ? 2.0 * std::sqrt(kChiStart * (kChiStart - dmin)) : kEpsFloor;
  double energy = u.total_energy(dmin);
  int rings = std::max(0, in.options.untangle_rings);
  const StuckTest stuck(in, u.movable, lim.free_bound ? nullptr : &folded.get());
  u.mark_region(rings);

  const int max_iter = lim.max_iter >= 0 ? lim.max_iter : std::max(0, in.options.untangle_max_iter);
  const int sweeps = std::max(1, in.options.untangle_sweeps);
  const int start_count = out.inverted;
  PassStall stall{dmin, out.inverted};
  out.note = "iteration limit";
  for (int iter = 1; iter <= max_iter; ++iter) {
    const double e_prev = energy;
    outer_sweeps(u, sweeps, out.solves);
    energy = u.total_energy(dmin);
    u.eps = next_eps(energy, e_prev, dmin, u.eps);
    out.inverted = count_inverted(in.mesh, points, out.min_sj);
    out.iterations = iter;
    if (fewer_inverted_then_higher_min(out.inverted, out.min_sj, best_count, best_sj)) {
      best_points = points;
      best_count = out.inverted;
      best_sj = out.min_sj;
    }
    if (!report_iteration(in, iter_offset + iter, report_max_iter, out)) {
      out.cancelled = true;
      out.note = "cancelled";
      break;
    }
    if (out.inverted == 0) {
      out.note = "untangled";
      break;
    }
    if (out.inverted <= best_count && stuck(points, u.hex_dmin)) {
      out.note = "stuck (each inverted hex is folded on its patch or has an inverted frame of vertices held still)";
      break;
    }
    if (stall.give_up(out.inverted, dmin, best_count, start_count, lim, rings)) {
      out.note = "no progress";
      break;
    }
    energy = u.total_energy(dmin);
    u.mark_region(rings);
  }
  if (fewer_inverted_then_higher_min(best_count, best_sj, out.inverted, out.min_sj)) {
    points = best_points;
    out.inverted = best_count;
    out.min_sj = best_sj;
  }
  return out;
}

// Boundary rescue, when hexes stay inverted with the boundary on its
// classes: near the remaining inverted hexes only (2 rings), the boundary
// is released level by level (optimize/boundary_release.h), each level a
// further untangling pass from the best result so far, kept only when it
// has fewer inverted hexes (or as many with a higher minimum SJ). Returns
// a note saying what was released, "" when nothing was tried.
struct RescueOutcome {
  PassOutcome pass;
  int iterations = 0;
  long long solves = 0;
  std::string note;
};

// One rescue level's pass from `points` with the boundary `released`;
// `count` vertices were released for it. Keeps the result in res (and
// `points`) when it is better.
void rescue_pass(const StageInput& in, std::vector<Eigen::Vector3d>& points, ReleaseLevel level,
                 int count, const BoundaryClasses& released, const std::vector<OffSurfaceBound>& limit,
                 int iter_offset, int report_max_iter, FoldedHexes& folded, RescueOutcome& res) {
  const bool off_surface = level == ReleaseLevel::OffSurface || level == ReleaseLevel::OffPointOrCurve;
  std::vector<Eigen::Vector3d> trial = points;
  const int budget = std::max(20, std::min(100, in.options.untangle_max_iter));
  const PassLimits lim{budget, limit.empty() ? nullptr : &limit, off_surface ? budget : kPatience,
                       off_surface ? 0 : kHopeless};
  PassOutcome b =
      untangle_pass(in, released, trial, iter_offset + res.iterations, report_max_iter, folded, lim);
  res.iterations += b.iterations;
  res.solves += b.solves;
  const bool better =
      fewer_inverted_then_higher_min(b.inverted, b.min_sj, res.pass.inverted, res.pass.min_sj);
  res.note += std::string(res.note.empty() ? "" : "; ") + release_level_name(level) + " (" +
              std::to_string(count) + " vertices): " + std::to_string(b.inverted) + " inverted" +
              (better ? "" : ", not kept");
  if (better) {
    points = trial;
    const bool cancelled = res.pass.cancelled || b.cancelled;
    res.pass = b;
    res.pass.cancelled = cancelled;
  } else if (b.cancelled) {
    res.pass.cancelled = true;
  }
}

RescueOutcome boundary_rescue(const StageInput& in, std::vector<Eigen::Vector3d>& points,
                              PassOutcome current, int iter_offset, int report_max_iter,
                              FoldedHexes& folded) {
  RescueOutcome res;
  res.pass = current;
  // Per vertex, the patch of its boundary quads closest to it, measured
  // once (on an input boundary all of them touch it).
  const std::vector<int> patch = release_nearest_patch(in, points, nullptr);
  const double bound = release_off_surface_limit(in.options, in.diagonal);
  const bool slide = in.options.untangle_rescue_slide;
  // Without sliding, features hold still until the last level (as corners).
  BoundaryClasses released = slide ? in.classes : held_still(in.classes, false);
  std::vector<OffSurfaceBound> limit;
  for (ReleaseLevel level : release_levels(slide)) {
    if (res.pass.inverted == 0 || res.pass.cancelled) break;
    const bool off_surface = level == ReleaseLevel::OffSurface || level == ReleaseLevel::OffPointOrCurve;
    if (off_surface && bound == 0) break;
    const std::vector<std::uint8_t> region = release_region_inverted(in, points, 2);
    const int count = release_boundary(in.mesh, level, slide, region, patch, points, bound,
                                       released.vert_class, released.vert_entity, limit);
    if (count == 0) continue;
    rescue_pass(in, points, level, count, released, limit, iter_offset, report_max_iter, folded, res);
  }
  return res;
}

// The untangler's first two passes: with the boundary pinned, then, if
// that leaves inversions, with Surface (and, when the rescue may slide,
// Feature) vertices sliding, from the first pass's result. Sets
// result.iterations, cancelled and note; returns the better outcome, with
// `points` at it.
PassOutcome pinned_then_sliding(const StageInput& in, std::vector<Eigen::Vector3d>& points,
                                int max_iter, FoldedHexes& folded, StageResult& result) {
  // First with the boundary pinned: sliding vertices can park on the rim
  // of their patch (where the projection stops them) and flatten a hex for
  // good, and a pinned boundary has no rim; polish slides the boundary
  // safely afterwards. Only if that leaves inversions (e.g. a hex with all
  // its vertices on the boundary) does a second pass let the boundary
  // slide, from the first pass's result.
  bool slides = false;
  for (VertClass c : in.classes.vert_class) slides |= c == VertClass::Surface || c == VertClass::Feature;
  PassOutcome a =
      untangle_pass(in, slides ? held_still(in.classes, true) : in.classes, points, 0, max_iter, folded,
                    PassLimits{-1, nullptr, slides ? kPinnedPatience : kPatience, 0});
  result.iterations = a.iterations;
  result.cancelled = a.cancelled;
  result.note = a.note + (slides ? " (boundary pinned)" : "");
  if (a.inverted == 0 || a.cancelled || !slides) return a;
  // Without rescue sliding, features stay put here too: the rescue's last
  // level moves them, within the bound of where they are.
  std::vector<Eigen::Vector3d> retry = points;
  const BoundaryClasses sliding =
      in.options.untangle_rescue_slide ? in.classes : held_still(in.classes, false);
  PassOutcome b = untangle_pass(in, sliding, retry, a.iterations, a.iterations + max_iter, folded);
  result.iterations += b.iterations;
  result.cancelled = b.cancelled;
  result.note += ", " + std::to_string(a.inverted) + " inverted remained; boundary sliding: " + b.note;
  const long long solves = a.solves + b.solves;
  if (fewer_inverted_then_higher_min(b.inverted, b.min_sj, a.inverted, a.min_sj)) {
    points = retry;
    a = b;
  }
  a.solves = solves;
  return a;
}

class UntangleStage : public Stage {
 public:
  std::string name() const override { return "untangle"; }

  StageResult run(const StageInput& in, std::vector<Eigen::Vector3d>& points) override {
    StageResult result;
    if (in.mesh.nhexes() == 0) {
      result.note = "empty mesh";
      return result;
    }
    double min_sj = 0;
    const int inverted0 = count_inverted(in.mesh, points, min_sj);
    if (inverted0 == 0) {
      result.note = "not needed: no inverted hex";
      return result;
    }
    const int max_iter = std::max(0, in.options.untangle_max_iter);
    const bool rescue = in.options.boundary.mode == BoundaryMode::Features && in.options.untangle_rescue;
    FoldedHexes folded(in);
    PassOutcome a;
    long long solves = 0;
    if (rescue && in.options.untangle_rescue_only) {
      a.inverted = inverted0;
      a.min_sj = min_sj;
      result.note = "pinned and sliding passes skipped (--untangle-rescue-only)";
    } else {
      a = pinned_then_sliding(in, points, max_iter, folded, result);
      solves = a.solves;
    }
    if (a.inverted > 0 && !a.cancelled && rescue) {
      RescueOutcome r = boundary_rescue(in, points, a, result.iterations,
                                        result.iterations + 3 * max_iter, folded);
      result.iterations += r.iterations;
      solves += r.solves;
      result.cancelled = result.cancelled || r.pass.cancelled;
      if (!r.note.empty()) result.note += "; rescue: " + r.note;
      a = r.pass;
    }
    if (a.inverted > 0) result.note += ": " + std::to_string(a.inverted) + " inverted remain";
    result.note += "; " + std::to_string(solves) + " vertex solves";
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> make_untangle_stage() { return std::make_unique<UntangleStage>(); }

}  // namespace hexframe
