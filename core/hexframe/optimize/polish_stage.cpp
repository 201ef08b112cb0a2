#include "hexframe/optimize/polish_stage.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>
#include <string>
#include <tuple>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/vertex_colouring.h"
#include "hexframe/mesh/numbering.h"
#include "hexframe/optimize/boundary_release.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/portable_exp.h"
#include "hexframe/util/sj_columns.h"
#include "hexframe/util/parallel_sort.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

namespace {

// Halvings of the trial step, and accepted steps per vertex visit (each
// starting from twice the last accepted one, at most polish_step times the
// vertex's edge length).
constexpr int kHalvings = 12;
constexpr int kStepsPerVisit = 3;
// After an accepted step, the next steps of the same visit try only this
// many halvings (a step that fails there rarely succeeds further down, and
// the failing last step of every visit was most of the trial cost).
constexpr int kHalvingsAfterMove = 2;
// A stuck vertex revisited because a neighbour moved tries this many: its
// full search already failed, and the room a neighbour made is usually
// found within a few halvings (bench/results/experiments.md).
constexpr int kHalvingsWhenStuck = 3;
// Halvings of the mean phase's trial steps (a move that needs a tinier step
// gains little mean).
constexpr int kMeanHalvings = 4;
// Accepted steps per mean-phase visit after the first sweep (which takes
// kStepsPerVisit): one. The sweeps run to convergence, and a visit's later
// steps move the vertex on towards an optimum its neighbours are about to
// shift: one step per visit reached higher means in fewer trials; the
// first sweep keeps three, for a phase that gets only one sweep
// (bench/results/experiments.md).
constexpr int kMeanStepsPerVisit = 1;
// Mean phase, after its first sweep: a vertex is visited again only when a
// visit in the sweep before, of itself or of a vertex sharing a hex, raised
// its hexes' summed soft minimum by more than this. A neighbourhood that
// gained less has little left to give, and on large well-shaped meshes the
// sweeps shrink to where the mesh still changes.
constexpr double kMeanWake = 5e-4;
// Rounds of polish_max_iter the min phase leaves to the mean phase at least
// (one sweep: the min phase's bound stays what it was with one sweep).
constexpr int kMeanReserve = 1;
// A mean-phase move must raise the summed soft minimum by at least this.
// The phase runs until moves gain next to nothing, so many of its trials
// end near this threshold, where another scale's round-off (1e-15) could
// decide them: well above kMinGain, such ties are a thousand times rarer,
// and moves that gain less do not show in the mean.
constexpr double kMeanMinGain = 1e-6;
// A round is stale when it raises the minimum by less than polish_tol and
// lowers the bad hexes' deficit by less than this fraction.
constexpr double kDeficitRel = 0.05;
// A move must gain at least this much (in SJ units) to be accepted. Far
// above round-off (1e-16): the same mesh at another scale (coordinates
// rounded differently) must take the same decisions, and a threshold at
// round-off level let ties be broken by rounding noise.
constexpr double kMinGain = 1e-9;
// Sort keys (the lowest incident SJ of a vertex) and the bad-level test are
// rounded to this quantum, so values that differ only by round-off (e.g.
// two perfect hexes, SJ 1 - 1e-16 and 1) compare equal at every scale.
constexpr double kKeyQuantum = 1e-9;
// "The lowest incident SJ does not decrease" allows this much round-off: a
// Feature vertex sliding along a straight edge can leave a frame unchanged
// in exact arithmetic, and whether its computed SJ came out 1e-16 lower or
// not decided the move (and, through it, the result at another scale).
constexpr double kTieTol = 1e-13;
// Rounds in a row gaining less than polish_tol before the stage stops.
constexpr int kPatience = 3;
// Release rounds (see PolishStage::run) and which hexes count as the worst:
// SJ within this margin of the global minimum. The worst hexes change as
// they rise and each release reaches the new ones, so the limit is set well
// above the sequences seen (which end by themselves, nothing left to
// release), and a short limit stops a long one half way.
constexpr int kReleaseRounds = 32;
constexpr double kReleaseMargin = 0.05;
constexpr double kSharpBeta = 100.0;
// The bad level follows the minimum this far above it. Every round revisits
// the vertices of every hex in the band, so its cost follows the number of
// hexes there, which is large on Gmsh subdivision meshes (SJ crowds at
// 0.4-0.5): a narrow band keeps polish cheap there at a small cost in
// minimum (bench/results/experiments.md).
constexpr double kBand = 0.02;

// Items (vertices or hexes) per range of polish's plain loops on the pool:
// the round's sort keys, the per-hex SJ at set-up, the minimum scan.
constexpr int kKeyChunk = 4096;

// std::round, inline: libm's is a call, and polish rounds three coordinates
// per trial (snap) and every hex's SJ in its per-round scans. For |y| < 2^52
// the truncation is exact, and so is y - t: the same value as std::round,
// ties and zeros included (checked bit for bit on many millions of values).
double round_half_away(double y) {
  if (!(std::abs(y) < 4503599627370496.0)) return std::round(y);
  double t = static_cast<double>(static_cast<long long>(y));
  if (std::abs(y - t) >= 0.5) t += y > 0 ? 1.0 : -1.0;
  return std::copysign(t, y);  // round's zero keeps y's sign
}

double quantize(double q) { return round_half_away(q / kKeyQuantum); }

// The nine frames in the order of analysis/quality.cpp's
// hex_scaled_jacobian: 0 the centre frame, 1 + lv the corner frame of lv.
// kVarFrames[lv]: the five frames that depend on corner lv.
// uses[lv]: the same five as a bit set (bit f).
struct VarFrames {
  std::array<std::array<int, 5>, 8> f{};
  std::array<unsigned, 8> uses{};
  VarFrames() {
    for (int lv = 0; lv < 8; ++lv) {
      int n = 0;
      f[lv][n++] = 0;
      for (int k = 0; k < 8; ++k) {
        const auto& c = kHexCornerFrame[k];
        if (k == lv || c[0] == lv || c[1] == lv || c[2] == lv) f[lv][n++] = 1 + k;
      }
      HF_ASSERT(n == 5);
      for (int j : f[lv]) uses[lv] |= 1u << j;
    }
  }
};
const VarFrames kVarFrames;

// Frame f's scaled determinant q and its gradient g in corner lv (which f
// uses); false (q, g unset) for a zero-length column. Columns c0, c1, c2:
// dq/dc0 = (c1 x c2) / L - q c0 / |c0|^2 (L = |c0||c1||c2|), and cyclically.
// A corner frame's columns are p[a] - p[k], ...; the centre frame's are
// sums of +-p[lv] with the signs of the reference corners.
inline bool frame_grad(const std::array<Eigen::Vector3d, 8>& p, int f, int lv, double& q, Eigen::Vector3d& g) {
  static constexpr int kRef[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                     {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  Eigen::Vector3d c0, c1, c2;
  hex_frame_columns(p, f, c0, c1, c2);
  const int k = f - 1;  // the corner frame's corner; -1 for the centre frame
  double la = c0.squaredNorm(), lb = c1.squaredNorm(), lc = c2.squaredNorm();
  // Out of range (util/sj_columns.h): columns scaled by powers of two, their
  // derivatives scaled back below; degenerate only for a zero column, as in
  // hex_frame_sj.
  int e[3] = {0, 0, 0};
  if (!sj_norms_in_range(la, lb, lc)) {
    Eigen::Vector3d* col[3] = {&c0, &c1, &c2};
    for (int j = 0; j < 3; ++j) {
      const SjColumn r = sj_normalize_column(*col[j], e[j]);
      if (r == SjColumn::Zero) return false;
      if (r == SjColumn::NonFinite) col[j]->setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    la = c0.squaredNorm();
    lb = c1.squaredNorm();
    lc = c2.squaredNorm();
  }
  const double inv = 1.0 / std::sqrt(la * lb * lc);
  const Eigen::Vector3d x12 = c1.cross(c2);
  q = c0.dot(x12) * inv;
  // Only the columns v is in: a corner frame of another corner has v in one
  // column (the other two derivatives are not needed).
  auto back = [](Eigen::Vector3d d, int ej) {
    if (ej != 0)
      for (int i = 0; i < 3; ++i) d[i] = std::scalbn(d[i], -ej);
    return d;
  };
  auto d0 = [&] { return back(x12 * inv - (q / la) * c0, e[0]); };
  auto d1 = [&] { return back(c2.cross(c0) * inv - (q / lb) * c1, e[1]); };
  auto d2 = [&] { return back(c0.cross(c1) * inv - (q / lc) * c2, e[2]); };
  if (k < 0) {
    g = kRef[lv][0] * d0() + kRef[lv][1] * d1() + kRef[lv][2] * d2();
  } else {
    const auto& c = kHexCornerFrame[k];
    g = lv == k ? Eigen::Vector3d(-(d0() + d1() + d2())) : lv == c[0] ? d0() : lv == c[1] ? d1() : d2();
  }
  return true;
}

// The nine frame values of one hex and which are degenerate (bit f).
struct HexFrames {
  std::array<double, 9> q;
  unsigned deg = 0;
  // Verdict's SJ, folded in quality.cpp's order (same value bit for bit).
  double sj() const {
    double s = q[0];
    for (int f = 1; f < 9; ++f) s = std::min(s, q[f]);
    if (deg || !std::isfinite(s)) return -1.0;
    return std::max(-1.0, std::min(1.0, s));
  }
};

// The edge-ratio guard of one incident hex during a visit of its corner lv.
// The nine edges that do not use lv stay as they are; only the three that
// do are measured per trial. Squared lengths are in units of the vertex's
// edge length (so they neither overflow nor underflow at any scale).
struct EdgeBound {
  double fixed_lo = 0, fixed_hi = 0;  // squared lengths, edges without lv
  double floor = 0;                   // quantized ratio a trial may not go below
};

// Squared length of each edge of p, in units of `size`, split by whether the
// edge uses corner lv.
inline EdgeBound edge_bound(const std::array<Eigen::Vector3d, 8>& p, int lv, double size,
                            double ratio_floor) {
  EdgeBound e;
  e.fixed_lo = std::numeric_limits<double>::infinity();
  double lo = e.fixed_lo, hi = 0;
  for (const auto& ed : kHexEdges) {
    const double l = ((p[ed[1]] - p[ed[0]]) / size).squaredNorm();
    lo = std::min(lo, l);
    hi = std::max(hi, l);
    if (ed[0] == lv || ed[1] == lv) continue;
    e.fixed_lo = std::min(e.fixed_lo, l);
    e.fixed_hi = std::max(e.fixed_hi, l);
  }
  const double now = hi > 0 ? std::sqrt(lo / hi) : 0.0;
  e.floor = quantize(std::min(now, ratio_floor));
  return e;
}

// The hex's edge ratio with corner lv at p[lv] (p already moved), and, when
// g is given, its gradient in p[lv]: r = sqrt(lo / hi) of the squared
// lengths (units of `size`), where only the extremes among lv's three edges
// move. -1 when no edge has length.
inline double edge_ratio_at(const std::array<Eigen::Vector3d, 8>& p, int lv, double size,
                            const EdgeBound& e, Eigen::Vector3d* g = nullptr) {
  double lo = e.fixed_lo, hi = e.fixed_hi;
  int klo = -1, khi = -1;
  for (int k : kHexCornerFrame[lv]) {  // lv's three neighbours
    const double l = ((p[k] - p[lv]) / size).squaredNorm();
    if (l < lo) lo = l, klo = k;
    if (l > hi) hi = l, khi = k;
  }
  if (g) g->setZero();
  if (!(hi > 0)) return -1.0;
  if (!(lo > 0)) return 0.0;
  const double r = std::sqrt(lo / hi);
  if (g) {
    // dr = r / 2 (dlo / lo - dhi / hi), d|x - p_k|^2 / size^2 = 2 (x - p_k) / size^2.
    const double u = r / (size * size);
    if (klo >= 0) *g += (u / lo) * (p[lv] - p[klo]);
    if (khi >= 0) *g -= (u / hi) * (p[lv] - p[khi]);
  }
  return r;
}

// Whether an edge ratio from edge_ratio_at keeps the bound's floor.
inline bool edge_ratio_ok(double r, const EdgeBound& e) { return r >= 0 && quantize(r) >= e.floor; }

// The edge-ratio term of the soft minimum for a ratio from edge_ratio_at (a
// hex without edge length weighs as a perfect one: the SJ frames see it).
inline double ratio_term(double r) { return r < 0 ? 1.0 : r; }

struct Polisher {
  // Inputs.
  const StageInput& in;
  std::vector<Eigen::Vector3d>& x;
  // Parameters.
  double beta = 40.0;
  double step = 0.25;
  std::unique_ptr<WorkerPool> pool;
  // Working state: SJ per hex and per vertex its length scale (the (hex, lv)
  // incidences are in.topo.vert_hexes / vert_hex_corner).
  std::vector<double> sj;
  std::vector<double> vert_size;
  // Per vertex the first trial length of its next visit: twice its last
  // accepted step (at most polish_step x vert_size).
  std::vector<double> vstep;
  // Per vertex the class and entity polish moves it by: in.classes', until
  // release() lets boundary vertices of the worst hexes go
  // (optimize/boundary_release.h).
  std::vector<VertClass> vclass;
  std::vector<int> ventity;
  // Released off the surface: when off[v].limit > 0, v moves in 3D within
  // that distance of its patch (empty until a vertex is released so).
  std::vector<OffSurfaceBound> off;
  // Trial positions are rounded to a lattice of spacing `quantum` (a tiny
  // fraction of the input diagonal) anchored at the input's lowest corner.
  // Polish is a greedy accept/reject search: without the lattice, round-off
  // (the same mesh at another scale is rounded differently) grows through
  // the normalized gradient directions until some accept test flips, and
  // results then differ by a visible fraction of an edge across scales.
  // On the lattice the visited positions are the same at every scale.
  Eigen::Vector3d lattice_origin = Eigen::Vector3d::Zero();
  double quantum = 0;
  // The global minimum SJ when the stage started: the tie tolerance may not
  // take any hex below it (so the stage never returns a lower minimum).
  double floor_sj = -1.0;
  // Options::min_edge_ratio: no move takes an incident hex's edge ratio
  // below min(its ratio before the move, this). The SJ cannot see an edge
  // shrinking towards zero, and without this bound polish raised the SJ by
  // collapsing edges (issue 23: ratios of 1e-8 at SJ 0.2).
  double ratio_floor = 0.1;
  // Hexes with SJ below this level (rounded: quantize) are "bad": the larger
  // of polish_sj_threshold and the global minimum + kBand. It only rises.
  double bad_level = 0.3;
  double bad_key = 0;
  int nbad0 = 1;
  // The work queue: vertices to visit in the next round (flag + list).
  std::vector<std::uint8_t> queued;
  std::vector<int> next;
  // Per vertex: its last visit found no move (cleared when it moves).
  std::vector<std::uint8_t> stuck;
  // Mean phase (after the min phase): moves raise the sum over the incident
  // hexes of a soft minimum of their nine frames (mean_soft) and take no
  // hex's SJ below min(its SJ, mean_floor).
  bool mean_mode = false;
  double mean_floor = 0;
  double mean_min = 0;  // the global minimum SJ when the mean phase started
  int mean_steps = kStepsPerVisit;  // accepted steps per visit in this sweep
  long long mean_visits = 0;
  // Colouring scratch: per hex, the colours of this round's vertices in it.
  std::vector<std::uint64_t> hex_colours;

  // Per-thread scratch of a vertex visit.
  struct Term {
    double q;
    Eigen::Vector3d g;
  };
  struct Scratch {
    std::vector<Term> terms;
    std::vector<std::array<Eigen::Vector3d, 8>> pts;  // incident hexes' corners
    std::vector<HexFrames> frames;                   // their frames
    std::vector<EdgeBound> edges;                    // their edge-ratio bounds
    std::vector<double> nsj, old_sj, qs;
    // Mean phase: per incident hex its trial soft minimum, its reference
    // (SJ at the visit's start) and its four constant frames' weights.
    std::vector<double> soft, ref, zconst;
    std::vector<int> order;  // incident hexes by their SJ, lowest first
    std::vector<int> requeue;        // hexes whose vertices go into the next round
    std::vector<int> requeue_verts;  // single vertices for the next round
    int nmoved = 0;
  };

  Polisher(const StageInput& input, std::vector<Eigen::Vector3d>& points)
      : in(input), x(points) {}

  bool is_bad(double q) const { return quantize(q) < bad_key; }

  // Weight of the edge ratio in the soft minimum: a hex at the bound counts
  // as a hex at the bad level.
  double ratio_weight() const { return bad_level / ratio_floor; }

  Eigen::Vector3d snap(const Eigen::Vector3d& p) const {
    if (!(quantum > 0)) return p;
    const Eigen::Vector3d u = (p - lattice_origin) / quantum;
    return lattice_origin + Eigen::Vector3d(round_half_away(u.x()), round_half_away(u.y()), round_half_away(u.z())) * quantum;
  }

  std::array<Eigen::Vector3d, 8> corners(int h) const {
    std::array<Eigen::Vector3d, 8> p;
    for (int lv = 0; lv < 8; ++lv) p[lv] = x[in.mesh.hexes[h][lv]];
    return p;
  }

  // Soft minimum S of the scaled determinants of the frames depending on v,
  // at its current position, and its gradient; s.pts holds the corners of
  // v's hexes. Without `weights` only s.terms (each frame's value and
  // gradient) is filled, and S and grad are not computed.
  double soft_min_grad(int v, Eigen::Vector3d& grad, Scratch& s, bool weights = true) const {
    s.terms.clear();
    double qmin = 1e300;
    const int b = in.topo.vert_hex_start[v];
    for (int i = b; i < in.topo.vert_hex_start[v + 1]; ++i) {
      const int lv = in.topo.vert_hex_corner[i];
      const auto& p = s.pts[i - b];
      for (int f : kVarFrames.f[lv]) {
        Term t;
        if (!frame_grad(p, f, lv, t.q, t.g)) {  // degenerate, as in hex_scaled_jacobian
          t.q = -1.0;
          t.g.setZero();
        }
#ifdef HEXFRAME_POLISH_CHECK_GRADIENT
        {
          const int kk = f == 0 ? 8 : f - 1;
          double q2;
          Eigen::Matrix3d dq;
          if (frame_scaled_det_gradient(hex_frame_matrix(p, kk), q2, dq)) {
            const Eigen::Vector3d g2 = dq * hex_frame_coeff(kk, lv);
            HF_ASSERT(std::abs(q2 - t.q) < 1e-12 && (g2 - t.g).norm() < 1e-9 * (1 + g2.norm()));
          }
        }
#endif
        qmin = std::min(qmin, t.q);
        s.terms.push_back(t);
      }
    }
    // After every frame term (mean_grad reads five per hex from the start),
    // one edge-ratio term per hex: ratio_weight x its edge ratio, so that
    // the ascent direction turns away from edges near the bound instead of
    // running into it (a trial that breaks the bound is refused anyway).
    if (ratio_floor > 0 && weights)
      for (int i = b; i < in.topo.vert_hex_start[v + 1]; ++i) {
        Term t;
        t.q = ratio_weight() * ratio_term(edge_ratio_at(s.pts[i - b], in.topo.vert_hex_corner[i],
                                                        vert_size[v], s.edges[i - b], &t.g));
        t.g *= ratio_weight();
        qmin = std::min(qmin, t.q);
        s.terms.push_back(t);
      }
    grad.setZero();
    if (s.terms.empty() || !weights) return 1.0;
    double wsum = 0;
    for (const Term& t : s.terms) {
      const double w = portable_exp(-beta * (t.q - qmin));
      wsum += w;
      grad += w * t.g;
    }
    grad /= wsum;
    return qmin - portable_log(wsum) / beta;
  }

  // Mean phase: the gradient of the sum over v's hexes of a soft minimum
  // (sharpness beta) of each hex's nine frames, from the terms
  // soft_min_grad left in s.terms (five per hex, in incidence order) and the
  // four constant frames' weights in s.zconst (mean_soft); `sum` gets the
  // sum itself.
  Eigen::Vector3d mean_grad(int v, const Scratch& s, double& sum) const {
    const int b = in.topo.vert_hex_start[v];
    const int ninc = in.topo.vert_hex_start[v + 1] - b;
    Eigen::Vector3d grad = Eigen::Vector3d::Zero();
    sum = 0;
    for (int i = 0; i < ninc; ++i) {
      const Term* t = s.terms.data() + 5 * i;
      double z = s.zconst[i];
      Eigen::Vector3d gh = Eigen::Vector3d::Zero();
      for (int j = 0; j < 5; ++j) {
        const double w = portable_exp(-beta * (t[j].q - s.ref[i]));
        z += w;
        gh += w * t[j].g;
      }
      grad += gh / z;
      sum += s.ref[i] - portable_log(z) / beta;
    }
    return grad;
  }

  // Mean phase: the soft minimum (sharpness beta) of the nine frames of v's
  // i-th hex, the five that use v in q5 (kVarFrames order), the four others
  // weighed once per visit in s.zconst. Smooth where the SJ (their hard
  // minimum) has a kink at every tie between two frames: ascent on the sum
  // of hard minima zigzags across those kinks and gained a third as much
  // per sweep (bench/results/experiments.md). The weights are taken
  // relative to s.ref[i], the hex's SJ at the start of the visit, so that
  // the four constant frames' exponentials are computed once; a frame more
  // than 700 / beta below it would overflow and the trial is refused (in
  // this phase no hex drops by more than 1).
  double mean_soft(int i, const double* q5, const Scratch& s) const {
    double z = s.zconst[i];
    for (int j = 0; j < 5; ++j) z += portable_exp(-beta * (q5[j] - s.ref[i]));
    if (!(z <= std::numeric_limits<double>::max())) return -std::numeric_limits<double>::infinity();
    return s.ref[i] - portable_log(z) / beta;
  }

  // The soft minimum of the values qs.
  double soft_min_of(const std::vector<double>& qs) const {
    if (qs.empty()) return 1.0;
    double qmin = 1e300;
    for (double q : qs) qmin = std::min(qmin, q);
    double wsum = 0;
    for (double q : qs) wsum += portable_exp(-beta * (q - qmin));
    return qmin - portable_log(wsum) / beta;
  }

  // s.order: the positions 0..ninc-1 of v's hexes by their SJ, lowest first
  // (ties by position). Insertion sort: a vertex has a handful of hexes.
  void sort_by_sj(int b, int ninc, Scratch& s) const {
    for (int i = 0; i < ninc; ++i) {
      const double q = sj[in.topo.vert_hexes[b + i]];
      int j = i;
      for (; j > 0 && sj[in.topo.vert_hexes[b + s.order[j - 1]]] > q; --j) s.order[j] = s.order[j - 1];
      s.order[j] = i;
    }
  }

  // The visit's copies of v's incident hexes: corners, edge bounds, SJ, and
  // the frames that do not use v (they stay as they are during the visit;
  // in the mean phase also their soft-minimum weights).
  void load_visit(int v, int b, int ninc, Scratch& s) const {
    s.pts.resize(ninc);
    s.frames.resize(ninc);
    s.edges.resize(ninc);
    s.nsj.resize(ninc);
    s.soft.resize(ninc);
    s.ref.resize(ninc);
    s.zconst.resize(ninc);
    s.old_sj.resize(ninc);
    s.order.resize(ninc);
    s.qs.resize((ratio_floor > 0 ? 6 : 5) * static_cast<size_t>(ninc));
    for (int i = 0; i < ninc; ++i) {
      const int h = in.topo.vert_hexes[b + i];
      s.pts[i] = corners(h);
      s.old_sj[i] = sj[h];
      s.edges[i] = edge_bound(s.pts[i], in.topo.vert_hex_corner[b + i], vert_size[v], ratio_floor);
      HexFrames& fr = s.frames[i];
      fr.deg = 0;
      const unsigned uses = kVarFrames.uses[in.topo.vert_hex_corner[b + i]];
      for (int f = 0; f < 9; ++f) {
        if (uses >> f & 1u) continue;
        bool d = false;
        fr.q[f] = hex_frame_sj(s.pts[i], f, d);
        if (d) fr.deg |= 1u << f;
      }
      if (mean_mode) {
        s.ref[i] = sj[h];
        s.zconst[i] = 0;
        for (int f = 0; f < 9; ++f)
          if (!(uses >> f & 1u))
            s.zconst[i] += portable_exp(-beta * ((fr.deg >> f & 1u ? -1.0 : fr.q[f]) - s.ref[i]));
      }
    }
  }

  // The trial position of v for the raw point `raw`: snapped, back on its
  // patch or curve, within its release limit. False when there is nothing
  // to try (not finite, no move) or the trial would break the deviation
  // bound the pipeline holds the stage to: the reference a vertex is
  // projected onto may sit off the patches it is measured on (the Gmsh
  // path's curves and patches come from different fits).
  bool place_trial(int v, const Eigen::Vector3d& x0, const Eigen::Vector3d& raw, bool clamped,
                   Eigen::Vector3d& cand) const {
    const VertClass cls = vclass[v];
    cand = snap(raw);
    if (cls != VertClass::Interior) cand = vertex_project(cls, ventity[v], in.surface, cand);
    if (clamped) {
      const OffSurfaceBound& b = off[v];
      const Eigen::Vector3d foot = b.foot(in.surface, cand);
      const double dist = (cand - foot).norm();
      if (dist > b.limit) cand = foot + (cand - foot) * (b.limit / dist);
    }
    if (!cand.allFinite() || cand == x0) return false;
    return !(in.deviation && in.deviation_bound >= 0 && in.topo.vert_is_boundary[v] &&
             in.deviation->at(v, cand) > in.deviation_bound);
  }

  // After v's visit: the moved count and the vertices to visit next (the
  // mean phase's active set; in the min phase the still-bad hexes and the
  // stuck neighbours of a move, or one visit for the neighbours of a vertex
  // that could not move).
  void after_visit(int v, int b, int ninc, bool moved_any, double visit_gain, Scratch& s) {
    if (mean_mode) {
      if (moved_any) ++s.nmoved;
      // The active set of the next sweep (kMeanWake).
      if (visit_gain > kMeanWake)
        for (int i = 0; i < ninc; ++i) s.requeue.push_back(in.topo.vert_hexes[b + i]);
    } else if (moved_any) {
      // Revisit the vertices of v's hexes that are still bad, and the stuck
      // vertices of the others (v's move may have made room for them).
      ++s.nmoved;
      stuck[v] = 0;
      for (int i = 0; i < ninc; ++i) {
        const int h = in.topo.vert_hexes[b + i];
        if (is_bad(sj[h])) {
          s.requeue.push_back(h);
        } else {
          for (int w : in.mesh.hexes[h])
            if (stuck[w]) s.requeue_verts.push_back(w);
        }
      }
    } else if (!stuck[v]) {
      // Stuck in a bad hex: its neighbours get one visit to make room.
      stuck[v] = 1;
      bool bad = false;
      for (int i = 0; i < ninc; ++i) bad = bad || is_bad(sj[in.topo.vert_hexes[b + i]]);
      if (bad)
        for (int i = 0; i < ninc; ++i) s.requeue.push_back(in.topo.vert_hexes[b + i]);
    }
  }

  // Tries to move vertex v; returns whether it moved. Touches x[v] and the
  // sj of v's hexes only (so vertices sharing no hex may run concurrently);
  // appends to s.requeue the hexes whose vertices must be revisited.
  bool improve_vertex(int v, Scratch& s) {
    const VertClass cls = vclass[v];
    const int entity = ventity[v];
    const int b = in.topo.vert_hex_start[v];
    const int ninc = in.topo.vert_hex_start[v + 1] - b;
    load_visit(v, b, ninc, s);
    const bool clamped = !off.empty() && off[v].limit > 0;
    bool moved_any = false;
    double visit_gain = 0;  // mean phase: rise of the summed soft minimum
    const double max_length = step * vert_size[v];
    double length = std::min(max_length, vstep[v]);
    for (int st = 0; st < (mean_mode ? mean_steps : kStepsPerVisit); ++st) {
      const Eigen::Vector3d x0 = x[v];
      const VertexMotion motion = vertex_motion(cls, entity, in.surface, x0);
      if (motion.dims == 0) break;
      double m0 = 1e300;
      for (int i = 0; i < ninc; ++i) m0 = std::min(m0, sj[in.topo.vert_hexes[b + i]]);
      sort_by_sj(b, ninc, s);
      Eigen::Vector3d g;
      // The mean phase takes only the terms (mean_grad weighs them per hex).
      const double s0 = soft_min_grad(v, g, s, !mean_mode);
      double sum0 = 0;
      if (mean_mode) g = mean_grad(v, s, sum0);
      const auto basis = motion.basis.leftCols(motion.dims);
      Eigen::Vector3d d = basis * (basis.transpose() * g);
      const double dn = d.norm();
      if (!(dn > 1e-14 / vert_size[v]) || !d.allFinite()) break;
      d /= dn;
      bool moved = false;
      double len = length;
      const int halvings = mean_mode ? kMeanHalvings
                           : moved_any ? kHalvingsAfterMove
                           : stuck[v] ? kHalvingsWhenStuck
                                      : kHalvings;
      for (int t = 0; t <= halvings; ++t, len *= 0.5) {
        Eigen::Vector3d cand;
        if (!place_trial(v, x0, x0 + len * d, clamped, cand)) continue;
        double m1 = 1e300;
        bool ok = true;
        // Worst hexes first: a rejected trial usually fails on one of them,
        // and the loop stops there. The frame values go to fixed slots, so
        // the soft minimum sums them in incidence order whatever the order.
        for (int oi = 0; oi < ninc && ok; ++oi) {
          const int i = s.order[oi];
          const int h = in.topo.vert_hexes[b + i];
          const int lv = in.topo.vert_hex_corner[b + i];
          std::array<Eigen::Vector3d, 8>& p = s.pts[i];
          p[lv] = cand;
          HexFrames fr = s.frames[i];
          double* qs = s.qs.data() + 5 * i;
          for (int f : kVarFrames.f[lv]) {
            bool dg = false;
            fr.q[f] = hex_frame_sj(p, f, dg);
            if (dg) fr.deg |= 1u << f;
            *qs++ = fr.q[f];
          }
          s.nsj[i] = fr.sj();
          if (mean_mode) s.soft[i] = mean_soft(i, s.qs.data() + 5 * i, s);
          m1 = std::min(m1, s.nsj[i]);
          if (sj[h] > 0 && s.nsj[i] <= 0) ok = false;
          const double ratio = edge_ratio_at(p, lv, vert_size[v], s.edges[i]);
          if (!edge_ratio_ok(ratio, s.edges[i])) ok = false;
          if (ratio_floor > 0) s.qs[5 * ninc + i] = ratio_weight() * ratio_term(ratio);
          if (mean_mode) {
            // kTieTol as in the min phase (a frame a slide leaves unchanged
            // in exact arithmetic), never below the phase's starting minimum.
            if (s.nsj[i] < std::min(sj[h], mean_floor) - kTieTol || s.nsj[i] < mean_min) ok = false;
          } else if (s.nsj[i] < m0 - kTieTol || s.nsj[i] < floor_sj) {
            ok = false;
          }
        }
        if (mean_mode) {
          double sum1 = 0;
          for (int i = 0; i < ninc; ++i) sum1 += s.soft[i];
          ok = ok && sum1 > sum0 + kMeanMinGain;
          if (ok) visit_gain += sum1 - sum0;
        } else if (ok && !(m1 > m0 + kMinGain)) {
          // The soft minimum (exp of every frame) only when the hard one
          // did not rise enough by itself.
          ok = soft_min_of(s.qs) > s0 + kMinGain;
        }
        if (ok) {
          x[v] = cand;
          for (int i = 0; i < ninc; ++i) sj[in.topo.vert_hexes[b + i]] = s.nsj[i];
          moved = true;
          length = std::min(max_length, 2.0 * len);
          vstep[v] = length;
          break;
        }
      }
      // Back to the accepted position in the corner copies.
      for (int i = 0; i < ninc; ++i) s.pts[i][in.topo.vert_hex_corner[b + i]] = x[v];
      if (!moved) break;
      moved_any = true;
    }
    after_visit(v, b, ninc, moved_any, visit_gain, s);
    return moved_any;
  }

  void setup() {
    const HexMesh& mesh = in.mesh;
    const int nv = mesh.nverts(), nh = mesh.nhexes();
    HF_ASSERT(static_cast<int>(x.size()) == nv);
    HF_ASSERT(static_cast<int>(in.classes.vert_class.size()) == nv);
    HF_ASSERT(static_cast<int>(in.topo.vert_hex_corner.size()) == static_cast<int>(in.topo.vert_hexes.size()));
    vclass = in.classes.vert_class;
    ventity = in.classes.vert_entity;
    if (static_cast<int>(ventity.size()) != nv) ventity.assign(nv, -1);
    beta = in.options.polish_softmin_beta > 0 ? in.options.polish_softmin_beta : 40.0;
    ratio_floor = in.options.min_edge_ratio;
    step = in.options.polish_step > 0 ? in.options.polish_step : 0.25;
    pool = std::make_unique<WorkerPool>(worker_threads(in.options.threads));
    vert_size = vertex_mean_edge_length(mesh, in.topo, x, *pool);
    // The lattice: 2^-30 of the diagonal (1e-9), far below any step (at
    // least polish_step / 2^12 of an edge) and any deviation bound.
    if (in.diagonal > 0 && std::isfinite(in.diagonal)) {
      quantum = std::ldexp(in.diagonal, -30);
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
      for (int v = 0; v < nv; ++v)
        if (in.topo.vert_nhexes(v) > 0) lo = lo.cwiseMin(in.input_points[v]);
      if (lo.allFinite()) lattice_origin = lo;
      else quantum = 0;
    }
    double mean_size = 0;
    int nsized = 0;
    for (int v = 0; v < nv; ++v)
      if (vert_size[v] > 0) {
        mean_size += vert_size[v];
        ++nsized;
      }
    mean_size = nsized && mean_size > 0 ? mean_size / nsized : 1.0;
    for (int v = 0; v < nv; ++v)
      if (!(vert_size[v] > 0)) vert_size[v] = mean_size;
    vstep.resize(nv);
    for (int v = 0; v < nv; ++v) vstep[v] = step * vert_size[v];
    sj.resize(nh);
    pool->run(nh, kKeyChunk, [&](int, int b, int e) {
      for (int h = b; h < e; ++h) sj[h] = hex_scaled_jacobian(corners(h));
    });
    floor_sj = nh ? min_sj() : -1.0;
    // The bad level: the threshold, or kBand above the minimum when that is
    // higher (meshes whose minimum is already above the threshold still get
    // their worst hexes raised). It follows the minimum up (follow_level).
    bad_level = std::min(1.0, std::max(in.options.polish_sj_threshold, floor_sj + kBand));
    bad_key = quantize(bad_level);
    nbad0 = std::max(1, count_bad());
    queued.assign(nv, 0);
    stuck.assign(nv, 0);
    hex_colours.assign(nh, 0);
  }

  int count_bad() const {
    return static_cast<int>(std::count_if(sj.begin(), sj.end(), [&](double q) { return is_bad(q); }));
  }

  // Raises the bad level to `level` when that is higher, queues the
  // vertices of the hexes that became bad, and recounts them. O(hexes).
  bool follow_level(double level) {
    level = std::min(level, 1.0);  // a perfect hex (SJ 1) is never bad
    const double key = quantize(level);
    if (key <= bad_key) return false;
    // quantize is monotone: a hex this far above the level is not below
    // it, and the division and rounding are skipped for most hexes.
    const double clearly_above = level + 4 * kKeyQuantum;
    int nbad = 0;
    for (int h = 0; h < in.mesh.nhexes(); ++h) {
      if (sj[h] >= clearly_above) continue;
      const double k = quantize(sj[h]);
      if (k < key) {
        ++nbad;
        if (k >= bad_key) enqueue_hex(h);
      }
    }
    bad_level = level;
    bad_key = key;
    nbad0 = std::max(1, nbad);
    return true;
  }

  // The global minimum SJ and the inverted count (SJ <= 0), on the pool,
  // per worker: both are exact whatever the order. O(hexes).
  std::pair<double, int> min_and_inverted() const {
    std::vector<double> mins(pool->size(), 1e300);
    std::vector<int> inverted(pool->size(), 0);
    pool->run(in.mesh.nhexes(), kKeyChunk, [&](int w, int b, int e) {
      for (int h = b; h < e; ++h) {
        mins[w] = std::min(mins[w], sj[h]);
        inverted[w] += sj[h] <= 0;
      }
    });
    return {*std::min_element(mins.begin(), mins.end()), std::accumulate(inverted.begin(), inverted.end(), 0)};
  }

  bool vert_moves(int v) const {
    const VertClass c = vclass[v];
    return (c == VertClass::Interior || c == VertClass::Surface || c == VertClass::Feature) &&
           !in.mesh.vert_is_locked(v) && in.topo.vert_nhexes(v) > 0;
  }

  void enqueue_vert(int v) {
    if (!queued[v] && vert_moves(v)) {
      queued[v] = 1;
      next.push_back(v);
    }
  }

  void enqueue_hex(int h) {
    for (int v : in.mesh.hexes[h])
      if (!queued[v] && vert_moves(v)) {
        queued[v] = 1;
        next.push_back(v);
      }
  }

  // Queues every movable vertex (mean phase). O(vertices).
  void seed_all() {
    for (int v = 0; v < in.mesh.nverts(); ++v) enqueue_vert(v);
  }

  double mean_sj() const {
    double sum = 0;
    for (double q : sj) sum += q;
    return sum / static_cast<double>(sj.size());
  }

  // Queues the movable vertices of every bad hex (at the start and after a
  // release). O(hexes).
  void seed() {
    for (int h = 0; h < in.mesh.nhexes(); ++h)
      if (is_bad(sj[h])) enqueue_hex(h);
  }

  // Sum over the bad-level deficit of every hex, per bad hex at the start:
  // falls as the bad hexes rise (the stall test's measure). O(hexes).
  double deficit() const {
    double d = 0;
    for (double q : sj) d += std::max(0.0, bad_level - q);
    return d / nbad0;
  }

  // One round: the queued vertices, worst first (lowest incident SJ, then
  // index), greedily coloured in that order so that no two vertices of a
  // colour share a hex; the colours are visited in turn, the vertices of
  // one colour are independent and may be split over threads. The result
  // does not depend on the thread count.
  // Returns how many vertices moved; fills `next` for the following round.
  int round() {
    std::vector<int> verts;
    verts.swap(next);
    for (int v : verts) queued[v] = 0;
    // (key, vertex) pairs are distinct, so the order is the same however
    // they are sorted.
    std::vector<std::pair<double, int>> items(verts.size());
    pool->run(static_cast<int>(verts.size()), kKeyChunk, [&](int, int b, int e) {
      for (int i = b; i < e; ++i) {
        const int v = verts[i];
        double m = 1e300;
        for (int j = in.topo.vert_hex_start[v]; j < in.topo.vert_hex_start[v + 1]; ++j)
          m = std::min(m, sj[in.topo.vert_hexes[j]]);
        items[i] = {std::floor(m / kKeyQuantum), v};
      }
    });
    parallel_sort(items, *pool);
    std::vector<int> ordered(items.size());
    for (size_t i = 0; i < items.size(); ++i) ordered[i] = items[i].second;
    // The vertices of one colour share no hex, and the reference surface is
    // thread-safe by its contract. Colour 0 starts while the rest is being
    // coloured (analysis/vertex_colouring.h).
    std::vector<Scratch> scratch(static_cast<size_t>(pool->size()));
    ColourClasses classes;
    const WorkerPool::Body visit = [&](int w, int b, int e) {
      for (int i = b; i < e; ++i) improve_vertex(classes.verts[i], scratch[w]);
    };
    colour_running_first(ordered, in.topo, hex_colours, classes, *pool, visit);
    // Within an independent colour the visiting order does not change the
    // result; in vertex order the corners gathered by consecutive visits lie
    // close in memory, which saves cache misses. The crowded colour
    // is visited one vertex after the other and keeps its order.
    const int nsorted = std::min(classes.count(), static_cast<int>(kCrowdedColour));
    if (nsorted > 1)
      pool->run(nsorted - 1, 1, [&](int, int b, int e) {
        for (int c = 1 + b; c < 1 + e; ++c)
          std::sort(classes.verts.begin() + classes.start[c], classes.verts.begin() + classes.start[c + 1]);
      });
    for (int c = 1; c < classes.count(); ++c) run_colour(classes, c, *pool, visit);
    int nmoved = 0;
    for (Scratch& s : scratch) {
      nmoved += s.nmoved;
      for (int h : s.requeue) enqueue_hex(h);
      for (int v : s.requeue_verts) enqueue_vert(v);
    }
    return nmoved;
  }

  // Releases the boundary near the worst hexes (SJ within `margin` of the
  // global minimum) at `level`, off-surface ones within `limit`
  // (optimize/boundary_release.h; the nearest patches measured now).
  // Returns how many vertices were released.
  int release(ReleaseLevel level, double margin, double limit) {
    const std::vector<std::uint8_t> region = release_region_worst(in.mesh, sj, min_sj() + margin);
    const std::vector<int> patch = release_nearest_patch(in, x, &region);
    return release_boundary(in.mesh, level, true, region, patch, x, limit, vclass, ventity, off);
  }

  double min_sj() const { return min_and_inverted().first; }
};

class PolishStage : public Stage {
 public:
  std::string name() const override { return "polish"; }

  // Mean phase, on a valid mesh after the min phase: sweeps over the
  // movable vertices raising the summed soft minimum of each vertex's hexes,
  // the floor keeping every hex below the final bad level where it is (so
  // the minimum found by the min phase stays). The first sweep visits every
  // movable vertex, the later ones the active set (kMeanWake). Ends after
  // `sweeps` sweeps, when the active set is empty, or when a sweep raises
  // the global mean SJ by less than polish_tol.
  static void mean_phase(const StageInput& in, Polisher& p, int sweeps, int max_iter, StageResult& result) {
    p.mean_mode = true;
    p.mean_floor = p.bad_level;
    p.mean_min = p.min_sj();
    const double mean_before = p.mean_sj();
    double prev_mean = mean_before;
    p.next.clear();
    std::fill(p.queued.begin(), p.queued.end(), 0);
    p.seed_all();
    int done = 0;
    std::string why = "sweep limit";
    while (done < sweeps) {
      if (p.next.empty()) {
        why = "no vertex left to gain";
        break;
      }
      p.mean_visits += static_cast<long long>(p.next.size());
      p.mean_steps = done == 0 ? kStepsPerVisit : kMeanStepsPerVisit;
      p.round();  // fills p.next with the next sweep's active set
      ++done;
      ++result.iterations;
      Progress pr;
      pr.stage = "polish";
      pr.iteration = result.iterations;
      pr.max_iter = max_iter;
      pr.min_sj = p.min_sj();
      pr.inverted = 0;
      if (in.progress && !in.progress(pr)) {
        result.cancelled = true;
        result.note = "cancelled";
        return;
      }
      const double m = p.mean_sj();
      if (m - prev_mean < in.options.polish_tol) {
        why = "gain below tolerance";
        break;
      }
      prev_mean = m;
    }
    result.note += "; mean phase " + std::to_string(done) + " sweeps (" + why + ", " +
                   std::to_string(p.mean_visits) + " vertex visits), mean SJ " +
                   std::to_string(mean_before).substr(0, 6) + " -> " + std::to_string(p.mean_sj()).substr(0, 6);
  }

  StageResult run(const StageInput& in, std::vector<Eigen::Vector3d>& points) override {
    StageResult result;
    if (in.mesh.nhexes() == 0) {
      result.note = "empty mesh";
      return result;
    }
    Polisher p(in, points);
    p.setup();
    const int max_iter = std::max(0, in.options.polish_max_iter);
    result.note = "stopped: iteration limit";
    double prev_min = p.min_sj(), prev_deficit = p.deficit();
    int stale = 0;
    // When the rounds stall with the minimum still below the bad threshold,
    // the Corner and Feature vertices of the worst hexes may slide on the
    // surface (BoundaryMode::Features only), up to kReleaseRounds times.
    const bool may_release = in.options.polish_release &&
                             in.options.boundary.mode == BoundaryMode::Features;
    int rounds = 0, released = 0;
    bool sharpened = false;
    int off_surface = 0;
    auto release = [&]() {
      if (!may_release || rounds >= kReleaseRounds || p.min_sj() >= in.options.polish_sj_threshold)
        return false;
      ++rounds;
      const int n = p.release(ReleaseLevel::CornersAndFeaturesSlide, kReleaseMargin, 0);
      released += n;
      if (n > 0) return true;
      // Then let the worst hexes' boundary leave the surface within the
      // deviation bound (folded reference surfaces; dragon_in, sphinx).
      // Only under a finite bound.
      const double limit = release_off_surface_limit(in.options, in.diagonal);
      const int m = limit > 0 && limit < kUnboundedRelease
                        ? p.release(ReleaseLevel::OffSurface, kReleaseMargin, limit)
                        : 0;
      off_surface += m;
      if (m > 0) return true;
      // Nothing left to release: sharpen the soft minimum once, so the
      // trials follow the worst frame more closely; only at the end, since a
      // sharp soft minimum from the start lowers the mean and some minima
      // (bench/results/experiments.md).
      if (p.beta < kSharpBeta) {
        p.beta = kSharpBeta;
        sharpened = true;
        return true;
      }
      return false;
    };
    int levels = 0, prev_levels = 0;
    long long visits = 0;
    if (max_iter > 0) p.seed();
    // The minimum comes first: the min phase may use all of polish_max_iter
    // but kMeanReserve rounds, so that one that runs into the limit (long
    // release sequences) still gets a mean sweep; the mean phase gets what
    // is left, up to polish_mean_sweeps.
    const int reserve = std::min(std::max(0, in.options.polish_mean_sweeps), kMeanReserve);
    const int min_rounds = max_iter > reserve ? max_iter - reserve : max_iter;
    for (int iter = 1; iter <= min_rounds; ++iter) {
      visits += static_cast<long long>(p.next.size());
      const int nmoved = p.round();
      result.iterations = iter;
      Progress pr;
      pr.stage = "polish";
      pr.iteration = iter;
      pr.max_iter = max_iter;
      std::tie(pr.min_sj, pr.inverted) = p.min_and_inverted();
      if (in.progress && !in.progress(pr)) {
        result.cancelled = true;
        result.note = "cancelled";
        break;
      }
      // The level follows the minimum: hexes that came within kBand of it
      // join the queue.
      if (p.follow_level(pr.min_sj + kBand)) ++levels;
      if (nmoved == 0 || p.next.empty()) {
        if (release()) {
          stale = 0;
          p.seed();
          continue;
        }
        result.note = nmoved == 0 ? "stopped: no move gains" : "stopped: nothing left below the level";
        break;
      }
      // Gain of the round: of the global minimum, or of the bad hexes'
      // deficit below the bad level (recounted when the level moved).
      const double def = p.deficit();
      if (levels != prev_levels) prev_deficit = def;
      prev_levels = levels;
      const double drop = prev_deficit - def;
      const bool gained = pr.min_sj - prev_min >= in.options.polish_tol ||
                          (drop >= kDeficitRel * prev_deficit && drop >= in.options.polish_tol);
      prev_min = pr.min_sj;
      prev_deficit = def;
      stale = gained ? 0 : stale + 1;
      if (stale >= kPatience) {
        if (release()) {
          stale = 0;
          p.seed();
          continue;
        }
        result.note = "stopped: gain below tolerance";
        break;
      }
    }
    result.note += "; bad level " + std::to_string(p.bad_level).substr(0, 5) + " (" + std::to_string(levels) +
                   " raises), " + std::to_string(visits) + " vertex visits";
    // polish_max_iter bounds the rounds and the sweeps together.
    const int mean_sweeps = std::min(std::max(0, in.options.polish_mean_sweeps), max_iter - result.iterations);
    if (mean_sweeps > 0 && !result.cancelled && p.min_sj() > 0) {
      p.beta = in.options.polish_softmin_beta > 0 ? in.options.polish_softmin_beta : 40.0;
      mean_phase(in, p, mean_sweeps, max_iter, result);
    }
    if (released > 0)
      result.note += "; released " + std::to_string(released) +
                     " corner/feature vertices of the worst hexes to slide on the surface";
    if (off_surface > 0)
      result.note += "; " + std::to_string(off_surface) +
                     " boundary vertices of the worst hexes left the surface (within 0.9 of the bound)";
    if (sharpened) result.note += "; soft-min beta raised to " + std::to_string(static_cast<int>(kSharpBeta));
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> make_polish_stage() { return std::make_unique<PolishStage>(); }

}  // namespace hexframe
