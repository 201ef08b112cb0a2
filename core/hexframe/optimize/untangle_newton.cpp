#include "hexframe/optimize/untangle_newton.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "hexframe/optimize/hex_jacobian.h"
#include "hexframe/optimize/linear_solve.h"
#include "hexframe/optimize/untangle_barrier.h"
#include "hexframe/util/assert.h"

namespace hexframe {

namespace {

// Energies are summed in blocks of this many hexes, block sums in order.
constexpr int kEnergyBlock = 2048;
// Hexes whose local terms are computed on the pool before they are added
// into the matrix in hex order.
constexpr int kAssembleChunk = 1024;
// CG stops at this relative residual: an inexact Newton step, the line
// search makes up for the rest.
constexpr double kCgTolerance = 1e-3;
constexpr int kCgMaxIterations = 300;
// No vertex moves more than this fraction of its length scale per step.
constexpr double kStepCap = 0.5;
constexpr double kArmijo = 1e-4;
constexpr int kMaxHalvings = 30;

using LocalGrad = Eigen::Matrix<double, 24, 1>;
using LocalHess = Eigen::Matrix<double, 24, 24>;

// The gradient and PSD Hessian of hex h's energy in its 24 corner
// coordinates (see the header for the approximation).
void hex_terms(const std::array<Eigen::Vector3d, 8>& p, double inv_s, double eps, double lambda,
               LocalGrad& grad, LocalHess& hess) {
  grad.setZero();
  hess.setZero();
  const double inv_s2 = inv_s * inv_s;
  std::array<int, 8> used{};
  std::array<Eigen::Vector3d, 8> gc, w;
  for (int k = 0; k < kHexNumFrames; ++k) {
    const Eigen::Matrix3d j = hex_frame_matrix(p, k) * inv_s;
    const BarrierTerms bt = barrier_terms(j.squaredNorm(), j.determinant(), eps, lambda);
    const Eigen::Matrix3d a = cofactor(j);
    const Eigen::Matrix3d b = 2.0 * j;
    // Positive part of [[s2, phi1], [phi1, 0]]: lam_plus v v^T / |v|^2.
    const double lam_plus = 0.5 * (bt.s2 + std::sqrt(bt.s2 * bt.s2 + 4.0 * bt.phi1 * bt.phi1));
    const double v2 = lam_plus * lam_plus + bt.phi1 * bt.phi1;
    const double coef = v2 > 0 ? lam_plus / v2 : 0.0;
    int n = 0;
    for (int lv = 0; lv < 8; ++lv) {
      if (!hex_frame_uses(k, lv)) continue;
      const Eigen::Vector3d& g = hex_frame_coeff(k, lv);
      const Eigen::Vector3d ag = a * g, bg = b * g;
      grad.segment<3>(3 * lv) += (bt.phi * bg + bt.s1 * ag) * inv_s;
      used[n] = lv;
      gc[n] = g;
      w[n] = lam_plus * ag + bt.phi1 * bg;
      ++n;
    }
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        Eigen::Matrix3d blk = (coef * inv_s2) * (w[r] * w[c].transpose());
        blk.diagonal().array() += 2.0 * bt.phi * gc[r].dot(gc[c]) * inv_s2;
        hess.block<3, 3>(3 * used[r], 3 * used[c]) += blk;
      }
  }
}

}  // namespace

void BarrierNewton::set_free(const std::vector<int>& free_verts) {
  if (free_verts == free_ && !free_index_.empty()) return;
  free_ = free_verts;
  free_index_.assign(mesh_.nverts(), -1);
  const int n = static_cast<int>(free_.size());
  for (int i = 0; i < n; ++i) free_index_[free_[i]] = i;
  hexes_.clear();
  for (int v : free_)
    for (int i = topo_.vert_hex_start[v]; i < topo_.vert_hex_start[v + 1]; ++i)
      hexes_.push_back(topo_.vert_hexes[i]);
  std::sort(hexes_.begin(), hexes_.end());
  hexes_.erase(std::unique(hexes_.begin(), hexes_.end()), hexes_.end());
  // Per free vertex j, the free vertices i >= j sharing a hex with it: the
  // 3x3 blocks of column block j in the lower triangle.
  std::vector<std::vector<int>> below(n);
  for (int j = 0; j < n; ++j) {
    const int v = free_[j];
    for (int i = topo_.vert_hex_start[v]; i < topo_.vert_hex_start[v + 1]; ++i)
      for (int w : mesh_.hexes[topo_.vert_hexes[i]]) {
        const int fi = free_index_[w];
        if (fi >= j) below[j].push_back(fi);
      }
    std::sort(below[j].begin(), below[j].end());
    below[j].erase(std::unique(below[j].begin(), below[j].end()), below[j].end());
  }
  // The compressed arrays are written directly: inserting entry by entry
  // cost more than the whole Newton step.
  hess_.resize(3 * n, 3 * n);
  std::size_t nnz = 0;
  for (int j = 0; j < n; ++j) nnz += 9 * below[j].size() - 3;
  hess_.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = hess_.outerIndexPtr();
  int* inner = hess_.innerIndexPtr();
  int pos = 0;
  for (int j = 0; j < n; ++j)
    for (int c = 0; c < 3; ++c) {
      outer[3 * j + c] = pos;
      for (int i : below[j])
        for (int r = i == j ? c : 0; r < 3; ++r) inner[pos++] = 3 * i + r;
    }
  outer[3 * n] = pos;
  HF_ASSERT(static_cast<std::size_t>(pos) == nnz);
}

