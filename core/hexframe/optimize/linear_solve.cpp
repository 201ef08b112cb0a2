#include "hexframe/optimize/linear_solve.h"

#include <Eigen/Cholesky>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "hexframe/util/error.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

namespace {

using Eigen::SparseMatrix;
using Eigen::VectorXd;

// y = A x for A stored as its lower triangle, in kProductBlocks column
// ranges of about equal nonzeros that may run on different threads. A column
// j adds A(i, j) x_j to every row i > j: rows of its own range directly,
// rows of later ranges into its range's spill vector, added afterwards in
// range order. The ranges depend on A only, so the bits of y do not depend
// on the thread count (one thread runs the same ranges in turn).
constexpr int kProductBlocks = 4;
constexpr int kRowChunk = 1 << 16;
// Entries per range of CG's vector updates on the pool.
constexpr int kVectorChunk = 1 << 13;

class LowerProduct {
 public:
  LowerProduct(const SparseMatrix<double>& A, WorkerPool* pool) : A_(A), pool_(pool) {
    const int n = static_cast<int>(A.outerSize());
    const int* outer = A.outerIndexPtr();
    const long long nnz = outer[n];
    start_.assign(kProductBlocks + 1, n);
    start_[0] = 0;
    for (int b = 1; b < kProductBlocks; ++b) {
      const long long target = nnz * b / kProductBlocks;
      start_[b] = static_cast<int>(std::lower_bound(outer, outer + n, target) - outer);
      start_[b] = std::max(start_[b], start_[b - 1]);
    }
    // Indexed by row (only rows >= the range's end are used): a spill that
    // starts at the range's end would need a pointer before its array.
    spill_.resize(kProductBlocks);
    for (int b = 0; b + 1 < kProductBlocks; ++b) spill_[b].resize(n);
  }

  void apply(const VectorXd& x, VectorXd& y) {
    const int n = static_cast<int>(A_.outerSize());
    y.resize(n);
    auto block = [&](int b) {
      const int* outer = A_.outerIndexPtr();
      const int* inner = A_.innerIndexPtr();
      const double* val = A_.valuePtr();
      const double* xp = x.data();
      double* yp = y.data();
      const int lo = start_[b], hi = start_[b + 1];
      std::fill(yp + lo, yp + hi, 0.0);
      double* sp = spill_[b].data();  // rows i >= hi (empty for the last range)
      if (!spill_[b].empty()) std::fill(sp + hi, sp + n, 0.0);
      for (int j = lo; j < hi; ++j) {
        const double xj = xp[j];
        double sum = 0;
        int k = outer[j];
        const int end = outer[j + 1];
        // Rows are sorted and >= j: the diagonal, when stored, comes first.
        if (k < end && inner[k] == j) sum += val[k++] * xj;
        for (; k < end; ++k) {
          const int i = inner[k];
          const double v = val[k];
          (i < hi ? yp : sp)[i] += v * xj;
          sum += v * xp[i];
        }
        yp[j] += sum;
      }
    };
    auto reduce = [&](int r0, int r1) {
      double* yp = y.data();
      for (int b = 0; b + 1 < kProductBlocks; ++b) {
        const int hi = start_[b + 1];
        const double* sp = spill_[b].data();
        for (int i = std::max(r0, hi); i < r1; ++i) yp[i] += sp[i];
      }
    };
    if (pool_ && pool_->size() > 1) {
      pool_->run(kProductBlocks, 1, [&](int, int b, int e) {
        for (int k = b; k < e; ++k) block(k);
      });
      pool_->run(n, kRowChunk, [&](int, int b, int e) { reduce(b, e); });
    } else {
      for (int b = 0; b < kProductBlocks; ++b) block(b);
      reduce(0, n);
    }
  }

 private:
  const SparseMatrix<double>& A_;
  WorkerPool* pool_;
  std::vector<int> start_;
  std::vector<std::vector<double>> spill_;
};

double relative_residual(const SparseMatrix<double>& A, bool lower, const VectorXd& b,
                         const VectorXd& x) {
  VectorXd ax;
  spd_multiply(A, lower, x, ax);
  const double nb = b.norm();
  if (nb == 0) return ax.norm();
  return (b - ax).norm() / nb;
}

// z = M^{-1} r for the preconditioners of solve_spd.
class Precond {
 public:
  virtual ~Precond() = default;
  virtual void apply(const VectorXd& r, VectorXd& z) const = 0;
};

// The diagonal of A (both storages keep it); 1 where it is zero, as Eigen's
// DiagonalPreconditioner.
VectorXd inverse_diagonal(const SparseMatrix<double>& A) {
  VectorXd d = VectorXd::Ones(A.cols());
  for (int j = 0; j < A.outerSize(); ++j)
    for (SparseMatrix<double>::InnerIterator it(A, j); it; ++it)
      if (it.row() == j) {
        if (it.value() != 0) d[j] = 1.0 / it.value();
        break;
      }
  return d;
}

class DiagonalPrecond final : public Precond {
 public:
  explicit DiagonalPrecond(const SparseMatrix<double>& A) : inv_(inverse_diagonal(A)) {}
  void apply(const VectorXd& r, VectorXd& z) const override { z = inv_.cwiseProduct(r); }

