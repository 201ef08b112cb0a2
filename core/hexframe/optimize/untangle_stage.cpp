#include "hexframe/optimize/untangle_stage.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hexframe/analysis/quality.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "hexframe/util/assert.h"

namespace hexframe {

namespace {

using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;

// eps never goes below this (normalized determinant units: 1 is ideal).
constexpr double kEpsFloor = 1e-9;
// The starting eps makes the worst frame weigh as a frame of this determinant.
constexpr double kChiStart = 0.1;
// Outer iterations without a better (inverted count, smallest determinant)
// before the stage gives up.
constexpr int kPatience = 30;

// chi(D, eps) and its first two derivatives in D, without cancellation.
struct Chi {
  double c, c1, c2;
};
Chi chi_of(double d, double eps) {
  const double r = std::sqrt(eps * eps + d * d);
  const double r_minus_d = d >= 0 ? eps * eps / (r + d) : r - d;
  const double c = d >= 0 ? 0.5 * (d + r) : eps * eps / (2.0 * r_minus_d);
  return {c, c / r, c * r_minus_d / (r * r * r)};
}

// One frame's barrier f(J).
double frame_barrier(const Eigen::Matrix3d& j, double eps, double lambda) {
  const double t = j.squaredNorm();
  const double d = j.determinant();
  const double c = chi_of(d, eps).c;
  return t / std::cbrt(c * c) + lambda * (d * d + 1.0) / c;
}

struct Untangler {
  // Inputs.
  const StageInput& in;
  std::vector<Eigen::Vector3d>& x;
  // Parameters.
  double lambda = 1.0;
  double eps = 1.0;
  // Working state: per hex the target edge length, per vertex its (hex, lv)
  // incidences (CSR) and length scale, the vertices that may move.
  std::vector<double> hex_size;
  std::vector<int> inc_start;
  std::vector<std::array<int, 2>> inc;
  std::vector<double> vert_size;
  std::vector<int> movable;

  Untangler(const StageInput& input, std::vector<Eigen::Vector3d>& points)
      : in(input), x(points) {}

  std::array<Eigen::Vector3d, 8> corners(int h) const {
    std::array<Eigen::Vector3d, 8> p;
    for (int lv = 0; lv < 8; ++lv) p[lv] = x[in.mesh.hexes[h][lv]];
    return p;
  }

  // Energy of hex h, and its smallest normalized frame determinant.
  double hex_energy(int h, double& dmin) const {
    const auto p = corners(h);
    const double inv_s = 1.0 / hex_size[h];
    double e = 0;
    for (int k = 0; k < kHexNumFrames; ++k) {
      const Eigen::Matrix3d j = hex_frame_matrix(p, k) * inv_s;
      dmin = std::min(dmin, j.determinant());
      e += frame_barrier(j, eps, lambda);
    }
    return e;
  }

  double total_energy(double& dmin) const {
    dmin = std::numeric_limits<double>::infinity();
    double e = 0;
    for (int h = 0; h < in.mesh.nhexes(); ++h) e += hex_energy(h, dmin);
    return e;
  }

  // Energy of the frames that depend on vertex v, with v at `pos`; with
  // gradient and Hessian in pos when asked.
  double vertex_energy(int v, const Eigen::Vector3d& pos, Eigen::Vector3d* grad,
                       Eigen::Matrix3d* hess) const {
    double e = 0;
    if (grad) grad->setZero();
    if (hess) hess->setZero();
    for (int i = inc_start[v]; i < inc_start[v + 1]; ++i) {
      const int h = inc[i][0], lv = inc[i][1];
      auto p = corners(h);
      p[lv] = pos;
      const double inv_s = 1.0 / hex_size[h];
      for (int k = 0; k < kHexNumFrames; ++k) {
        if (!hex_frame_uses(k, lv)) continue;
        const Eigen::Matrix3d j = hex_frame_matrix(p, k) * inv_s;
        const double t = j.squaredNorm();
        const double d = j.determinant();
        const Chi ch = chi_of(d, eps);
        const double phi = 1.0 / std::cbrt(ch.c * ch.c);  // chi^(-2/3)
        const double psi = (d * d + 1.0) / ch.c;
        e += t * phi + lambda * psi;
        if (!grad) continue;
        // J = J0 + u g^T with u = pos / s: det J is affine in u with slope
        // a = cof(J) g, tr(J^T J) has gradient b = 2 J g and Hessian 2|g|^2 I.
        const Eigen::Vector3d& g = hex_frame_coeff(k, lv);
        const Eigen::Vector3d a = cofactor(j) * g;
        const Eigen::Vector3d b = 2.0 * j * g;
        const double phi1 = -(2.0 / 3.0) * phi / ch.c * ch.c1;
        const double phi2 = (10.0 / 9.0) * phi / (ch.c * ch.c) * ch.c1 * ch.c1 -
                            (2.0 / 3.0) * phi / ch.c * ch.c2;
        const double psi1 = 2.0 * d / ch.c - (d * d + 1.0) * ch.c1 / (ch.c * ch.c);
        const double psi2 = 2.0 / ch.c - 4.0 * d * ch.c1 / (ch.c * ch.c) +
                            (d * d + 1.0) * (2.0 * ch.c1 * ch.c1 / (ch.c * ch.c * ch.c) -
                                             ch.c2 / (ch.c * ch.c));
        const double s1 = t * phi1 + lambda * psi1;
        *grad += (phi * b + s1 * a) * inv_s;
        if (hess) {
          Eigen::Matrix3d hu = (t * phi2 + lambda * psi2) * (a * a.transpose()) +
                               phi1 * (a * b.transpose() + b * a.transpose());
          hu.diagonal().array() += 2.0 * g.squaredNorm() * phi;
          *hess += hu * (inv_s * inv_s);
        }
      }
    }
    return e;
  }

