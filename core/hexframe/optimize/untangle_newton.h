// untangle_newton: one global Newton step of the untangler's barrier
// (optimize/untangle_barrier.h) over a set of free vertices.
//
// Input : the mesh and its topology, the per-hex 1 / target edge length,
//         eps and lambda of the barrier, the free vertices (they move in all
//         three directions; every other vertex stays), each free vertex's
//         length scale, a worker pool.
// Output: `x` moved along the step the line search accepted; step() returns
//         the change of the energy of the hexes around the free vertices
//         (<= 0; 0 when no step decreases it).
// Method: the gradient and a positive semidefinite Hessian of the energy of
//         every hex that has a free vertex are assembled in 3x3 blocks
//         (per frame, the second derivative of det is dropped and the
//         2x2 coefficient matrix of the cof(J), 2 J directions is clipped
//         to its positive part, so that each frame's matrix is PSD);
//         optimize/linear_solve.h's CG with 3x3 block Jacobi (a direct
//         Cholesky for small systems) solves for the step; the step is
//         scaled so that no vertex moves more than half its length scale,
//         then halved until the energy decreases by Armijo's rule.
// Deterministic: per-hex terms are computed on the pool and summed in hex
//         order; energies are summed in fixed blocks; CG's sums are fixed
//         (linear_solve.h). Same bits on any thread count and in wasm.
// Cost  : O(hexes around the free vertices) per assembly, plus CG.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

struct NewtonStepInfo {
  double energy_change = 0;  // <= 0
  int cg_iterations = 0;
  bool moved = false;        // a step was accepted
};

class BarrierNewton {
 public:
  BarrierNewton(const HexMesh& mesh, const HexTopology& topo, const std::vector<double>& inv_hex_size)
      : mesh_(mesh), topo_(topo), inv_hex_size_(inv_hex_size) {}

  // The free vertices (ascending indices); rebuilds the sparsity pattern
  // when they differ from the last call's.
  void set_free(const std::vector<int>& free_verts);
  const std::vector<int>& free_verts() const { return free_; }

  NewtonStepInfo step(std::vector<Eigen::Vector3d>& x, double eps, double lambda,
                      const std::vector<double>& vert_size, WorkerPool& pool);

 private:
  double energy(const std::vector<Eigen::Vector3d>& x, double eps, double lambda, WorkerPool& pool) const;
  void assemble(const std::vector<Eigen::Vector3d>& x, double eps, double lambda, WorkerPool& pool,
                Eigen::VectorXd& grad);
  int entry(int row, int col) const;  // index of (row, col) in hess_'s values

  const HexMesh& mesh_;
  const HexTopology& topo_;
  const std::vector<double>& inv_hex_size_;
  std::vector<int> free_;           // free vertex indices
  std::vector<int> free_index_;     // per vertex, its index in free_, or -1
  std::vector<int> hexes_;          // hexes with a free vertex, ascending
  Eigen::SparseMatrix<double> hess_;  // lower triangle, 3x3 blocks
};

}  // namespace hexframe