 private:
  VectorXd inv_;
};

class BlockJacobiPrecond final : public Precond {
 public:
  BlockJacobiPrecond(const SparseMatrix<double>& A, int blocks3)
      : nb_(std::min<int>(blocks3, static_cast<int>(A.cols()) / 3)),
        inv_(inverse_diagonal(A)),
        blocks_(nb_) {
    for (int k = 0; k < nb_; ++k) {
      Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
      for (int c = 0; c < 3; ++c)
        for (SparseMatrix<double>::InnerIterator it(A, 3 * k + c); it; ++it) {
          const int r = static_cast<int>(it.row()) - 3 * k;
          if (r < 0 || r >= 3) continue;
          B(r, c) = it.value();
          B(c, r) = it.value();  // lower storage has (r >= c) only; full has both, equal
        }
      Eigen::LLT<Eigen::Matrix3d> llt(B);
      if (llt.info() == Eigen::Success) {
        blocks_[k] = llt.solve(Eigen::Matrix3d::Identity());
      } else {
        blocks_[k] = Eigen::Matrix3d::Zero();
        for (int c = 0; c < 3; ++c) blocks_[k](c, c) = inv_[3 * k + c];
      }
    }
  }
  void apply(const VectorXd& r, VectorXd& z) const override {
    z = inv_.cwiseProduct(r);
    for (int k = 0; k < nb_; ++k) z.segment<3>(3 * k) = blocks_[k] * r.segment<3>(3 * k);
  }

 private:
  int nb_;
  VectorXd inv_;
  std::vector<Eigen::Matrix3d> blocks_;
};

// Symmetric Gauss-Seidel: M = (D + L) D^-1 (D + L)^T, L the strictly lower
// triangle. Both sweeps run over the columns of the lower triangle (a
// forward column-oriented substitution, a backward one by column dot
// products), so one application costs about two lower-triangle products.
// SPD when the diagonal is positive; a zero or negative diagonal entry
// falls back to 1 as in the Jacobi case (never for an SPD A).
class GaussSeidelPrecond final : public Precond {
 public:
  GaussSeidelPrecond(const SparseMatrix<double>& A, bool lower_only) {
    if (!lower_only) {
      own_ = A.triangularView<Eigen::Lower>();
      own_.makeCompressed();
    }
    L_ = lower_only ? &A : &own_;
    const int n = static_cast<int>(L_->cols());
    d_ = VectorXd::Ones(n);
    for (int j = 0; j < n; ++j) {
      const int k = L_->outerIndexPtr()[j];
      if (k < L_->outerIndexPtr()[j + 1] && L_->innerIndexPtr()[k] == j && L_->valuePtr()[k] > 0)
        d_[j] = L_->valuePtr()[k];
    }
  }
  void apply(const VectorXd& r, VectorXd& z) const override {
    const int n = static_cast<int>(L_->cols());
    const int* outer = L_->outerIndexPtr();
    const int* inner = L_->innerIndexPtr();
    const double* val = L_->valuePtr();
    // (D + L) y = r, into z.
    z = r;
    for (int j = 0; j < n; ++j) {
      const double yj = z[j] / d_[j];
      z[j] = yj;
      for (int k = outer[j]; k < outer[j + 1]; ++k)
        if (inner[k] != j) z[inner[k]] -= val[k] * yj;
    }
    // (D + L)^T z = D y, in place (entry j is read before it is written).
    for (int j = n - 1; j >= 0; --j) {
      double s = d_[j] * z[j];
      for (int k = outer[j]; k < outer[j + 1]; ++k)
        if (inner[k] != j) s -= val[k] * z[inner[k]];
      z[j] = s / d_[j];
    }
  }

 private:
  SparseMatrix<double> own_;
  const SparseMatrix<double>* L_ = nullptr;
  VectorXd d_;
};

class IcholPrecond final : public Precond {
 public:
  // Eigen's factor reads the lower triangle through a selfadjoint view, so
  // both storages work.
  explicit IcholPrecond(const SparseMatrix<double>& A) { ic_.compute(A); }
  bool ok() const { return ic_.info() == Eigen::Success; }
  void apply(const VectorXd& r, VectorXd& z) const override { z = ic_.solve(r); }

