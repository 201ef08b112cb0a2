#include "hexframe/optimize/polish_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "hexframe/analysis/quality.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "hexframe/util/assert.h"

namespace hexframe {

namespace {

// Halvings of the trial step, and accepted steps per vertex visit (each
// starting from twice the last accepted one, at most polish_step times the
// vertex's edge length).
constexpr int kHalvings = 12;
constexpr int kStepsPerVisit = 3;
// A move must gain at least this much (in SJ units) to be accepted. Far
// above round-off (1e-16): the same mesh at another scale (coordinates
// rounded differently) must take the same decisions, and a threshold at
// round-off level let ties be broken by rounding noise.
constexpr double kMinGain = 1e-9;
// Sort keys (the lowest incident SJ of a vertex) are rounded to this
// quantum, so vertices whose keys differ only by round-off (e.g. two
// perfect hexes, SJ 1 - 1e-16 and 1) are visited in index order at every
// scale.
constexpr double kKeyQuantum = 1e-9;
// "The lowest incident SJ does not decrease" allows this much round-off: a
// Feature vertex sliding along a straight edge can leave a frame unchanged
// in exact arithmetic, and whether its computed SJ came out 1e-16 lower or
// not decided the move (and, through it, the result at another scale).
constexpr double kTieTol = 1e-13;
// Sweeps in a row gaining less than polish_tol before the stage stops.
constexpr int kPatience = 2;
// Release rounds (see PolishStage::run) and which hexes count as the worst:
// SJ within this margin of the global minimum.
constexpr int kReleaseRounds = 4;
constexpr double kReleaseMargin = 0.05;
constexpr double kSharpBeta = 100.0;

struct Polisher {
  // Inputs.
  const StageInput& in;
  std::vector<Eigen::Vector3d>& x;
  // Parameters.
  double beta = 40.0;
  double step = 0.25;
  // Working state: SJ per hex and per vertex its length scale (the (hex, lv)
  // incidences are in.topo.vert_hexes / vert_hex_corner).
  std::vector<double> sj;
  std::vector<double> vert_size;
  // Per vertex the class and entity polish moves it by: in.classes', until
  // release_worst() lets boundary vertices of the worst hexes slide.
  std::vector<VertClass> vclass;
  std::vector<int> ventity;
  // Released off the surface (release_off_surface): when free_limit[v] > 0,
  // v moves in 3D within that distance of patch free_patch[v].
  std::vector<double> free_limit;
  std::vector<int> free_patch;
  // Trial positions are rounded to a lattice of spacing `quantum` (a tiny
  // fraction of the input diagonal) anchored at the input's lowest corner.
  // Polish is a greedy accept/reject search: without the lattice, round-off
  // (the same mesh at another scale is rounded differently) grew by ~30x per
  // sweep through the normalized gradient directions until some accept test
  // flipped, and results differed by several % of an edge across scales.
  // On the lattice the visited positions are the same at every scale.
  Eigen::Vector3d lattice_origin = Eigen::Vector3d::Zero();
  double quantum = 0;
  // The global minimum SJ when the stage started: the tie tolerance may not
  // take any hex below it (so the stage never returns a lower minimum).
  double floor_sj = -1.0;
  // Scratch buffers.
  struct Term {
    double q;
    Eigen::Vector3d g;
  };
  mutable std::vector<Term> terms;
  std::vector<double> nsj;

  Polisher(const StageInput& input, std::vector<Eigen::Vector3d>& points)
      : in(input), x(points) {}

  Eigen::Vector3d snap(const Eigen::Vector3d& p) const {
    if (!(quantum > 0)) return p;
    return lattice_origin + ((p - lattice_origin) / quantum).array().round().matrix() * quantum;
  }

  std::array<Eigen::Vector3d, 8> corners(int h) const {
    std::array<Eigen::Vector3d, 8> p;
    for (int lv = 0; lv < 8; ++lv) p[lv] = x[in.mesh.hexes[h][lv]];
    return p;
  }

