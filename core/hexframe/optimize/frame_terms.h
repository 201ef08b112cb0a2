// frame_terms: the frame stage's unknowns and the terms of its linearized
// energy (optimize/frame_stage.h, docs/FRAME_ENERGY.md), as quadratic forms
// in those unknowns. Internal to the frame stage; frame_system.h assembles
// them into one sparse system and frame_stage.cpp iterates.
//
// FrameUnknowns (build_frame_unknowns): which vertices the stage moves and
//   how (FrameRole), and the numbering of the unknowns: node k < nhexes is
//   hex k's center, node nhexes + j the boundary vertex node_vert[j]; node k
//   owns dofs 3k..3k+2; each Feature vertex's scalar a-dof follows them. Per
//   hex its local nodes (itself, its face neighbours, the unknown vertices
//   of its boundary faces), and the boundary edges with an unknown end.
//   Throws hexframe::Error when the topology or classes were built for
//   another mesh. O(hexes).
// FrameTargets (frame_targets): from the mesh at p, per hex its extents
//   between opposite face centers, smoothed along frame lines
//   (Options::frame_length_smoothing passes) and floored
//   (Options::frame_length_floor x the local mean edge length), the target
//   length L_{h,lf} of each frame vector, and the length scales per hex and
//   per vertex that make every term dimensionless. False when every edge
//   has zero length. O(hexes x smoothing passes).
// frame_hex_terms: one hex's orthogonality, straightness, alignment and
//   regularization terms as a LocalSystem over its local nodes (3 dofs
//   each): energy = x^T K x - 2 r^T x + constant. O(local nodes^2); hexes
//   are independent (the frame stage runs them side by side).
// frame_vertex_terms: one boundary unknown's regularization and conformity
//   term (beta plane term for Surface, alpha line term with its a-dof for
//   Feature, alpha point term for Corner), added into a FrameEquations.
// frame_membrane_terms: the surface membrane w |d_a - d_b|^2 / L^2 over the
//   boundary edges (d = x - x_cur), added into a FrameEquations. O(edges).
// Terms are added entry by entry in a fixed order, so the assembled system
// has the same bits however the hexes are distributed over threads.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "hexframe/analysis/reference_surface.h"
#include "hexframe/optimize/stage.h"
#include "hexframe/util/assert.h"

namespace hexframe {
namespace frame {

// What the frame stage does with a vertex.
enum class FrameRole : std::uint8_t {
  Constant,  // never moves: Fixed, Corner in Corners mode, of no hex, no entity
  Interior,  // rebuilt as the mean of its hexes' solved centers
  Surface,   // unknown; beta plane term; projected onto its patch
  Feature,   // unknown plus a; alpha line term; projected onto its curve
  Corner,    // unknown; alpha point term toward the input; reset to the input
};

struct FrameUnknowns {
  int nh = 0;      // hexes (their centers are nodes 0..nh-1)
  int nnodes = 0;  // hex centers and boundary unknowns
  int ndofs = 0;   // 3 per node, then one per Feature vertex
  std::vector<FrameRole> role;  // per vertex
  std::vector<int> vert_node;   // per vertex, its node or -1
  std::vector<int> node_vert;   // per boundary node (index - nh)
  std::vector<int> vert_adof;   // per vertex, its a-dof or -1
  // Per hex (CSR): its local nodes, itself first, then its neighbours and
  // its boundary unknowns.
  std::vector<int> hex_node_start, hex_node_list;
  std::vector<std::array<int, 6>> nbr_lf;  // lf of the shared face in the neighbour
  // Boundary edges (sorted vertex pairs, a < b) with at least one unknown
  // end, for the surface membrane term.
  std::vector<std::array<int, 2>> surface_edges;