  // One damped Newton step for vertex v within its allowed directions.
  // Returns the change of the total energy (<= 0).
  double relax_vertex(int v) {
    const VertClass cls = in.classes.vert_class[v];
    const int entity = in.classes.vert_entity.empty() ? -1 : in.classes.vert_entity[v];
    const Eigen::Vector3d x0 = x[v];
    const VertexMotion motion = vertex_motion(cls, entity, in.surface, x0);
    if (motion.dims == 0) return 0;
    Eigen::Vector3d g;
    Eigen::Matrix3d hm;
    const double e0 = vertex_energy(v, x0, &g, &hm);
    if (!std::isfinite(e0) || !g.allFinite() || !hm.allFinite()) return 0;
    const int nd = motion.dims;
    const SmallMat basis = motion.basis.leftCols(nd);
    const SmallMat hr = basis.transpose() * hm * basis;
    const SmallVec gr = basis.transpose() * g;
    Eigen::SelfAdjointEigenSolver<SmallMat> eig(hr);
    if (eig.info() != Eigen::Success) return 0;
    SmallVec lam = eig.eigenvalues().cwiseAbs();
    const double lam_max = lam.maxCoeff();
    if (!(lam_max > 0)) return 0;
    for (int i = 0; i < nd; ++i) lam[i] = std::max(lam[i], 1e-6 * lam_max);
    const SmallMat& vecs = eig.eigenvectors();
    const SmallVec coef = vecs * (vecs.transpose() * gr).cwiseQuotient(lam);
    Eigen::Vector3d step = -(basis * coef);
    const double cap = 0.5 * vert_size[v];
    const double len = step.norm();
    if (!(len > 0)) return 0;
    if (len > cap) step *= cap / len;
    const double slope = g.dot(step);
    if (!(slope < 0)) return 0;
    double alpha = 1.0;
    for (int it = 0; it < 24; ++it, alpha *= 0.5) {
      Eigen::Vector3d cand = x0 + alpha * step;
      if (cls != VertClass::Interior) cand = vertex_project(cls, entity, in.surface, cand);
      const double e1 = vertex_energy(v, cand, nullptr, nullptr);
      const bool ok = cls == VertClass::Interior ? e1 <= e0 + 1e-4 * alpha * slope : e1 < e0;
      if (ok && std::isfinite(e1)) {
        x[v] = cand;
        return e1 - e0;
      }
    }
    return 0;
  }