 private:
  Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>> ic_;
};

// Eigen's conjugate_gradient recurrence, with a stop hook.
SolveInfo run_cg(const SparseMatrix<double>& A, const VectorXd& b, VectorXd& x,
                 const SolveOptions& options, const Precond& precond, const char* method) {
  SolveInfo info;
  info.method = method;
  const bool lower = options.lower_only;
  const double rhs_norm2 = b.squaredNorm();
  if (rhs_norm2 == 0) {
    x.setZero();
    info.converged = true;
    return info;
  }
  const VectorXd x0 = x;
  VectorXd residual, tmp;
  std::unique_ptr<LowerProduct> product;
  if (lower) product = std::make_unique<LowerProduct>(A, options.pool);
  // The vector updates element by element on the pool (the same bits in any
  // split); the dot products stay serial, in Eigen's order.
  const int n = static_cast<int>(b.size());
  auto elementwise = [&](const std::function<void(int, int)>& f) {
    if (options.pool && options.pool->size() > 1 && n > kVectorChunk)
      options.pool->run(n, kVectorChunk, [&](int, int lo, int hi) { f(lo, hi - lo); });
    else
      f(0, n);
  };
  auto multiply = [&](const VectorXd& v, VectorXd& out) {
    if (product) product->apply(v, out);
    else out.noalias() = A * v;
  };
  multiply(x, tmp);
  residual = b - tmp;
  const double threshold = std::max(options.tolerance * options.tolerance * rhs_norm2,
                                    (std::numeric_limits<double>::min)());
  double residual_norm2 = residual.squaredNorm();
  int i = 0;
  if (residual_norm2 >= threshold) {
    VectorXd p, z;
    precond.apply(residual, p);
    double abs_new = residual.dot(p);
    while (i < options.max_iterations) {
      if (options.should_stop && options.should_stop()) {
        info.stopped = true;
        break;
      }
      multiply(p, tmp);
      const double alpha = abs_new / p.dot(tmp);
      elementwise([&](int b, int m) {
        x.segment(b, m) += alpha * p.segment(b, m);
        residual.segment(b, m) -= alpha * tmp.segment(b, m);
      });
      residual_norm2 = residual.squaredNorm();
      if (residual_norm2 < threshold) break;
      precond.apply(residual, z);
      const double abs_old = abs_new;
      abs_new = residual.dot(z);
      const double beta = abs_new / abs_old;
      elementwise([&](int b, int m) { p.segment(b, m) = z.segment(b, m) + beta * p.segment(b, m); });
      ++i;
    }
  }
  info.iterations = i;
  if (!x.allFinite()) {
    x = x0;
    info.converged = false;
    info.residual = std::numeric_limits<double>::infinity();
    return info;
  }
  info.residual = std::sqrt(residual_norm2 / rhs_norm2);
  info.converged = !info.stopped && info.residual <= options.tolerance;
  return info;
}

}  // namespace

void spd_multiply(const SparseMatrix<double>& A, bool lower_only, const VectorXd& x, VectorXd& y) {
  if (!lower_only) {
    y.noalias() = A * x;
    return;
  }
  LowerProduct(A, nullptr).apply(x, y);
}

SolveInfo solve_spd(const SparseMatrix<double>& A, const VectorXd& b, VectorXd& x,
                    const SolveOptions& options) {
  if (A.rows() != A.cols() || A.rows() != b.size())
    throw Error("solve_spd: matrix is " + std::to_string(A.rows()) + "x" +
                std::to_string(A.cols()) + ", right-hand side has " + std::to_string(b.size()) +
                " entries");
  if (!A.isCompressed()) throw Error("solve_spd: the matrix must be compressed");
  if (x.size() != b.size()) x = VectorXd::Zero(b.size());
  if (b.size() == 0) {
    SolveInfo none;
    none.method = "none";
    none.converged = true;
    return none;
  }

  if (A.rows() <= options.direct_max_unknowns) {
    // SimplicialLDLT reads the lower triangle only: both storages work.
    Eigen::SimplicialLDLT<SparseMatrix<double>, Eigen::Lower> ldlt(A);
    SolveInfo info;
    info.method = "ldlt";
    info.iterations = 1;
    if (ldlt.info() == Eigen::Success) {
      VectorXd sol = ldlt.solve(b);
      if (ldlt.info() == Eigen::Success && sol.allFinite()) {
        x = sol;
        info.residual = relative_residual(A, options.lower_only, b, x);
        info.converged = info.residual <= std::max(options.tolerance, 1e-8);
        return info;
      }
    }
    // Not positive definite enough for LDLT: fall through to CG.
  }

  if (options.preconditioner == Preconditioner::IncompleteCholesky) {
    IcholPrecond ic(A);
    if (ic.ok()) {
      SolveInfo info = run_cg(A, b, x, options, ic, "cg+ichol");
      if (std::isfinite(info.residual)) return info;
    }
  }
  if (options.preconditioner == Preconditioner::SymmetricGaussSeidel)
    return run_cg(A, b, x, options, GaussSeidelPrecond(A, options.lower_only), "cg+sgs");
  if (options.preconditioner == Preconditioner::BlockJacobi3 && options.blocks3 > 0)
    return run_cg(A, b, x, options, BlockJacobiPrecond(A, options.blocks3), "cg+block3");
  return run_cg(A, b, x, options, DiagonalPrecond(A), "cg+diag");
}

}  // namespace hexframe