  // Soft minimum S of the scaled determinants of the frames depending on v,
  // with v at pos; its gradient in pos when asked.
  double soft_min(int v, const Eigen::Vector3d& pos, Eigen::Vector3d* grad) const {
    terms.clear();
    double qmin = 1e300;
    for (int i = in.topo.vert_hex_start[v]; i < in.topo.vert_hex_start[v + 1]; ++i) {
      const int h = in.topo.vert_hexes[i], lv = in.topo.vert_hex_corner[i];
      auto p = corners(h);
      p[lv] = pos;
      for (int k = 0; k < kHexNumFrames; ++k) {
        if (!hex_frame_uses(k, lv)) continue;
        Term t;
        Eigen::Matrix3d dq;
        if (!grad) {
          t.q = frame_scaled_det(hex_frame_matrix(p, k));
          t.g.setZero();
        } else if (frame_scaled_det_gradient(hex_frame_matrix(p, k), t.q, dq)) {
          t.g = dq * hex_frame_coeff(k, lv);
        } else {  // a zero-length column: degenerate, as in hex_scaled_jacobian
          t.q = -1.0;
          t.g.setZero();
        }
        qmin = std::min(qmin, t.q);
        terms.push_back(t);
      }
    }
    if (grad) grad->setZero();
    if (terms.empty()) return 1.0;
    double wsum = 0;
    for (const Term& t : terms) {
      const double w = std::exp(-beta * (t.q - qmin));
      wsum += w;
      if (grad) *grad += w * t.g;
    }
    if (grad) *grad /= wsum;
    return qmin - std::log(wsum) / beta;
  }

  // Tries to move vertex v; returns the gain (0 when it did not move).
  double improve_vertex(int v) {
    const VertClass cls = vclass[v];
    const int entity = ventity[v];
    double total_gain = 0;
    const double max_length = step * vert_size[v];
    double length = max_length;
    for (int s = 0; s < kStepsPerVisit; ++s) {
      const Eigen::Vector3d x0 = x[v];
      const VertexMotion motion = vertex_motion(cls, entity, in.surface, x0);
      if (motion.dims == 0) return total_gain;
      double m0 = 1e300;
      for (int i = in.topo.vert_hex_start[v]; i < in.topo.vert_hex_start[v + 1]; ++i) m0 = std::min(m0, sj[in.topo.vert_hexes[i]]);
      Eigen::Vector3d g;
      const double s0 = soft_min(v, x0, &g);
      const auto basis = motion.basis.leftCols(motion.dims);
      Eigen::Vector3d d = basis * (basis.transpose() * g);
      const double dn = d.norm();
      if (!(dn > 1e-14 / vert_size[v]) || !d.allFinite()) return total_gain;
      d /= dn;
      const int ninc = in.topo.vert_hex_start[v + 1] - in.topo.vert_hex_start[v];
      nsj.resize(ninc);
      bool moved = false;
      double len = length;
      for (int t = 0; t <= kHalvings; ++t, len *= 0.5) {
        Eigen::Vector3d cand = snap(x0 + len * d);
        if (cls != VertClass::Interior) cand = vertex_project(cls, entity, in.surface, cand);
        if (!free_limit.empty() && free_limit[v] > 0) {
          const Eigen::Vector3d foot = in.surface.closest_on_patch(free_patch[v], cand).point;
          const double off = (cand - foot).norm();
          if (off > free_limit[v]) cand = foot + (cand - foot) * (free_limit[v] / off);
        }
        if (!cand.allFinite() || cand == x0) continue;
        x[v] = cand;
        double m1 = 1e300;
        bool ok = true;
        for (int i = 0; i < ninc && ok; ++i) {
          const int h = in.topo.vert_hexes[in.topo.vert_hex_start[v] + i];
          nsj[i] = hex_scaled_jacobian(corners(h));
          m1 = std::min(m1, nsj[i]);
          if (sj[h] > 0 && nsj[i] <= 0) ok = false;
          if (nsj[i] < m0 - kTieTol || nsj[i] < floor_sj) ok = false;
        }
        double gain = 0;
        if (ok) {
          const double s1 = soft_min(v, cand, nullptr);
          gain = std::max(m1 - m0, s1 - s0);
          ok = m1 > m0 + kMinGain || s1 > s0 + kMinGain;
        }
        if (ok) {
          for (int i = 0; i < ninc; ++i) sj[in.topo.vert_hexes[in.topo.vert_hex_start[v] + i]] = nsj[i];
          total_gain += gain;
          moved = true;
          length = std::min(max_length, 2.0 * len);
          break;
        }
        x[v] = x0;
      }
      if (!moved) break;
    }
    return total_gain;
  }

  void setup() {
    const HexMesh& mesh = in.mesh;
    const int nv = mesh.nverts(), nh = mesh.nhexes();
    HF_ASSERT(static_cast<int>(x.size()) == nv);
    HF_ASSERT(static_cast<int>(in.classes.vert_class.size()) == nv);
    vclass = in.classes.vert_class;
    ventity = in.classes.vert_entity;
    if (static_cast<int>(ventity.size()) != nv) ventity.assign(nv, -1);
    beta = in.options.polish_softmin_beta > 0 ? in.options.polish_softmin_beta : 40.0;
    step = in.options.polish_step > 0 ? in.options.polish_step : 0.25;
    vert_size = vertex_mean_edge_length(mesh, x);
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
    sj.resize(nh);
    for (int h = 0; h < nh; ++h) sj[h] = hex_scaled_jacobian(corners(h));
    floor_sj = nh ? *std::min_element(sj.begin(), sj.end()) : -1.0;
  }

