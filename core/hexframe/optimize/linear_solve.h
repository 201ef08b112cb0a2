// solve_spd: one sparse symmetric positive definite solve, A x = b.
//
// Input : A, square, symmetric, positive definite, both triangles stored
//         (column-major, compressed); b of the same size; x, the warm start on
//         entry (resized to zero when its size does not match).
// Output: x, the solution; SolveInfo says which solver ran, its iterations and
//         the final relative residual |b - A x| / |b|.
// Method: systems with at most options.direct_max_unknowns unknowns use a
//         sparse direct Cholesky (SimplicialLDLT); larger ones use conjugate
//         gradients preconditioned by an incomplete Cholesky factor (Eigen's
//         IncompleteCholesky, AMD ordering, automatic diagonal shift), falling
//         back to the diagonal (Jacobi) preconditioner when that factor cannot
//         be built, warm-started from x. See TOOLCHAIN.md: a direct solve of a
//         3D-sized system is minutes, CG is milliseconds.
// Bad input: a size mismatch between A and b throws hexframe::Error. A matrix
//         that is not SPD is not detected up front: the direct solver reports
//         failure, CG stops at max_iterations; both give converged = false.
// Cost  : direct O(fill-in), CG O(nnz * iterations).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

namespace hexframe {

enum class Preconditioner { Diagonal, IncompleteCholesky };

struct SolveOptions {
  Preconditioner preconditioner = Preconditioner::Diagonal;
  double tolerance = 1e-9;          // CG: stop when |b - A x| / |b| <= tolerance
  int max_iterations = 2000;        // CG iteration cap
  int direct_max_unknowns = 1000;   // at most this many unknowns: direct solve
};

struct SolveInfo {
  std::string method;       // "ldlt", "cg+ichol" or "cg+diag"
  int iterations = 0;       // CG iterations (1 for the direct solve)
  double residual = 0;      // final |b - A x| / |b| (0 when b = 0)
  bool converged = false;
};

SolveInfo solve_spd(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& b,
                    Eigen::VectorXd& x, const SolveOptions& options = {});

}  // namespace hexframe