int BarrierNewton::entry(int row, int col) const {
  const int* inner = hess_.innerIndexPtr();
  const int* begin = inner + hess_.outerIndexPtr()[col];
  const int* end = inner + hess_.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(begin, end, row);
  HF_ASSERT(it != end && *it == row);
  return static_cast<int>(it - inner);
}

double BarrierNewton::energy(const std::vector<Eigen::Vector3d>& x, double eps, double lambda,
                             WorkerPool& pool) const {
  const int nh = static_cast<int>(hexes_.size());
  const int nblocks = (nh + kEnergyBlock - 1) / kEnergyBlock;
  std::vector<double> block_e(nblocks, 0.0);
  pool.run(nblocks, 1, [&](int, int b, int e) {
    for (int k = b; k < e; ++k) {
      double sum = 0;
      for (int i = k * kEnergyBlock; i < std::min(nh, (k + 1) * kEnergyBlock); ++i) {
        const int h = hexes_[i];
        std::array<Eigen::Vector3d, 8> p;
        for (int lv = 0; lv < 8; ++lv) p[lv] = x[mesh_.hexes[h][lv]];
        for (int f = 0; f < kHexNumFrames; ++f) {
          const Eigen::Matrix3d j = hex_frame_matrix(p, f) * inv_hex_size_[h];
          sum += barrier_value(j.squaredNorm(), j.determinant(), eps, lambda);
        }
      }
      block_e[k] = sum;
    }
  });
  double e = 0;
  for (double b : block_e) e += b;
  return e;
}

void BarrierNewton::assemble(const std::vector<Eigen::Vector3d>& x, double eps, double lambda,
                             WorkerPool& pool, Eigen::VectorXd& grad) {
  grad.setZero(3 * static_cast<int>(free_.size()));
  std::fill(hess_.valuePtr(), hess_.valuePtr() + hess_.nonZeros(), 0.0);
  const int nh = static_cast<int>(hexes_.size());
  std::vector<LocalGrad> lg(kAssembleChunk);
  std::vector<LocalHess> lh(kAssembleChunk);
  for (int c0 = 0; c0 < nh; c0 += kAssembleChunk) {
    const int c1 = std::min(nh, c0 + kAssembleChunk);
    pool.run(c1 - c0, 16, [&](int, int b, int e) {
      for (int i = b; i < e; ++i) {
        const int h = hexes_[c0 + i];
        std::array<Eigen::Vector3d, 8> p;
        for (int lv = 0; lv < 8; ++lv) p[lv] = x[mesh_.hexes[h][lv]];
        hex_terms(p, inv_hex_size_[h], eps, lambda, lg[i], lh[i]);
      }
    });
    double* val = hess_.valuePtr();
    for (int i = 0; i < c1 - c0; ++i) {
      const auto& hex = mesh_.hexes[hexes_[c0 + i]];
      for (int a = 0; a < 8; ++a) {
        const int fa = free_index_[hex[a]];
        if (fa < 0) continue;
        grad.segment<3>(3 * fa) += lg[i].segment<3>(3 * a);
        for (int b = 0; b < 8; ++b) {
          const int fb = free_index_[hex[b]];
          if (fb < 0 || fb > fa) continue;
          for (int c = 0; c < 3; ++c) {
            const int r0 = fa == fb ? c : 0;
            const int base = entry(3 * fa + r0, 3 * fb + c);
            for (int r = r0; r < 3; ++r) val[base + r - r0] += lh[i](3 * a + r, 3 * b + c);
          }
        }
      }
    }
  }
}

NewtonStepInfo BarrierNewton::step(std::vector<Eigen::Vector3d>& x, double eps, double lambda,
                                   const std::vector<double>& vert_size, WorkerPool& pool) {
  NewtonStepInfo info;
  const int n = static_cast<int>(free_.size());
  if (n == 0) return info;
  Eigen::VectorXd grad;
  assemble(x, eps, lambda, pool, grad);
  if (!grad.allFinite() || !(grad.squaredNorm() > 0)) return info;
  SolveOptions so;
  so.preconditioner = Preconditioner::BlockJacobi3;
  so.blocks3 = n;
  so.lower_only = true;
  so.tolerance = kCgTolerance;
  so.max_iterations = kCgMaxIterations;
  so.pool = &pool;
  Eigen::VectorXd dir = Eigen::VectorXd::Zero(3 * n);
  const SolveInfo si = solve_spd(hess_, -grad, dir, so);
  info.cg_iterations = si.iterations;
  double slope = grad.dot(dir);
  if (!dir.allFinite() || !(slope < 0)) return info;
  double alpha = 1.0;
  for (int i = 0; i < n; ++i) {
    const double len = dir.segment<3>(3 * i).norm();
    const double cap = kStepCap * vert_size[free_[i]];
    if (len * alpha > cap) alpha = cap / len;
  }
  std::vector<Eigen::Vector3d> x0(n);
  for (int i = 0; i < n; ++i) x0[i] = x[free_[i]];
  const double e0 = energy(x, eps, lambda, pool);
  for (int it = 0; it < kMaxHalvings; ++it, alpha *= 0.5) {
    for (int i = 0; i < n; ++i) x[free_[i]] = x0[i] + alpha * dir.segment<3>(3 * i);
    const double e1 = energy(x, eps, lambda, pool);
    if (std::isfinite(e1) && e1 <= e0 + kArmijo * alpha * slope) {
      info.energy_change = e1 - e0;
      info.moved = true;
      return info;
    }
  }
  for (int i = 0; i < n; ++i) x[free_[i]] = x0[i];
  return info;
}

}  // namespace hexframe