  void setup() {
    const HexMesh& mesh = in.mesh;
    const int nv = mesh.nverts(), nh = mesh.nhexes();
    HF_ASSERT(static_cast<int>(x.size()) == nv);
    HF_ASSERT(static_cast<int>(in.classes.vert_class.size()) == nv);
    lambda = in.options.untangle_lambda;
    vert_size = vertex_mean_edge_length(mesh, x);
    double mean_size = 0;
    int nsized = 0;
    for (int v = 0; v < nv; ++v)
      if (vert_size[v] > 0) {
        mean_size += vert_size[v];
        ++nsized;
      }
    mean_size = nsized ? mean_size / nsized : 1.0;
    if (!(mean_size > 0)) mean_size = 1.0;
    hex_size.assign(nh, mean_size);
    for (int h = 0; h < nh; ++h) {
      double s = 0;
      for (int v : mesh.hexes[h]) s += vert_size[v];
      if (s > 0) hex_size[h] = s / 8.0;
    }
    for (int v = 0; v < nv; ++v)
      if (!(vert_size[v] > 0)) vert_size[v] = mean_size;
    inc_start.assign(nv + 1, 0);
    inc.clear();
    for (int v = 0; v < nv; ++v) {
      for (int i = in.topo.vert_hex_start[v]; i < in.topo.vert_hex_start[v + 1]; ++i) {
        const int h = in.topo.vert_hexes[i];
        inc.push_back({h, hex_local_vertex(mesh.hexes[h], v)});
      }
      inc_start[v + 1] = static_cast<int>(inc.size());
    }
    movable.clear();
    for (int v = 0; v < nv; ++v) {
      const VertClass c = in.classes.vert_class[v];
      const bool moves = c == VertClass::Interior || c == VertClass::Surface || c == VertClass::Feature;
      if (moves && !mesh.vert_is_locked(v) && inc_start[v + 1] > inc_start[v]) movable.push_back(v);
    }
  }
};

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
    int inverted = count_inverted(in.mesh, points, min_sj);
    if (inverted == 0) {
      result.note = "not needed: no inverted hex";
      return result;
    }
    Untangler u(in, points);
    u.setup();
    if (u.movable.empty()) {
      result.note = "nothing can move: " + std::to_string(inverted) + " inverted remain";
      return result;
    }

    double dmin = 0;
    u.eps = 1.0;
    u.total_energy(dmin);
    // Start so that the worst frame weighs like one of determinant kChiStart.
    u.eps = dmin < kChiStart ? 2.0 * std::sqrt(kChiStart * (kChiStart - dmin)) : kEpsFloor;
    double energy = u.total_energy(dmin);

    // The best state seen (fewest inverted, then highest min SJ) is what the
    // stage returns if it stops before untangling everything.
    std::vector<Eigen::Vector3d> best_points = points;
    int best_count = inverted;
    double best_sj = min_sj;
    auto finish = [&](StageResult& r) {
      if (inverted > best_count || (inverted == best_count && min_sj < best_sj)) {
        points = best_points;
        r.note += " (returned the best iteration: " + std::to_string(best_count) + " inverted)";
      }
      return r;
    };

    const int max_iter = std::max(0, in.options.untangle_max_iter);
    const int sweeps = std::max(1, in.options.untangle_sweeps);
    int best_inverted = inverted, since_best = 0;
    double best_dmin = dmin;
    for (int iter = 1; iter <= max_iter; ++iter) {
      const double e_prev = energy;
      for (int s = 0; s < sweeps; ++s) {
        double de = 0;
        for (int v : u.movable) de += u.relax_vertex(v);
        energy += de;
        if (-de <= 1e-4 * std::abs(energy)) break;
      }
      energy = u.total_energy(dmin);
      const double sigma = std::max(1.0 - energy / e_prev, 0.1);
      const double mu = (1.0 - sigma) * chi_of(dmin, u.eps).c;
      u.eps = dmin < mu ? std::max(kEpsFloor, 2.0 * std::sqrt(mu * (mu - dmin))) : kEpsFloor;
      inverted = count_inverted(in.mesh, points, min_sj);
      result.iterations = iter;
      if (inverted < best_count || (inverted == best_count && min_sj > best_sj)) {
        best_points = points;
        best_count = inverted;
        best_sj = min_sj;
      }

      Progress pr;
      pr.stage = "untangle";
      pr.iteration = iter;
      pr.max_iter = max_iter;
      pr.min_sj = min_sj;
      pr.inverted = inverted;
      if (in.progress && !in.progress(pr)) {
        result.cancelled = true;
        result.note = "cancelled: " + std::to_string(inverted) + " inverted remain";
        return finish(result);
      }
      if (inverted == 0 && (dmin >= in.options.untangle_min_det || u.eps <= kEpsFloor)) {
        result.note = "untangled";
        return result;
      }
      if (inverted < best_inverted || (inverted == best_inverted && dmin > best_dmin + 1e-12)) {
        best_inverted = inverted;
        best_dmin = dmin;
        since_best = 0;
      } else if (++since_best >= kPatience) {
        result.note = "stopped: no progress, " + std::to_string(inverted) + " inverted remain";
        return finish(result);
      }
      energy = u.total_energy(dmin);
    }
    result.note = inverted == 0 ? "untangled (iteration limit)"
                                : "iteration limit: " + std::to_string(inverted) + " inverted remain";
    return finish(result);
  }
};

}  // namespace

std::unique_ptr<Stage> make_untangle_stage() { return std::make_unique<UntangleStage>(); }

}  // namespace hexframe