  // Lets the Corner and Feature vertices of the worst hexes (SJ within
  // `margin` of the global minimum) slide on their nearest surface patch
  // (features get locally rounded, the surface deviation stays ~0). Returns
  // how many vertices were released.
  int release_worst(double margin) {
    const HexMesh& mesh = in.mesh;
    const int nv = mesh.nverts();
    if (static_cast<int>(in.classes.quad_patch.size()) != in.topo.nboundary()) return 0;
    const double limit = min_sj() + margin;
    std::vector<std::uint8_t> worst(nv, 0);
    for (int h = 0; h < mesh.nhexes(); ++h)
      if (sj[h] <= limit)
        for (int v : mesh.hexes[h]) worst[v] = 1;
    std::vector<int> patch(nv, -1);
    std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
    for (int q = 0; q < in.topo.nboundary(); ++q)
      for (int v : in.topo.boundary[q].verts) {
        const int pq = in.classes.quad_patch[q];
        if (!worst[v] || pq < 0 || pq == patch[v]) continue;
        const double d = (in.surface.closest_on_patch(pq, x[v]).point - x[v]).norm();
        if (d < dist[v]) {
          dist[v] = d;
          patch[v] = pq;
        }
      }
    int count = 0;
    for (int v = 0; v < nv; ++v) {
      if (patch[v] < 0 || mesh.vert_is_locked(v)) continue;
      if (vclass[v] != VertClass::Corner && vclass[v] != VertClass::Feature) continue;
      vclass[v] = VertClass::Surface;
      ventity[v] = patch[v];
      ++count;
    }
    return count;
  }

  // Lets every boundary vertex of the worst hexes (SJ within `margin` of the
  // global minimum) leave the surface, within 0.9 of the deviation bound of
  // its nearest patch (as the untangle rescue's last level). Returns how many
  // vertices were released.
  int release_off_surface(double margin) {
    const HexMesh& mesh = in.mesh;
    const int nv = mesh.nverts();
    if (static_cast<int>(in.classes.quad_patch.size()) != in.topo.nboundary()) return 0;
    if (!(in.options.max_boundary_deviation > 0) || !(in.diagonal > 0)) return 0;
    const double bound = 0.9 * in.options.max_boundary_deviation * in.diagonal;
    const double limit = min_sj() + margin;
    std::vector<std::uint8_t> worst(nv, 0);
    for (int h = 0; h < mesh.nhexes(); ++h)
      if (sj[h] <= limit)
        for (int v : mesh.hexes[h]) worst[v] = 1;
    if (free_limit.empty()) {
      free_limit.assign(nv, 0.0);
      free_patch.assign(nv, -1);
    }
    std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
    std::vector<int> patch(nv, -1);
    for (int q = 0; q < in.topo.nboundary(); ++q)
      for (int v : in.topo.boundary[q].verts) {
        const int pq = in.classes.quad_patch[q];
        if (!worst[v] || pq < 0 || pq == patch[v]) continue;
        const double d = (in.surface.closest_on_patch(pq, x[v]).point - x[v]).norm();
        if (d < dist[v]) {
          dist[v] = d;
          patch[v] = pq;
        }
      }
    int count = 0;
    for (int v = 0; v < nv; ++v) {
      if (patch[v] < 0 || mesh.vert_is_locked(v) || free_limit[v] > 0) continue;
      const VertClass c = vclass[v];
      if (c != VertClass::Corner && c != VertClass::Feature && c != VertClass::Surface) continue;
      vclass[v] = VertClass::Interior;
      ventity[v] = -1;
      free_limit[v] = bound;
      free_patch[v] = patch[v];
      ++count;
    }
    return count;
  }

  double min_sj() const { return *std::min_element(sj.begin(), sj.end()); }

  // Mean SJ of the worst polish_worst_fraction of hexes (at least one).
  double worst_mean() const {
    std::vector<double> q = sj;
    const double frac = std::max(0.0, std::min(1.0, in.options.polish_worst_fraction));
    const int k = std::max(1, std::min(static_cast<int>(q.size()), static_cast<int>(std::ceil(frac * q.size()))));
    std::nth_element(q.begin(), q.begin() + (k - 1), q.end());
    double sum = 0;
    for (int i = 0; i < k; ++i) sum += q[i];
    return sum / k;
  }

  bool vert_moves(int v) const {
    const VertClass c = vclass[v];
    return (c == VertClass::Interior || c == VertClass::Surface || c == VertClass::Feature) &&
           !in.mesh.vert_is_locked(v) && in.topo.vert_hex_start[v + 1] > in.topo.vert_hex_start[v];
  }

