// solve_spd: one sparse symmetric positive definite solve, A x = b.
//
// Input : A, square, symmetric, positive definite (column-major, compressed),
//         either both triangles stored or, with options.lower_only, only its
//         lower triangle with the diagonal (half the memory; the frame stage
//         stores its systems so); b of the same size; x, the warm start on
//         entry (resized to zero when its size does not match).
// Output: x, the solution; SolveInfo says which solver ran, its iterations,
//         the final relative residual |b - A x| / |b|, and whether
//         options.should_stop stopped it.
// Method: systems with at most options.direct_max_unknowns unknowns use a
//         sparse direct Cholesky (SimplicialLDLT); larger ones use conjugate
//         gradients (the same recurrence and stopping test as Eigen's
//         ConjugateGradient: |r|^2 < tol^2 |b|^2, warm-started from x) with
//         the chosen preconditioner: Diagonal (Jacobi), BlockJacobi3 (the
//         inverse of each 3x3 diagonal block of dofs 3k..3k+2 for
//         k < options.blocks3, Jacobi on the other dofs; falls back to Jacobi
//         for a block that is not positive definite), or IncompleteCholesky
//         (Eigen's, AMD ordering, automatic diagonal shift; falls back to
//         Jacobi when that factor cannot be built). See TOOLCHAIN.md: a
//         direct solve of a 3D-sized system is minutes, CG is milliseconds.
//         options.should_stop, when set, is called once per CG iteration;
//         true stops the solve at the current iterate (stopped = true).
//         Deterministic: fixed summation order. With lower_only, CG's
//         product A p runs in four column ranges of about equal nonzeros,
//         on options.pool when one is given; the ranges depend on A only,
//         so the result has the same bits on any number of threads.
// Bad input: a size mismatch between A and b throws hexframe::Error. A matrix
//         that is not SPD is not detected up front: the direct solver reports
//         failure, CG stops at max_iterations; both give converged = false.
// Cost  : direct O(fill-in), CG O(nnz * iterations).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <string>

namespace hexframe {

class WorkerPool;

enum class Preconditioner { Diagonal, BlockJacobi3, SymmetricGaussSeidel, IncompleteCholesky };

struct SolveOptions {
  Preconditioner preconditioner = Preconditioner::Diagonal;
  double tolerance = 1e-9;          // CG: stop when |b - A x| / |b| <= tolerance
  int max_iterations = 2000;        // CG iteration cap
  int direct_max_unknowns = 1000;   // at most this many unknowns: direct solve
  bool lower_only = false;          // A holds its lower triangle only
  int blocks3 = 0;                  // BlockJacobi3: dofs [0, 3 blocks3) in 3x3 blocks
  WorkerPool* pool = nullptr;       // CG's product with lower_only runs on it (same bits)
  std::function<bool()> should_stop;  // polled every CG iteration; true stops
};

struct SolveInfo {
  std::string method;       // "ldlt", "cg+ichol", "cg+block3" or "cg+diag"
  int iterations = 0;       // CG iterations (1 for the direct solve)
  double residual = 0;      // final |b - A x| / |b| (0 when b = 0)
  bool converged = false;
  bool stopped = false;     // should_stop returned true
};

SolveInfo solve_spd(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& b,
                    Eigen::VectorXd& x, const SolveOptions& options = {});

// y = A x for A stored as in solve_spd (lower_only: the lower triangle, in
// the column ranges of CG's product, so the bits are those CG sees).
void spd_multiply(const Eigen::SparseMatrix<double>& A, bool lower_only, const Eigen::VectorXd& x,
                  Eigen::VectorXd& y);

}  // namespace hexframe