  int hex_nnodes(int h) const { return hex_node_start[h + 1] - hex_node_start[h]; }
  // The position of `node` among h's local nodes (it must be one).
  int local_of(int h, int node) const {
    for (int k = hex_node_start[h]; k < hex_node_start[h + 1]; ++k)
      if (hex_node_list[k] == node) return k - hex_node_start[h];
    HF_ASSERT(false);
    return -1;
  }
  // Surface and Feature vertices slide on the reference.
  bool slides(int v) const { return role[v] == FrameRole::Surface || role[v] == FrameRole::Feature; }
};

// The unknowns of `in` (see above). `stop(h)` is called for every hex while
// the local nodes are listed; when it returns true the build stops and
// returns false (u is then unusable).
bool build_frame_unknowns(const StageInput& in, const std::function<bool(int)>& stop,
                          FrameUnknowns& u);

// The closest point to x on sliding vertex v's patch (Surface) or curve
// (Feature).
SurfacePoint frame_foot(const StageInput& in, const FrameUnknowns& u, int v,
                        const Eigen::Vector3d& x);

// Mean of hex h's eight vertices, and of the four of its local face lf.
Eigen::Vector3d frame_hex_center(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& p, int h);
Eigen::Vector3d frame_face_center(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& p, int h,
                                  int lf);

struct FrameTargets {
  std::vector<std::array<double, 3>> extent;  // smoothed, floored extent per hex direction
  std::vector<std::array<double, 6>> target;  // L_{h,lf}
  std::vector<double> hex_scale;              // mean extent per hex
  std::vector<double> vert_scale;             // mean hex_scale of incident hexes (1: no hex)
};

// The targets of the mesh at p; false when every hex has zero mean edge
// length (t is then partly filled).
bool frame_targets(const StageInput& in, const FrameUnknowns& u, const std::vector<Eigen::Vector3d>& p,
                   FrameTargets& t);

// sum_k coef_k x_{local node k} + c: a frame point or vector as a function of
// the unknowns of one hex's local system.
struct Lin {
  static constexpr int kMax = 16;
  int n = 0;
  std::array<int, kMax> idx{};
  std::array<double, kMax> coef{};
  Eigen::Vector3d c = Eigen::Vector3d::Zero();

  void add(int k, double a) {
    for (int i = 0; i < n; ++i)
      if (idx[i] == k) {
        coef[i] += a;
        return;
      }
    HF_ASSERT(n < kMax);
    idx[n] = k;
    coef[n++] = a;
  }
  void add(const Lin& o, double s) {
    for (int i = 0; i < o.n; ++i) add(o.idx[i], s * o.coef[i]);
    c += s * o.c;
  }
  Lin scaled(double s) const {
    Lin r = *this;
    for (int i = 0; i < n; ++i) r.coef[i] *= s;
    r.c *= s;
    return r;
  }
};

// The normal equations of one hex's terms over its m local nodes (3 dofs
// each): energy = x^T K x - 2 r^T x + constant.
struct LocalSystem {
  int m = 0;
  Eigen::MatrixXd K;
  Eigen::VectorXd r;
  double constant = 0;

  void reset(int nodes);
  // w |a(x) - t|^2, the same coefficients on each coordinate.
  void add_iso(const Lin& a, const Eigen::Vector3d& t, double w);
  // w (u . a(x) - t)^2, a component along the unit direction u.
  void add_dir(const Lin& a, const Eigen::Vector3d& u, double t, double w);
};

// The local system of hex h at the mesh p (its frame, straightness,
// alignment and regularization terms).
void frame_hex_terms(const StageInput& in, const FrameUnknowns& u, const FrameTargets& t, int h,
                     const std::vector<Eigen::Vector3d>& p, LocalSystem& ls);

// The whole system's quadratic energy z^T A z - 2 b^T z + constant, A
// stored as its lower triangle (with the diagonal) in a fixed pattern.
struct FrameEquations {
  Eigen::SparseMatrix<double> A;
  Eigen::VectorXd b;
  double constant = 0;

  // A(row, col) += val for row >= col (the stored triangle); the entry must
  // be in the pattern.
  void add(int row, int col, double val) {
    if (row < col) std::swap(row, col);
    *entry(A, row, col) += val;
  }
  static double* entry(Eigen::SparseMatrix<double>& M, int row, int col);
};

// Boundary unknown v's terms at the mesh p; `foot` is v's closest
// reference point (Surface, Feature; unused for Corner).
void frame_vertex_terms(const StageInput& in, const FrameUnknowns& u, const FrameTargets& t, int v,
                        const SurfacePoint& foot, const std::vector<Eigen::Vector3d>& p,
                        FrameEquations& eq);

// The surface membrane over u.surface_edges at the mesh p
// (Options::frame_surface_smoothing; nothing when it is 0).
void frame_membrane_terms(const StageInput& in, const FrameUnknowns& u, const FrameTargets& t,
                          const std::vector<Eigen::Vector3d>& p, FrameEquations& eq);

}  // namespace frame
}  // namespace hexframe
