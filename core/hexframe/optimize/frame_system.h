// FrameSystem: one frame-stage run's sparse system (optimize/frame_stage.h,
// docs/FRAME_ENERGY.md), built once and refilled every iteration. Internal
// to the frame stage.
//
// Construction (O(hexes + nonzeros)): the unknowns (frame_terms.h), the
// fixed sparsity pattern of the energy's matrix A (every pair of nodes that
// share a hex, 3x3 blocks, plus each Feature a-dof with its vertex's block;
// lower triangle only, CSC) and the fixed matrix R of the rebuild's
// least-squares fit of the Interior vertices.
// assemble(p): the targets and the normal equations at the mesh p: the
//   hexes' local systems (frame_terms.h) scattered into A and b, every entry
//   in hex order, then the boundary unknowns' terms and the membrane in
//   vertex and edge order. O(hexes) plus a closest-point query per sliding
//   vertex.
// solve(z): CG on A z = b (optimize/linear_solve.h), warm-started at z.
// rebuild(z, p): vertex positions from the solved unknowns: boundary
//   unknowns projected back onto the reference (Corner: its input
//   position), Interior vertices by the least squares between "vertex =
//   mean of its hexes' solved centers" (plus the current mesh's smoothed
//   offset from that rule) and "the new hex centers are the solved ones"
//   (Options::frame_rebuild_weight): three CG solves with R.
// limit_steps(cur, next): Options::frame_step_control's shortening.
// Matrices are symmetric and stored as their lower triangle (with the
// diagonal): that halves the largest allocation of the stage.
// Threads (Options::threads): the hexes' local systems, their scatter (by
// column blocks), the closest-point queries, the step-limit scan and CG's
// matrix product run on a worker pool; the results have the same bits on
// any number of threads.
// `stop`, when set, is polled every few thousand rows or hexes and every CG
// iteration; once it returns true, stopped() is true and the system must not
// be used further (the constructor, assemble and rebuild return early).
// Bad input: topology, classes or input points of another mesh throw
// hexframe::Error (from the constructor).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <memory>
#include <vector>

#include "hexframe/optimize/frame_terms.h"
#include "hexframe/optimize/linear_solve.h"
#include "hexframe/optimize/stage.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {
namespace frame {

class FrameSystem {
 public:
  FrameSystem(const StageInput& in, std::function<bool()> stop);

  bool stopped() const { return stopped_; }
  // Targets and normal equations from the mesh at `p`; false when the mesh
  // has no length scale (every edge of zero length) or when stopped.
  bool assemble(const std::vector<Eigen::Vector3d>& p);
  // The unknowns at the mesh assemble() was called with.
  const Eigen::VectorXd& current() const { return z0_; }
  // The assembled energy at z.
  double energy_at(const Eigen::VectorXd& z) const;
  SolveInfo solve(Eigen::VectorXd& z);
  // Vertex positions from solved unknowns z (see frame_stage.h, step 3);
  // `p` holds the current positions on entry.
  void rebuild(const Eigen::VectorXd& z, std::vector<Eigen::Vector3d>& p);
  // Step control: where a hex valid in `cur` is inverted in `next`, or its
  // edge ratio falls below min(its ratio in `cur`, Options::min_edge_ratio),
  // its vertices' steps are halved (then undone) until none is. Returns how
  // many vertices had their step cut; *ratio_cuts, when given, receives how
  // many hexes broke the edge-ratio bound before any cut.
  int limit_steps(const std::vector<Eigen::Vector3d>& cur, std::vector<Eigen::Vector3d>& next,
                  int* ratio_cuts = nullptr) const;

 private:
  SolveOptions solve_options();
  // The stop hook, every call; sets stopped_.
  bool poll() {
    if (!stopped_ && stop_ && stop_()) stopped_ = true;
    return stopped_;
  }
  // Every kPollEvery-th call of tick(i) polls.
  bool tick(int i) { return (i & (kPollEvery - 1)) == 0 && poll(); }
  // f(worker, i) for i in [0, n) on the pool, in blocks of kPollEvery items
  // between which the stop hook is polled (on this thread); false when it
  // said stop. Workers own disjoint outputs, so the result is the serial one.
  bool for_each_polled(int n, const std::function<void(int, int)>& f);
  void build_pattern();
  void build_rebuild_matrix();
  void build_rebuild_adjacency();
  // Adds ls into A and b for the nodes k of h (the columns 3k..3k+2 and
  // b's rows) in block-interleaved part `part` of `parts`: parts write
  // disjoint entries. The constant is the caller's.
  void scatter(int h, const LocalSystem& ls, int part, int parts);
  // The hexes' local systems, scattered into eq_ (and their centers into z0_).
  bool assemble_hexes(const std::vector<Eigen::Vector3d>& p);
  // The boundary unknowns' terms (and their positions into z0_).
  void assemble_vertices(const std::vector<Eigen::Vector3d>& p);
  // The rebuild's right-hand sides (one column per coordinate).
  Eigen::MatrixXd rebuild_rhs(const Eigen::VectorXd& z, const std::vector<Eigen::Vector3d>& cur,
                              const std::vector<Eigen::Vector3d>& p) const;

  static constexpr int kPollEvery = 4096;
  // Hexes per chunk of the assembly (their local systems are held at once),
  // hexes per range of its first phase, nodes per block of its scatter.
  static constexpr int kAssembleChunk = 1024;
  static constexpr int kLocalRange = 32;
  static constexpr int kScatterBlock = 64;
  // Items per range of the per-vertex and per-node loops (closest-point
  // queries, pattern rows); hexes per range of the per-hex scans; matrix
  // entries per range when the values are zeroed.
  static constexpr int kFootRange = 256;
  static constexpr int kHexRange = 4096;
  static constexpr int kZeroRange = 1 << 16;

  // Inputs.
  const StageInput& in_;
  std::function<bool()> stop_;
  bool stopped_ = false;
  // The solves' matrix products run on it (Options::threads; same bits on
  // any number of threads: optimize/linear_solve.h).
  std::unique_ptr<WorkerPool> pool_;
  FrameUnknowns u_;
  // Reconstruction of the Interior vertices (docs/FRAME_ENERGY.md): index
  // among them, their edge neighbours, and the fixed matrix
  // R = sum_h (1/64) P_h^T P_h + lambda I of the least-squares fit.
  std::vector<int> vert_int_;               // per vertex, its row or -1
  std::vector<int> int_vert_;               // per row, its vertex
  std::vector<int> adj_start_, adj_list_;   // per row (CSR), Interior edge neighbours (rows)
  Eigen::SparseMatrix<double> R_;
  double lambda_ = 0;
  // Working state, refilled by assemble().
  FrameTargets targets_;
  FrameEquations eq_;
  std::vector<LocalSystem> local_;  // a chunk's local systems
  std::vector<SurfacePoint> foot_;  // per boundary node, its closest reference point
  Eigen::VectorXd z0_;
};

}  // namespace frame
}  // namespace hexframe