  // The active vertices of this sweep, worst first.
  std::vector<int> active_vertices() const {
    const HexMesh& mesh = in.mesh;
    const int nh = mesh.nhexes(), nv = mesh.nverts();
    std::vector<int> order(nh);
    std::iota(order.begin(), order.end(), 0);
    const double frac = std::max(0.0, std::min(1.0, in.options.polish_worst_fraction));
    const int nworst = std::min(nh, static_cast<int>(std::ceil(frac * nh)));
    // Compared on the rounded keys, so which hexes make the worst fraction
    // does not depend on round-off either.
    std::vector<double> key(nh);
    for (int h = 0; h < nh; ++h) key[h] = std::floor(sj[h] / kKeyQuantum);
    auto worse = [&](int a, int b) { return key[a] < key[b] || (key[a] == key[b] && a < b); };
    std::nth_element(order.begin(), order.begin() + nworst, order.end(), worse);
    std::vector<std::uint8_t> bad_vert(nv, 0), active(nv, 0);
    for (int i = 0; i < nh; ++i) {
      const int h = order[i];
      if (i < nworst || sj[h] < in.options.polish_sj_threshold)
        for (int v : mesh.hexes[h]) bad_vert[v] = 1;
    }
    // Neighbours: every vertex of a hex touching a bad vertex.
    for (int v = 0; v < nv; ++v) {
      if (!bad_vert[v]) continue;
      for (int i = in.topo.vert_hex_start[v]; i < in.topo.vert_hex_start[v + 1]; ++i)
        for (int w : mesh.hexes[in.topo.vert_hexes[i]]) active[w] = 1;
    }
    std::vector<int> verts;
    std::vector<double> local(nv, 1e300);
    for (int v = 0; v < nv; ++v) {
      if (!active[v] || !vert_moves(v)) continue;
      for (int i = in.topo.vert_hex_start[v]; i < in.topo.vert_hex_start[v + 1]; ++i) local[v] = std::min(local[v], sj[in.topo.vert_hexes[i]]);
      local[v] = std::floor(local[v] / kKeyQuantum);
      verts.push_back(v);
    }
    std::sort(verts.begin(), verts.end(), [&](int a, int b) {
      return local[a] < local[b] || (local[a] == local[b] && a < b);
    });
    return verts;
  }
};

class PolishStage : public Stage {
 public:
  std::string name() const override { return "polish"; }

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
    double prev_min = p.min_sj(), prev_worst = p.worst_mean();
    int stale = 0;
    // When the sweeps stall with the minimum still below the bad threshold,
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
      const int n = p.release_worst(kReleaseMargin);
      released += n;
      if (n > 0) return true;
      // Then let the worst hexes' boundary leave the surface within the
      // deviation bound (folded reference surfaces; dragon_in, sphinx).
      const int m = p.release_off_surface(kReleaseMargin);
      off_surface += m;
      if (m > 0) return true;
      // Nothing left to release: sharpen the soft minimum once, so the
      // trials follow the worst frame more closely (beta 100 raised cap_in's
      // minimum from 0.085 to 0.103 but, used from the start, lowered the
      // mean and block_in's minimum).
      if (p.beta < kSharpBeta) {
        p.beta = kSharpBeta;
        sharpened = true;
        return true;
      }
      return false;
    };
    for (int iter = 1; iter <= max_iter; ++iter) {
      int nmoved = 0;
      for (int v : p.active_vertices())
        if (p.improve_vertex(v) > 0) ++nmoved;
      result.iterations = iter;
      Progress pr;
      pr.stage = "polish";
      pr.iteration = iter;
      pr.max_iter = max_iter;
      pr.min_sj = p.min_sj();
      pr.inverted = static_cast<int>(std::count_if(p.sj.begin(), p.sj.end(), [](double q) { return q <= 0; }));
      if (in.progress && !in.progress(pr)) {
        result.cancelled = true;
        result.note = "cancelled";
        break;
      }
      if (nmoved == 0) {
        if (release()) {
          stale = 0;
          continue;
        }
        result.note = "stopped: no move gains";
        break;
      }
      // Gain of the sweep: of the global minimum, or of the mean of the
      // worst polish_worst_fraction of hexes.
      const double worst = p.worst_mean();
      const double gain = std::max(pr.min_sj - prev_min, worst - prev_worst);
      prev_min = pr.min_sj;
      prev_worst = worst;
      stale = gain < in.options.polish_tol ? stale + 1 : 0;
      if (stale >= kPatience) {
        if (release()) {
          stale = 0;
          continue;
        }
        result.note = "stopped: gain below tolerance";
        break;
      }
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
