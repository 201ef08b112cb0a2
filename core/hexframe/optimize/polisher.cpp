#include "hexframe/optimize/polisher.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/vertex_colouring.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/parallel_sort.h"

namespace hexframe {
namespace polish {

namespace {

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

// Mean phase, after its first sweep: a vertex is visited again only when a
// visit in the sweep before, of itself or of a vertex sharing a hex, raised
// its hexes' summed soft minimum by more than this. A neighbourhood that
// gained less has little left to give, and on large well-shaped meshes the
// sweeps shrink to where the mesh still changes.
constexpr double kMeanWake = 5e-4;

// A mean-phase move must raise the summed soft minimum by at least this.
// The phase runs until moves gain next to nothing, so many of its trials
// end near this threshold, where another scale's round-off (1e-15) could
// decide them: well above kMinGain, such ties are a thousand times rarer,
// and moves that gain less do not show in the mean.
constexpr double kMeanMinGain = 1e-6;

// A move must gain at least this much (in SJ units) to be accepted. Far
// above round-off (1e-16): the same mesh at another scale (coordinates
// rounded differently) must take the same decisions, and a threshold at
// round-off level let ties be broken by rounding noise.
constexpr double kMinGain = 1e-9;

// "The lowest incident SJ does not decrease" allows this much round-off: a
// Feature vertex sliding along a straight edge can leave a frame unchanged
// in exact arithmetic, and whether its computed SJ came out 1e-16 lower or
// not decided the move (and, through it, the result at another scale).
constexpr double kTieTol = 1e-13;

// Items (vertices or hexes) per range of polish's plain loops on the pool:
// the round's sort keys, the per-hex SJ at set-up, the minimum scan.
constexpr int kKeyChunk = 4096;

}  // namespace

Eigen::Vector3d Polisher::snap(const Eigen::Vector3d& p) const {
  if (!(quantum > 0)) return p;
  const Eigen::Vector3d u = (p - lattice_origin) / quantum;
  return lattice_origin + Eigen::Vector3d(round_half_away(u.x()), round_half_away(u.y()), round_half_away(u.z())) * quantum;
}

std::array<Eigen::Vector3d, 8> Polisher::corners(int h) const {
  std::array<Eigen::Vector3d, 8> p;
  for (int lv = 0; lv < 8; ++lv) p[lv] = x[in.mesh.hexes[h][lv]];
  return p;
}

double Polisher::vertex_soft_min(int v, Eigen::Vector3d& grad, Scratch& s, bool weights) const {
  s.terms.clear();
  double qmin = 1e300;
  const int b = in.topo.vert_hex_start[v];
  for (int i = b; i < in.topo.vert_hex_start[v + 1]; ++i) {
    const int lv = in.topo.vert_hex_corner[i];
    const auto& p = s.pts[i - b];
    for (int f : kFramesOfCorner.f[lv]) {
      SoftTerm t;
      if (!hex_frame_sj_grad(p, f, lv, t.q, t.g)) {  // degenerate, as in hex_scaled_jacobian
        t.q = -1.0;
        t.g.setZero();
      }
#ifdef HEXFRAME_POLISH_CHECK_GRADIENT
      {
        const int kk = f;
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
  // After every frame term (hex_soft_min_sum_grad reads five per hex from the start),
  // one edge-ratio term per hex: ratio_weight x its edge ratio, so that
  // the ascent direction turns away from edges near the bound instead of
  // running into it (a trial that breaks the bound is refused anyway).
  if (ratio_floor > 0 && weights)
    for (int i = b; i < in.topo.vert_hex_start[v + 1]; ++i) {
      SoftTerm t;
      t.q = ratio_weight() * ratio_term(edge_ratio_at(s.pts[i - b], in.topo.vert_hex_corner[i],
                                                      vert_size[v], s.edges[i - b], &t.g));
      t.g *= ratio_weight();
      qmin = std::min(qmin, t.q);
      s.terms.push_back(t);
    }
  grad.setZero();
  if (!weights) return 1.0;
  return soft_min_grad(s.terms, qmin, beta, grad);
}

void Polisher::sort_by_sj(int b, int ninc, Scratch& s) const {
  for (int i = 0; i < ninc; ++i) {
    const double q = sj[in.topo.vert_hexes[b + i]];
    int j = i;
    for (; j > 0 && sj[in.topo.vert_hexes[b + s.order[j - 1]]] > q; --j) s.order[j] = s.order[j - 1];
    s.order[j] = i;
  }
}

void Polisher::load_visit(int v, int b, int ninc, Scratch& s) const {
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
    const unsigned uses = kFramesOfCorner.uses[in.topo.vert_hex_corner[b + i]];
    for (int f = 0; f < 9; ++f) {
      if (uses >> f & 1u) continue;
      bool d = false;
      fr.q[f] = hex_frame_sj(s.pts[i], f, d);
      if (d) fr.deg |= 1u << f;
    }
    if (mean_mode) {
      s.ref[i] = sj[h];
      s.zconst[i] = hex_soft_min_const(fr, uses, s.ref[i], beta);
    }
  }
}

bool Polisher::place_trial(int v, const Eigen::Vector3d& x0, const Eigen::Vector3d& raw, bool clamped,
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

void Polisher::after_visit(int v, int b, int ninc, bool moved_any, double visit_gain, Scratch& s) {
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

bool Polisher::ascent_direction(int v, int ninc, const VertexMotion& motion, Scratch& s,
                                Eigen::Vector3d& d, double& s0, double& sum0) const {
  Eigen::Vector3d g;
  // The mean phase takes only the terms (hex_soft_min_sum_grad weighs
  // them per hex).
  s0 = vertex_soft_min(v, g, s, !mean_mode);
  sum0 = 0;
  if (mean_mode) g = hex_soft_min_sum_grad(s.terms.data(), s.zconst.data(), s.ref.data(), ninc, beta, sum0);
  const auto basis = motion.basis.leftCols(motion.dims);
  d = basis * (basis.transpose() * g);
  const double dn = d.norm();
  if (!(dn > 1e-14 / vert_size[v]) || !d.allFinite()) return false;
  d /= dn;
  return true;
}

bool Polisher::accept_trial(int v, int b, int ninc, const Eigen::Vector3d& cand, double m0, double s0,
                            double sum0, Scratch& s, double& gain) const {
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
    for (int f : kFramesOfCorner.f[lv]) {
      bool dg = false;
      fr.q[f] = hex_frame_sj(p, f, dg);
      if (dg) fr.deg |= 1u << f;
      *qs++ = fr.q[f];
    }
    s.nsj[i] = fr.sj();
    if (mean_mode) s.soft[i] = hex_soft_min(s.qs.data() + 5 * i, s.zconst[i], s.ref[i], beta);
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
    if (ok) gain = sum1 - sum0;
    return ok;
  }
  // The soft minimum (exp of every frame) only when the hard one did not
  // rise enough by itself.
  if (ok && !(m1 > m0 + kMinGain)) ok = soft_min_of(s.qs, beta) > s0 + kMinGain;
  return ok;
}

bool Polisher::improve_vertex(int v, Scratch& s) {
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
    Eigen::Vector3d d;
    double s0 = 0, sum0 = 0;
    if (!ascent_direction(v, ninc, motion, s, d, s0, sum0)) break;
    bool moved = false;
    double len = length;
    const int halvings = mean_mode ? kMeanHalvings
                         : moved_any ? kHalvingsAfterMove
                         : stuck[v] ? kHalvingsWhenStuck
                                    : kHalvings;
    for (int t = 0; t <= halvings; ++t, len *= 0.5) {
      Eigen::Vector3d cand;
      if (!place_trial(v, x0, x0 + len * d, clamped, cand)) continue;
      double gain = 0;
      if (!accept_trial(v, b, ninc, cand, m0, s0, sum0, s, gain)) continue;
      visit_gain += gain;
      x[v] = cand;
      for (int i = 0; i < ninc; ++i) sj[in.topo.vert_hexes[b + i]] = s.nsj[i];
      moved = true;
      length = std::min(max_length, 2.0 * len);
      vstep[v] = length;
      break;
    }
    // Back to the accepted position in the corner copies.
    for (int i = 0; i < ninc; ++i) s.pts[i][in.topo.vert_hex_corner[b + i]] = x[v];
    if (!moved) break;
    moved_any = true;
  }
  after_visit(v, b, ninc, moved_any, visit_gain, s);
  return moved_any;
}

void Polisher::setup() {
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
  const double mean_size = mean_positive_size(vert_size);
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

int Polisher::count_bad() const {
  return static_cast<int>(std::count_if(sj.begin(), sj.end(), [&](double q) { return is_bad(q); }));
}

bool Polisher::follow_level(double level) {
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

std::pair<double, int> Polisher::min_and_inverted() const {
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

bool Polisher::vert_moves(int v) const {
  const VertClass c = vclass[v];
  return (c == VertClass::Interior || c == VertClass::Surface || c == VertClass::Feature) &&
         !in.mesh.vert_is_locked(v) && in.topo.vert_nhexes(v) > 0;
}

void Polisher::enqueue_vert(int v) {
  if (!queued[v] && vert_moves(v)) {
    queued[v] = 1;
    next.push_back(v);
  }
}

void Polisher::enqueue_hex(int h) {
  for (int v : in.mesh.hexes[h])
    if (!queued[v] && vert_moves(v)) {
      queued[v] = 1;
      next.push_back(v);
    }
}

void Polisher::seed_all() {
  for (int v = 0; v < in.mesh.nverts(); ++v) enqueue_vert(v);
}

double Polisher::mean_sj() const {
  double sum = 0;
  for (double q : sj) sum += q;
  return sum / static_cast<double>(sj.size());
}

void Polisher::seed() {
  for (int h = 0; h < in.mesh.nhexes(); ++h)
    if (is_bad(sj[h])) enqueue_hex(h);
}

double Polisher::deficit() const {
  double d = 0;
  for (double q : sj) d += std::max(0.0, bad_level - q);
  return d / nbad0;
}

int Polisher::round() {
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

int Polisher::release(ReleaseLevel level, double margin, double limit) {
  const std::vector<std::uint8_t> region = release_region_worst(in.mesh, sj, min_sj() + margin);
  const std::vector<int> patch = release_nearest_patch(in, x, &region);
  return release_boundary(in.mesh, level, true, region, patch, x, limit, vclass, ventity, off);
}

}  // namespace polish
}  // namespace hexframe
