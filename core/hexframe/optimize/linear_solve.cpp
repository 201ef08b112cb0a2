#include "hexframe/optimize/linear_solve.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include "hexframe/util/error.h"

namespace hexframe {

namespace {

double relative_residual(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& b,
                         const Eigen::VectorXd& x) {
  const double nb = b.norm();
  if (nb == 0) return (A * x).norm();
  return (b - A * x).norm() / nb;
}

template <class Preconditioner>
SolveInfo run_cg(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& b,
                 Eigen::VectorXd& x, const SolveOptions& options, const char* method,
                 bool* preconditioner_failed) {
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                           Preconditioner>
      cg;
  cg.setTolerance(options.tolerance);
  cg.setMaxIterations(options.max_iterations);
  cg.compute(A);
  SolveInfo info;
  info.method = method;
  if (cg.info() != Eigen::Success) {
    if (preconditioner_failed) *preconditioner_failed = true;
    return info;
  }
  Eigen::VectorXd sol = cg.solveWithGuess(b, x);
  info.iterations = static_cast<int>(cg.iterations());
  if (!sol.allFinite()) {
    if (preconditioner_failed) *preconditioner_failed = true;
    return info;
  }
  x = sol;
  info.residual = relative_residual(A, b, x);
  info.converged = cg.info() == Eigen::Success;
  return info;
}

}  // namespace

SolveInfo solve_spd(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& b,
                    Eigen::VectorXd& x, const SolveOptions& options) {
  if (A.rows() != A.cols() || A.rows() != b.size())
    throw Error("solve_spd: matrix is " + std::to_string(A.rows()) + "x" +
                std::to_string(A.cols()) + ", right-hand side has " + std::to_string(b.size()) +
                " entries");
  if (x.size() != b.size()) x = Eigen::VectorXd::Zero(b.size());
  if (b.size() == 0) return {"none", 0, 0, true};

  if (A.rows() <= options.direct_max_unknowns) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
    SolveInfo info;
    info.method = "ldlt";
    info.iterations = 1;
    if (ldlt.info() == Eigen::Success) {
      Eigen::VectorXd sol = ldlt.solve(b);
      if (ldlt.info() == Eigen::Success && sol.allFinite()) {
        x = sol;
        info.residual = relative_residual(A, b, x);
        info.converged = info.residual <= std::max(options.tolerance, 1e-8);
        return info;
      }
    }
    // Not positive definite enough for LDLT: fall through to CG.
  }

  if (options.preconditioner == Preconditioner::IncompleteCholesky) {
    bool failed = false;
    SolveInfo info =
        run_cg<Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>>(
            A, b, x, options, "cg+ichol", &failed);
    if (!failed) return info;
  }
  return run_cg<Eigen::DiagonalPreconditioner<double>>(A, b, x, options, "cg+diag", nullptr);
}

}  // namespace hexframe
