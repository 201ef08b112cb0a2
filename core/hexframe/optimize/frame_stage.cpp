#include "hexframe/optimize/frame_stage.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/numbering.h"
#include "hexframe/optimize/linear_solve.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/error.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// The preconditioner of the frame system's CG (linear_solve.h); measured in
// docs/FRAME_ENERGY.md "Solve".
constexpr Preconditioner kFramePreconditioner = Preconditioner::Diagonal;

// What the frame stage does with a vertex.
enum class Role : std::uint8_t {
  Constant,  // never moves: Fixed, Corner in Corners mode, of no hex, no entity
  Interior,  // rebuilt as the mean of its hexes' solved centers
  Surface,   // unknown; beta plane term; projected onto its patch
  Feature,   // unknown plus a; alpha line term; projected onto its curve
  Corner,    // unknown; alpha point term toward the input; reset to the input
};

// sum_k coef_k x_{local node k} + c: a frame point or vector as a function of
// the unknowns of one hex's local system.
struct Lin {
  static constexpr int kMax = 16;
  int n = 0;
  std::array<int, kMax> idx{};
  std::array<double, kMax> coef{};
  Vector3d c = Vector3d::Zero();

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

  void reset(int nodes) {
    m = nodes;
    K.setZero(3 * m, 3 * m);
    r.setZero(3 * m);
    constant = 0;
  }
  // w |a(x) - t|^2, the same coefficients on each coordinate.
  void add_iso(const Lin& a, const Vector3d& t, double w) {
    const Vector3d rhs = t - a.c;
    for (int i = 0; i < a.n; ++i) {
      const int ki = a.idx[i];
      const double wi = w * a.coef[i];
      r.segment<3>(3 * ki) += wi * rhs;
      for (int j = 0; j < a.n; ++j) {
        const int kj = a.idx[j];
        const double wij = wi * a.coef[j];
        for (int c = 0; c < 3; ++c) K(3 * ki + c, 3 * kj + c) += wij;
      }
    }
    constant += w * rhs.squaredNorm();
  }
  // w (u . a(x) - t)^2, a component along the unit direction u.
  void add_dir(const Lin& a, const Vector3d& u, double t, double w) {
    const double rhs = t - u.dot(a.c);
    const Matrix3d uu = u * u.transpose();
    for (int i = 0; i < a.n; ++i) {
      const int ki = a.idx[i];
      const double wi = w * a.coef[i];
      r.segment<3>(3 * ki) += (wi * rhs) * u;
      for (int j = 0; j < a.n; ++j)
        K.block<3, 3>(3 * ki, 3 * a.idx[j]) += (wi * a.coef[j]) * uu;
    }
    constant += w * rhs * rhs;
  }
};

Vector3d hex_center(const HexMesh& mesh, const std::vector<Vector3d>& p, int h) {
  Vector3d c = Vector3d::Zero();
  for (int v : mesh.hexes[h]) c += p[v];
  return c / 8.0;
}

Vector3d face_center(const HexMesh& mesh, const std::vector<Vector3d>& p, int h, int lf) {
  Vector3d c = Vector3d::Zero();
  for (int lv : kHexFaces[lf]) c += p[mesh.hexes[h][lv]];
  return c / 4.0;
}

// One run's frame system: which vertices are unknowns, the fixed sparsity
// pattern, and, per iteration, the targets and the assembled equations.
// Matrices are stored as their lower triangle only (with the diagonal):
// they are symmetric, and this halves the largest allocation of the stage.
// `stop`, when set, is polled every few thousand rows or hexes and every CG
// iteration; once it returns true, stopped() is true and the system must not
// be used further (the constructor, assemble and rebuild return early).
class FrameSystem {
 public:
  FrameSystem(const StageInput& in, std::function<bool()> stop);

  bool stopped() const { return stopped_; }
  // Targets and normal equations from the mesh at `p`; false when the mesh
  // has no length scale (every edge of zero length) or when stopped.
  bool assemble(const std::vector<Vector3d>& p);
  // The unknowns at the mesh assemble() was called with.
  const Eigen::VectorXd& current() const { return z0_; }
  double energy_at(const Eigen::VectorXd& z) const {
    Eigen::VectorXd az;
    spd_multiply(A_, true, z, az);
    return z.dot(az) - 2.0 * b_.dot(z) + constant_;
  }
  SolveInfo solve(Eigen::VectorXd& z) {
    SolveOptions so = solve_options();
    so.preconditioner = kFramePreconditioner;

    so.blocks3 = nnodes_;
    const SolveInfo info = solve_spd(A_, b_, z, so);
    if (info.stopped) stopped_ = true;
    return info;
  }
  // Vertex positions from solved unknowns z (see frame_stage.h, step 3);
  // `p` holds the current positions on entry.
  void rebuild(const Eigen::VectorXd& z, std::vector<Vector3d>& p);
  // Step control: where a hex valid in `cur` is inverted in `next`, or its
  // edge ratio falls below min(its ratio in `cur`, Options::min_edge_ratio),
  // its vertices' steps are halved (then undone) until none is. Returns how
  // many vertices had their step cut; *ratio_cuts, when given, receives how
  // many hexes broke the edge-ratio bound before any cut.
  int limit_steps(const std::vector<Vector3d>& cur, std::vector<Vector3d>& next,
                  int* ratio_cuts = nullptr) const;

 private:
  // The endpoint of frame vector (h, lf) in h's local nodes.
  Lin endpoint(int h, int lf, const std::vector<Vector3d>& p) const;
  int local_of(int h, int node) const {
    for (int k = hex_node_start_[h]; k < hex_node_start_[h + 1]; ++k)
      if (hex_node_list_[k] == node) return k - hex_node_start_[h];
    HF_ASSERT(false);
    return -1;
  }
  int hex_nnodes(int h) const { return hex_node_start_[h + 1] - hex_node_start_[h]; }
  // A_(row, col) += val for row >= col (the stored triangle); the entry is in
  // the fixed pattern.
  void add(int row, int col, double val) {
    if (row < col) std::swap(row, col);
    double* v = entry(A_, row, col);
    *v += val;
  }
  static double* entry(Eigen::SparseMatrix<double>& M, int row, int col) {
    const int* inner = M.innerIndexPtr();
    const int* lo = inner + M.outerIndexPtr()[col];
    const int* hi = inner + M.outerIndexPtr()[col + 1];
    const int* it = std::lower_bound(lo, hi, row);
    HF_ASSERT(it != hi && *it == row);
    return M.valuePtr() + (it - inner);
  }
  SolveOptions solve_options() {
    SolveOptions so;
    so.tolerance = in_.options.frame_solver_tolerance;
    so.lower_only = true;
    so.pool = pool_.get();
    if (stop_) so.should_stop = [this] { return poll(); };
    return so;
  }
  // The stop hook, every call; sets stopped_.
  bool poll() {
    if (!stopped_ && stop_ && stop_()) stopped_ = true;
    return stopped_;
  }
  // f(worker, i) for i in [0, n) on the pool, in blocks of kPollEvery items
  // between which the stop hook is polled (on this thread); false when it
  // said stop. Workers own disjoint outputs, so the result is the serial one.
  bool for_each_polled(int n, const std::function<void(int, int)>& f) {
    for (int b0 = 0; b0 < n; b0 += kPollEvery) {
      if (poll()) return false;
      const int b1 = std::min(n, b0 + kPollEvery);
      pool_->run(b1 - b0, kFootRange, [&](int w, int b, int e) {
        for (int i = b0 + b; i < b0 + e; ++i) f(w, i);
      });
    }
    return true;
  }
  // Surface and Feature vertices slide on the reference: foot(v, x) is the
  // closest point to x on v's patch or curve.
  bool slides(int v) const { return role_[v] == Role::Surface || role_[v] == Role::Feature; }
  SurfacePoint foot(int v, const Vector3d& x) const {
    const int e = in_.classes.vert_entity[v];
    return role_[v] == Role::Surface ? in_.surface.closest_on_patch(e, x) : in_.surface.closest_on_curve(e, x);
  }
  // Every kPollEvery-th call of tick(i) polls.
  bool tick(int i) { return (i & (kPollEvery - 1)) == 0 && poll(); }
  static constexpr int kPollEvery = 4096;
  void build_pattern();
  void build_rebuild_matrix();
  // False when every hex has zero mean edge length.
  bool compute_targets(const std::vector<Vector3d>& p);
  Vector3d boundary_normal(int q, const Vector3d& f, const std::vector<Vector3d>& p) const;
  void add_vertex_terms(int v, const std::vector<Vector3d>& p);
  // The local system of hex h (its frame, straightness, alignment and
  // regularization terms); writes z0_ of h only, so hexes may run side by side.
  void hex_terms(int h, const std::vector<Vector3d>& p, LocalSystem& ls);
  // Adds ls into A_ and b_ for the nodes k of h (the columns 3k..3k+2 and
  // b_'s rows) in block-interleaved part `part` of `parts`: parts write
  // disjoint entries. The constant is the caller's.
  void scatter(int h, const LocalSystem& ls, int part, int parts);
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
  // Unknowns: node k < nh is hex k's center, node nh + j the boundary vertex
  // node_vert_[j]; node k owns dofs 3k..3k+2; Feature vertex a-dofs follow.
  int nh_ = 0;
  int nnodes_ = 0;
  int ndofs_ = 0;
  std::vector<Role> role_;                  // per vertex
  std::vector<int> vert_node_;              // per vertex, its node or -1
  std::vector<int> node_vert_;              // per boundary node (index - nh)
  std::vector<int> vert_adof_;              // per vertex, its a-dof or -1
  std::function<bool()> stop_;
  bool stopped_ = false;
  // The solves' matrix products run on it (Options::threads; same bits on
  // any number of threads: optimize/linear_solve.h).
  std::unique_ptr<WorkerPool> pool_;
  // Per hex (CSR): its local nodes, itself first, then its neighbours and
  // its boundary unknowns.
  std::vector<int> hex_node_start_, hex_node_list_;
  std::vector<std::array<int, 6>> nbr_lf_;  // lf of the shared face in the neighbour
  // Reconstruction of the Interior vertices (docs/FRAME_ENERGY.md): index
  // among them, their edge neighbours, and the fixed matrix
  // sum_h (1/64) P_h^T P_h + lambda I of the least-squares fit.
  // Boundary edges with at least one unknown end, for the surface
  // membrane term on boundary displacements.
  std::vector<std::array<int, 2>> surface_edges_;
  std::vector<int> vert_int_;               // per vertex, its row or -1
  std::vector<int> int_vert_;               // per row, its vertex
  std::vector<int> adj_start_, adj_list_;   // per row (CSR), Interior edge neighbours (rows)
  Eigen::SparseMatrix<double> R_;
  double lambda_ = 0;
  // Working state, refilled by assemble().
  std::vector<std::array<double, 3>> extent_;  // smoothed, floored extent per hex direction
  std::vector<std::array<double, 6>> target_;  // L_{h,lf}
  std::vector<double> hex_scale_;              // mean extent per hex
  std::vector<double> vert_scale_;             // mean hex_scale_ of incident hexes
  Eigen::SparseMatrix<double> A_;
  std::vector<LocalSystem> local_;  // a chunk's local systems
  std::vector<SurfacePoint> foot_;  // per boundary node, its closest reference point
  Eigen::VectorXd b_;
  Eigen::VectorXd z0_;
  double constant_ = 0;
};

FrameSystem::FrameSystem(const StageInput& in, std::function<bool()> stop)
    : in_(in), stop_(std::move(stop)), pool_(std::make_unique<WorkerPool>(worker_threads(in.options.threads))) {
  const HexMesh& mesh = in.mesh;
  const HexTopology& topo = in.topo;
  const BoundaryClasses& cls = in.classes;
  const int nv = mesh.nverts();
  nh_ = mesh.nhexes();
  if (static_cast<int>(topo.hex_neighbor.size()) != nh_ ||
      static_cast<int>(topo.vert_is_boundary.size()) != nv)
    throw Error("frame stage: the topology was built for another mesh");
  if (static_cast<int>(cls.vert_class.size()) != nv ||
      static_cast<int>(cls.vert_entity.size()) != nv)
    throw Error("frame stage: boundary classes do not match the mesh (" +
                std::to_string(cls.vert_class.size()) + " classes for " + std::to_string(nv) +
                " vertices)");
  if (static_cast<int>(in.input_points.size()) != nv)
    throw Error("frame stage: input points do not match the mesh");

  const bool corners_mode = in.options.boundary.mode == BoundaryMode::Corners;
  role_.assign(nv, Role::Constant);
  vert_node_.assign(nv, -1);
  vert_adof_.assign(nv, -1);
  nnodes_ = nh_;
  for (int v = 0; v < nv; ++v) {
    const VertClass c = cls.vert_class[v];
    Role r = Role::Constant;
    if (topo.vert_nhexes(v) == 0 || c == VertClass::Fixed || mesh.vert_is_locked(v)) {
      r = Role::Constant;
    } else if (!topo.vert_is_boundary[v]) {
      r = Role::Interior;
    } else if (c == VertClass::Surface && cls.vert_entity[v] >= 0) {
      r = Role::Surface;
    } else if (c == VertClass::Feature && cls.vert_entity[v] >= 0) {
      r = Role::Feature;
    } else if (c == VertClass::Corner && !corners_mode) {
      r = Role::Corner;
    }
    role_[v] = r;
    if (r == Role::Surface || r == Role::Feature || r == Role::Corner) {
      vert_node_[v] = nnodes_++;
      node_vert_.push_back(v);
    }
  }
  ndofs_ = 3 * nnodes_;
  for (int v = 0; v < nv; ++v)
    if (role_[v] == Role::Feature) vert_adof_[v] = ndofs_++;

  nbr_lf_.assign(nh_, {-1, -1, -1, -1, -1, -1});
  hex_node_start_.assign(nh_ + 1, 0);
  hex_node_list_.reserve(static_cast<size_t>(nh_) * 7);
  for (int h = 0; h < nh_; ++h) {
    if (tick(h)) return;
    const size_t first = hex_node_list_.size();
    auto push = [&](int node) {
      if (std::find(hex_node_list_.begin() + first, hex_node_list_.end(), node) ==
          hex_node_list_.end())
        hex_node_list_.push_back(node);
    };
    hex_node_list_.push_back(h);
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      if (n >= 0) {
        for (int lf2 = 0; lf2 < 6; ++lf2)
          if (topo.hex_neighbor[n][lf2] == h) {
            nbr_lf_[h][lf] = lf2;
            break;
          }
        push(n);
      } else {
        for (int lv : kHexFaces[lf]) {
          const int node = vert_node_[mesh.hexes[h][lv]];
          if (node >= 0) push(node);
        }
      }
    }
    hex_node_start_[h + 1] = static_cast<int>(hex_node_list_.size());
  }
  hex_node_list_.shrink_to_fit();
  build_pattern();
  if (stopped_) return;

  for (const auto& q : topo.boundary)
    for (int i = 0; i < 4; ++i) {
      int a = q.verts[i], b = q.verts[(i + 1) % 4];
      if (a > b) std::swap(a, b);
      if (vert_node_[a] >= 0 || vert_node_[b] >= 0) surface_edges_.push_back({a, b});
    }
  std::sort(surface_edges_.begin(), surface_edges_.end());
  surface_edges_.erase(std::unique(surface_edges_.begin(), surface_edges_.end()),
                       surface_edges_.end());

  build_rebuild_matrix();
  if (stopped_) return;
  b_.setZero(ndofs_);
  z0_.setZero(ndofs_);
  extent_.resize(nh_);
  target_.resize(nh_);
  hex_scale_.resize(nh_);
  vert_scale_.resize(nv);
}

// The fixed pattern of A, lower triangle: every pair of nodes that share a
// hex, 3x3 blocks, plus each a-dof with its vertex's block. Built as CSC
// directly: the hexes of each node (counted, then filled), then per node the
// nodes >= it among those hexes' nodes, counted in a first pass and written
// in a second.
void FrameSystem::build_pattern() {
  std::vector<int> node_hex_start(nnodes_ + 1, 0);
  for (int node : hex_node_list_) ++node_hex_start[node + 1];
  for (int k = 0; k < nnodes_; ++k) node_hex_start[k + 1] += node_hex_start[k];
  std::vector<int> node_hexes(node_hex_start[nnodes_]);
  {
    std::vector<int> fill(node_hex_start.begin(), node_hex_start.end() - 1);
    for (int h = 0; h < nh_; ++h)
      for (int i = hex_node_start_[h]; i < hex_node_start_[h + 1]; ++i)
        node_hexes[fill[hex_node_list_[i]]++] = h;
  }
  auto adof_of = [&](int k) { return k >= nh_ ? vert_adof_[node_vert_[k - nh_]] : -1; };
  // Per worker: a stamp per node and the gathered list.
  struct Scratch {
    std::vector<int> mark, nbrs;
  };
  std::vector<Scratch> scratch(pool_->size());
  for (Scratch& sc : scratch) sc.mark.assign(nnodes_, -1);
  // The nodes l >= k sharing a hex with node k, sorted, into nbrs.
  auto gather = [&](int k, Scratch& sc) {
    sc.nbrs.clear();
    for (int i = node_hex_start[k]; i < node_hex_start[k + 1]; ++i) {
      const int h = node_hexes[i];
      for (int j = hex_node_start_[h]; j < hex_node_start_[h + 1]; ++j) {
        const int l = hex_node_list_[j];
        if (l >= k && sc.mark[l] != k) {
          sc.mark[l] = k;
          sc.nbrs.push_back(l);
        }
      }
    }
    std::sort(sc.nbrs.begin(), sc.nbrs.end());
  };
  // Pass 1: column sizes. Column 3k+c holds rows 3k+c..3k+2 of its own
  // block, the 3 rows of every other neighbour block, and its a-dof.
  std::vector<long long> col_size(ndofs_ + 1, 0);
  if (!for_each_polled(nnodes_, [&](int w, int k) {
        gather(k, scratch[w]);
        const long long others = 3 * (static_cast<long long>(scratch[w].nbrs.size()) - 1);
        const int extra = adof_of(k) >= 0 ? 1 : 0;
        for (int c = 0; c < 3; ++c) col_size[3 * k + c + 1] = (3 - c) + others + extra;
      }))
    return;
  for (int d = 3 * nnodes_; d < ndofs_; ++d) col_size[d + 1] = 1;
  for (int d = 0; d < ndofs_; ++d) col_size[d + 1] += col_size[d];
  const long long nnz = col_size[ndofs_];
  if (nnz > std::numeric_limits<int>::max())
    throw Error("frame stage: the system has " + std::to_string(nnz) +
                " nonzeros, more than this build's 32-bit indices can hold");
  A_ = Eigen::SparseMatrix<double>(ndofs_, ndofs_);
  A_.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = A_.outerIndexPtr();
  int* inner = A_.innerIndexPtr();
  for (int d = 0; d <= ndofs_; ++d) outer[d] = static_cast<int>(col_size[d]);
  std::vector<long long>().swap(col_size);
  for (Scratch& sc : scratch) std::fill(sc.mark.begin(), sc.mark.end(), -1);
  // Pass 2: rows (each node writes its own three columns), values zeroed
  // alongside so that their pages are first touched by both threads.
  double* val = A_.valuePtr();
  if (!for_each_polled(nnodes_, [&](int w, int k) {
        gather(k, scratch[w]);
        const int adof = adof_of(k);
        for (int c = 0; c < 3; ++c) {
          int pos = outer[3 * k + c];
          for (int l : scratch[w].nbrs)
            for (int r = (l == k ? c : 0); r < 3; ++r) inner[pos++] = 3 * l + r;
          if (adof >= 0) inner[pos++] = adof;
          HF_ASSERT(pos == outer[3 * k + c + 1]);
        }
        std::fill(val + outer[3 * k], val + outer[3 * k + 3], 0.0);
      }))
    return;
  for (int d = 3 * nnodes_; d < ndofs_; ++d) {
    inner[outer[d]] = d;
    val[outer[d]] = 0.0;
  }
  HF_ASSERT(A_.isCompressed());
}

// The rebuild's Interior vertices, their edge adjacency, and the fixed
// matrix R = sum_h (1/64) P_h^T P_h + lambda I (lower triangle, CSC built
// directly: entry (a, b) is lambda [a = b] + (hexes containing both) / 64).
void FrameSystem::build_rebuild_matrix() {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const int nv = mesh.nverts();
  vert_int_.assign(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (role_[v] == Role::Interior) {
      vert_int_[v] = static_cast<int>(int_vert_.size());
      int_vert_.push_back(v);
    }
  const int ni = static_cast<int>(int_vert_.size());
  {
    const std::vector<std::array<int, 2>> edges = mesh_edges(mesh);
    adj_start_.assign(ni + 1, 0);
    for (const auto& e : edges) {
      const int a = vert_int_[e[0]], b = vert_int_[e[1]];
      if (a >= 0 && b >= 0) {
        ++adj_start_[a + 1];
        ++adj_start_[b + 1];
      }
    }
    for (int j = 0; j < ni; ++j) adj_start_[j + 1] += adj_start_[j];
    adj_list_.resize(adj_start_[ni]);
    std::vector<int> fill(adj_start_.begin(), adj_start_.end() - 1);
    for (const auto& e : edges) {  // edges are sorted: each row's list comes out in the old order
      const int a = vert_int_[e[0]], b = vert_int_[e[1]];
      if (a >= 0 && b >= 0) {
        adj_list_[fill[a]++] = b;
        adj_list_[fill[b]++] = a;
      }
    }
  }
  if (poll()) return;
  lambda_ = in_.options.frame_rebuild_weight;
  // Per worker: a hex count per row and the gathered rows.
  struct Scratch {
    std::vector<int> count, rows;
  };
  std::vector<Scratch> scratch(pool_->size());
  for (Scratch& sc : scratch) sc.count.assign(ni, 0);
  auto gather = [&](int j, Scratch& sc) {  // rows >= j sharing a hex with row j, sorted; count[] = hexes
    sc.rows.clear();
    const int v = int_vert_[j];
    for (int k = topo.vert_hex_start[v]; k < topo.vert_hex_start[v + 1]; ++k)
      for (int u : mesh.hexes[topo.vert_hexes[k]]) {
        const int i = vert_int_[u];
        if (i < j) continue;
        if (sc.count[i]++ == 0) sc.rows.push_back(i);
      }
    std::sort(sc.rows.begin(), sc.rows.end());
  };
  std::vector<int> outer(ni + 1, 0);
  if (!for_each_polled(ni, [&](int w, int j) {
        gather(j, scratch[w]);
        outer[j + 1] = static_cast<int>(scratch[w].rows.size());
        for (int i : scratch[w].rows) scratch[w].count[i] = 0;
      }))
    return;
  for (int j = 0; j < ni; ++j) outer[j + 1] += outer[j];
  R_ = Eigen::SparseMatrix<double>(ni, ni);
  R_.resizeNonZeros(outer[ni]);
  std::copy(outer.begin(), outer.end(), R_.outerIndexPtr());
  int* inner = R_.innerIndexPtr();
  double* val = R_.valuePtr();
  for_each_polled(ni, [&](int w, int j) {
    Scratch& sc = scratch[w];
    gather(j, sc);
    int pos = outer[j];
    for (int i : sc.rows) {
      inner[pos] = i;
      // Each hex containing both vertices adds 1/64 once per ordered pair
      // of their corners; k/64 is exact, as was the sum of k triplets.
      val[pos] = sc.count[i] / 64.0 + (i == j ? lambda_ : 0.0);
      sc.count[i] = 0;
      ++pos;
    }
  });
}

bool FrameSystem::compute_targets(const std::vector<Vector3d>& p) {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  // Raw extents: distance between opposite face centers; mean edge lengths.
  std::vector<double> medge(nh_);
  for (int h = 0; h < nh_; ++h) {
    for (int d = 0; d < 3; ++d)
      extent_[h][d] = (face_center(mesh, p, h, 2 * d + 1) - face_center(mesh, p, h, 2 * d)).norm();
    double s = 0;
    for (const auto& e : kHexEdges) s += (p[mesh.hexes[h][e[0]]] - p[mesh.hexes[h][e[1]]]).norm();
    medge[h] = s / 12.0;
  }
  // Smoothing along frame lines: (2 self + the two line neighbours) / 4.
  for (int pass = 0; pass < in_.options.frame_length_smoothing; ++pass) {
    std::vector<std::array<double, 3>> next(nh_);
    for (int h = 0; h < nh_; ++h)
      for (int d = 0; d < 3; ++d) {
        double s = 2.0 * extent_[h][d];
        for (int lf = 2 * d; lf <= 2 * d + 1; ++lf) {
          const int n = topo.hex_neighbor[h][lf];
          s += (n >= 0 && nbr_lf_[h][lf] >= 0) ? extent_[n][nbr_lf_[h][lf] / 2] : extent_[h][d];
        }
        next[h][d] = s / 4.0;
      }
    extent_.swap(next);
  }
  // Floor: a fraction of the mean edge length around the hex.
  double global = 0;
  for (double m : medge) global += m;
  global = nh_ > 0 ? global / nh_ : 0.0;
  if (!(global > 0)) return false;
  for (int h = 0; h < nh_; ++h) {
    double s = medge[h];
    int count = 1;
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      if (n >= 0) {
        s += medge[n];
        ++count;
      }
    }
    const double floor_len =
        std::max(in_.options.frame_length_floor * s / count, 1e-6 * global);
    double mean = 0;
    for (int d = 0; d < 3; ++d) {
      extent_[h][d] = std::max(extent_[h][d], floor_len);
      mean += extent_[h][d];
    }
    hex_scale_[h] = mean / 3.0;
  }
  for (int h = 0; h < nh_; ++h)
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      const double own = extent_[h][lf / 2];
      target_[h][lf] =
          (n >= 0 && nbr_lf_[h][lf] >= 0) ? 0.5 * (own + extent_[n][nbr_lf_[h][lf] / 2]) : 0.5 * own;
    }
  for (int v = 0; v < mesh.nverts(); ++v) {
    double s = 0;
    const int k0 = topo.vert_hex_start[v], k1 = topo.vert_hex_start[v + 1];
    for (int k = k0; k < k1; ++k) s += hex_scale_[topo.vert_hexes[k]];
    vert_scale_[v] = k1 > k0 ? s / (k1 - k0) : 1.0;
  }
  return true;
}

Lin FrameSystem::endpoint(int h, int lf, const std::vector<Vector3d>& p) const {
  Lin e;
  const int n = in_.topo.hex_neighbor[h][lf];
  if (n >= 0) {
    e.add(local_of(h, n), 1.0);
    return e;
  }
  for (int lv : kHexFaces[lf]) {
    const int v = in_.mesh.hexes[h][lv];
    if (vert_node_[v] >= 0)
      e.add(local_of(h, vert_node_[v]), 0.25);
    else
      e.c += 0.25 * p[v];
  }
  return e;
}

Vector3d FrameSystem::boundary_normal(int q, const Vector3d& f,
                                      const std::vector<Vector3d>& p) const {
  const auto& cls = in_.classes;
  if (static_cast<int>(cls.quad_patch.size()) == in_.topo.nboundary() && cls.quad_patch[q] >= 0) {
    const Vector3d n = in_.surface.closest_on_patch(cls.quad_patch[q], f).direction;
    const double len = n.norm();
    if (len > 0.5 && std::isfinite(len)) return n / len;
  }
  const auto& vs = in_.topo.boundary[q].verts;
  const Vector3d n = (p[vs[2]] - p[vs[0]]).cross(p[vs[3]] - p[vs[1]]);
  const double len = n.norm();
  return len > 0 ? Vector3d(n / len) : Vector3d::Zero();
}

void FrameSystem::scatter(int h, const LocalSystem& ls, int part, int parts) {
  const int* nodes = hex_node_list_.data() + hex_node_start_[h];
  const int* outer = A_.outerIndexPtr();
  double* val = A_.valuePtr();
  for (int k = 0; k < ls.m; ++k) {
    const int gk = nodes[k];
    if ((gk / kScatterBlock) % parts != part) continue;
    b_.segment<3>(3 * gk) += ls.r.segment<3>(3 * k);
    for (int l = 0; l < ls.m; ++l) {
      const int gl = nodes[l];
      if (gl < gk) continue;  // upper triangle: not stored
      // Column 3gk+c holds rows 3gk+c..3gk+2, then the three rows of each
      // neighbour block in order (build_pattern): block gl's rows start c
      // places earlier in it than in column 3gk, so one search serves all
      // three columns.
      const int rel = gl == gk ? 0 : static_cast<int>(entry(A_, 3 * gl, 3 * gk) - val - outer[3 * gk]);
      for (int c = 0; c < 3; ++c) {
        const int r0 = gl == gk ? c : 0;
        double* v = val + outer[3 * gk + c] + (gl == gk ? 0 : rel - c);
        for (int r = r0; r < 3; ++r) *v++ += ls.K(3 * l + r, 3 * k + c);
      }
    }
  }
}

void FrameSystem::add_vertex_terms(int v, const std::vector<Vector3d>& p) {
  const Options& o = in_.options;
  const int k = vert_node_[v];
  const double L = vert_scale_[v];
  const double il2 = 1.0 / (L * L);
  const Vector3d& x = p[v];
  auto add_iso = [&](double w, const Vector3d& target) {  // w |x - target|^2 / L^2
    for (int c = 0; c < 3; ++c) add(3 * k + c, 3 * k + c, w * il2);
    b_.segment<3>(3 * k) += w * il2 * target;
    constant_ += w * il2 * target.squaredNorm();
  };
  add_iso(o.w_regularization, x);
  switch (role_[v]) {
    case Role::Surface: {  // beta ((n . x + d) / L)^2, d = -n . v_hat
      const SurfacePoint& sp = foot_[k - nh_];
      Vector3d n = sp.direction;
      if (!(n.norm() > 0.5)) break;
      n.normalize();
      const double t = n.dot(sp.point);
      const Matrix3d nn = n * n.transpose();
      for (int c = 0; c < 3; ++c)
        for (int r = c; r < 3; ++r) add(3 * k + r, 3 * k + c, o.beta * il2 * nn(r, c));
      b_.segment<3>(3 * k) += o.beta * il2 * t * n;
      constant_ += o.beta * il2 * t * t;
      break;
    }
    case Role::Feature: {  // alpha |(x - v_hat) / L - a t|^2 + a^2
      const SurfacePoint& sp = foot_[k - nh_];
      Vector3d t = sp.direction;
      const double tl = t.norm();
      t = tl > 0.5 ? Vector3d(t / tl) : Vector3d::Zero();
      const int ad = vert_adof_[v];
      const double il = 1.0 / L;
      for (int c = 0; c < 3; ++c) {
        add(3 * k + c, 3 * k + c, o.alpha * il2);
        add(ad, 3 * k + c, -(o.alpha * il * t[c]));
      }
      add(ad, ad, o.alpha * t.squaredNorm() + 1.0);
      b_.segment<3>(3 * k) += o.alpha * il2 * sp.point;
      b_[ad] -= o.alpha * il * t.dot(sp.point);
      constant_ += o.alpha * il2 * sp.point.squaredNorm();
      break;
    }
    case Role::Corner:  // alpha |x - v_hat|^2 / L^2, v_hat the input position
      add_iso(o.alpha, in_.input_points[v]);
      break;
    default:
      HF_ASSERT(false);
  }
}

void FrameSystem::hex_terms(int h, const std::vector<Vector3d>& p, LocalSystem& ls) {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const Options& o = in_.options;
  std::array<Lin, 6> vec;       // frame vectors as functions of the unknowns
  std::array<Vector3d, 6> cur;  // the current frame vectors
  std::array<Lin, 6> svec;      // vec[lf] / L[lf]
  std::array<bool, 6> has_dir{};
  ls.reset(hex_nnodes(h));
  const Vector3d c = hex_center(mesh, p, h);
  z0_.segment<3>(3 * h) = c;
  const auto& L = target_[h];
  for (int lf = 0; lf < 6; ++lf) {
    Lin e = endpoint(h, lf, p);
    const int n = topo.hex_neighbor[h][lf];
    const Vector3d end = n >= 0 ? hex_center(mesh, p, n) : face_center(mesh, p, h, lf);
    e.add(0, -1.0);
    vec[lf] = e;
    cur[lf] = end - c;
    has_dir[lf] = cur[lf].norm() > 1e-12 * L[lf];
    if (has_dir[lf]) cur[lf].normalize();
    svec[lf] = vec[lf].scaled(1.0 / L[lf]);  // v / L, used by every term below
  }
  // E_o: <v_a / L_a, u_b> for every cross-direction pair, both factors in turn.
  if (o.w_orthogonality > 0)
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        for (int a = 2 * i; a <= 2 * i + 1; ++a)
          for (int b = 2 * j; b <= 2 * j + 1; ++b) {
            if (has_dir[b]) ls.add_dir(svec[a], cur[b], 0.0, 0.5 * o.w_orthogonality);
            if (has_dir[a]) ls.add_dir(svec[b], cur[a], 0.0, 0.5 * o.w_orthogonality);
          }
  // E_s: |v_- / L_- + v_+ / L_+|^2 per direction.
  if (o.w_straightness > 0)
    for (int d = 0; d < 3; ++d) {
      Lin s = svec[2 * d];
      s.add(vec[2 * d + 1], 1.0 / L[2 * d + 1]);
      ls.add_iso(s, Vector3d::Zero(), o.w_straightness);
    }
  // E_align: |(f - c) / L - n|^2 per boundary face.
  if (o.w_align > 0)
    for (int lf = 0; lf < 6; ++lf) {
      const int q = topo.hex_boundary[h][lf];
      if (q < 0) continue;
      const Vector3d nrm = boundary_normal(q, face_center(mesh, p, h, lf), p);
      if (nrm.squaredNorm() == 0) continue;
      ls.add_iso(svec[lf], nrm, o.w_align);
    }
  // Regularization: |c - c_cur|^2 / L^2.
  Lin self;
  self.add(0, 1.0 / hex_scale_[h]);
  ls.add_iso(self, c / hex_scale_[h], o.w_regularization);
}

bool FrameSystem::assemble(const std::vector<Vector3d>& p) {
  const HexMesh& mesh = in_.mesh;
  const Options& o = in_.options;
  if (!compute_targets(p)) return false;
  double* val = A_.valuePtr();
  pool_->run(static_cast<int>(A_.nonZeros()), kZeroRange,
             [&](int, int b, int e) { std::fill(val + b, val + e, 0.0); });
  b_.setZero();
  constant_ = 0;

  // The hexes' local systems in chunks: computed side by side, then
  // scattered by column ranges, every entry in hex order (the bits of a
  // serial assembly on any number of threads).
  const int nchunk = pool_->size() > 1 ? kAssembleChunk : 1;
  if (static_cast<int>(local_.size()) < nchunk) local_.resize(nchunk);
  for (int h0 = 0; h0 < nh_; h0 += nchunk) {
    if (tick(h0)) return false;
    const int h1 = std::min(nh_, h0 + nchunk);
    if (h1 - h0 == 1) {
      hex_terms(h0, p, local_[0]);
      scatter(h0, local_[0], 0, 1);
      constant_ += local_[0].constant;
      continue;
    }
    pool_->run(h1 - h0, kLocalRange, [&](int, int b, int e) {
      for (int i = b; i < e; ++i) hex_terms(h0 + i, p, local_[i]);
    });
    const int parts = pool_->size();
    pool_->run(parts, 1, [&](int, int b, int e) {
      for (int part = b; part < e; ++part)
        for (int h = h0; h < h1; ++h) scatter(h, local_[h - h0], part, parts);
    });
    for (int h = h0; h < h1; ++h) constant_ += local_[h - h0].constant;
  }
  // The boundary vertices' closest reference points side by side (the
  // reference surface is thread-safe), then their terms in vertex order.
  foot_.resize(node_vert_.size());
  pool_->run(static_cast<int>(node_vert_.size()), kFootRange, [&](int, int b, int e) {
    for (int j = b; j < e; ++j) {
      const int v = node_vert_[j];
      if (slides(v)) foot_[j] = foot(v, p[v]);
    }
  });
  for (int v = 0; v < mesh.nverts(); ++v) {
    const int k = vert_node_[v];
    if (k < 0) continue;
    z0_.segment<3>(3 * k) = p[v];
    if (vert_adof_[v] >= 0) z0_[vert_adof_[v]] = 0.0;
    add_vertex_terms(v, p);
  }
  // Surface membrane: w |d_a - d_b|^2 / L^2 over boundary edges, d = x - x_cur.
  const double ws = o.frame_surface_smoothing;
  if (ws > 0)
    for (const auto& e : surface_edges_) {
      const int ka = vert_node_[e[0]], kb = vert_node_[e[1]];
      const double L = 0.5 * (vert_scale_[e[0]] + vert_scale_[e[1]]);
      const double w = ws / (L * L);
      // residual (x_a - x_b) - (p_a - p_b), unknown ends only.
      const Vector3d t = p[e[0]] - p[e[1]];
      for (int c = 0; c < 3; ++c) {
        if (ka >= 0) add(3 * ka + c, 3 * ka + c, w);
        if (kb >= 0) add(3 * kb + c, 3 * kb + c, w);
        if (ka >= 0 && kb >= 0) add(3 * ka + c, 3 * kb + c, -w);
      }
      // Constant ends keep x = p, so the target of the unknown end is its p.
      const Vector3d ta = ka >= 0 && kb >= 0 ? Vector3d(t) : Vector3d(p[e[0]]);
      const Vector3d tb = ka >= 0 && kb >= 0 ? Vector3d(-t) : Vector3d(p[e[1]]);
      if (ka >= 0) b_.segment<3>(3 * ka) += w * ta;
      if (kb >= 0) b_.segment<3>(3 * kb) += w * tb;
      constant_ += w * (ka >= 0 && kb >= 0 ? t.squaredNorm()
                                            : (ka >= 0 ? p[e[0]] : p[e[1]]).squaredNorm());
    }
  return true;
}

void FrameSystem::rebuild(const Eigen::VectorXd& z, std::vector<Vector3d>& p) {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const std::vector<Vector3d> cur = p;
  // Boundary unknowns: solved, then projected back onto the reference
  // (vertices side by side: each writes its own p[v]).
  pool_->run(mesh.nverts(), kFootRange, [&](int, int vb, int ve) {
    for (int v = vb; v < ve; ++v) {
      if (slides(v))
        p[v] = foot(v, z.segment<3>(3 * vert_node_[v])).point;
      else if (role_[v] == Role::Corner)
        p[v] = in_.input_points[v];
    }
  });
  const int ni = static_cast<int>(int_vert_.size());
  if (ni == 0) return;
  // The paper's rule, x_v = mean of its hexes' centers, plus the offset
  // the current mesh has from that rule, smoothed over edge neighbours.
  std::vector<Vector3d> cur_center(nh_);
  for (int h = 0; h < nh_; ++h) cur_center[h] = hex_center(mesh, cur, h);
  std::vector<Vector3d> offset(ni), mean_new(ni);
  for (int j = 0; j < ni; ++j) {
    const int v = int_vert_[j];
    Vector3d mc = Vector3d::Zero(), mn = Vector3d::Zero();
    const int k0 = topo.vert_hex_start[v], k1 = topo.vert_hex_start[v + 1];
    for (int k = k0; k < k1; ++k) {
      mc += cur_center[topo.vert_hexes[k]];
      mn += z.segment<3>(3 * topo.vert_hexes[k]);
    }
    offset[j] = cur[v] - mc / (k1 - k0);
    mean_new[j] = mn / (k1 - k0);
  }
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(ni, 3);
  for (int j = 0; j < ni; ++j) {
    Vector3d o = offset[j];
    for (int a = adj_start_[j]; a < adj_start_[j + 1]; ++a) o += offset[adj_list_[a]];
    o /= static_cast<double>(1 + adj_start_[j + 1] - adj_start_[j]);
    rhs.row(j) = lambda_ * (mean_new[j] + o).transpose();
  }
  // The fit: the new mesh's hex centers should be the solved centers.
  for (int h = 0; h < nh_; ++h) {
    Vector3d t = z.segment<3>(3 * h);
    for (int v : mesh.hexes[h])
      if (vert_int_[v] < 0) t -= p[v] / 8.0;
    for (int v : mesh.hexes[h])
      if (vert_int_[v] >= 0) rhs.row(vert_int_[v]) += (t / 8.0).transpose();
  }
  const SolveOptions so = solve_options();
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd x(ni);
    for (int j = 0; j < ni; ++j) x[j] = cur[int_vert_[j]][c];
    const Eigen::VectorXd b = rhs.col(c);
    if (solve_spd(R_, b, x, so).stopped) return;
    for (int j = 0; j < ni; ++j) p[int_vert_[j]][c] = x[j];
  }
}

int FrameSystem::limit_steps(const std::vector<Vector3d>& cur, std::vector<Vector3d>& next,
                             int* ratio_cuts) const {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const int nv = mesh.nverts();
  const double ratio_floor = in_.options.min_edge_ratio;
  std::vector<double> sj_cur(nh_), sj_next(nh_), ratio_bound(nh_);
  auto corners = [&](const std::vector<Vector3d>& p, int h) {
    std::array<Vector3d, 8> c;
    for (int lv = 0; lv < 8; ++lv) c[lv] = p[mesh.hexes[h][lv]];
    return c;
  };
  // A hex is cut back when it was valid and inverts, or when its edge ratio
  // falls below min(its current ratio, Options::min_edge_ratio).
  auto violates = [&](int h) {
    const auto c = corners(next, h);
    sj_next[h] = hex_scaled_jacobian(c);
    if (sj_cur[h] > 0 && sj_next[h] <= 0) return 1;
    return hex_edge_ratio(c) < ratio_bound[h] ? 2 : 0;
  };
  std::vector<int> kind(nh_, 0);
  pool_->run(nh_, kHexRange, [&](int, int b, int e) {
    for (int h = b; h < e; ++h) {
      const auto c = corners(cur, h);
      sj_cur[h] = hex_scaled_jacobian(c);
      ratio_bound[h] = std::min(hex_edge_ratio(c), ratio_floor);
      kind[h] = violates(h);
    }
  });
  std::vector<int> bad;
  int nratio = 0;
  for (int h = 0; h < nh_; ++h)
    if (kind[h]) {
      bad.push_back(h);
      if (kind[h] == 2) ++nratio;
    }
  if (ratio_cuts) *ratio_cuts = nratio;
  const std::vector<Vector3d> target = next;
  std::vector<double> step(nv, 1.0);
  std::vector<int> stamp(nh_, -1), vstamp(nv, -1);
  int cut = 0;
  for (int round = 0; !bad.empty(); ++round) {
    std::vector<int> touched;
    for (int h : bad)
      for (int v : mesh.hexes[h]) {
        if (vstamp[v] == round || step[v] == 0.0 || next[v] == cur[v]) continue;
        vstamp[v] = round;
        if (step[v] == 1.0) ++cut;
        step[v] = round >= 4 ? 0.0 : 0.5 * step[v];
        Vector3d x = cur[v] + step[v] * (target[v] - cur[v]);
        if (slides(v)) x = foot(v, x).point;
        if (step[v] == 0.0) x = cur[v];
        next[v] = x;
        touched.push_back(v);
      }
    bad.clear();
    for (int v : touched)
      for (int k = topo.vert_hex_start[v]; k < topo.vert_hex_start[v + 1]; ++k) {
        const int h = topo.vert_hexes[k];
        if (stamp[h] == round) continue;
        stamp[h] = round;
        if (violates(h)) bad.push_back(h);
      }
    if (touched.empty()) break;
  }
  return cut;
}

// Lexicographic: fewer inverted hexes, then a higher minimum SJ.
bool better(int inv_a, double min_a, int inv_b, double min_b) {
  return inv_a < inv_b || (inv_a == inv_b && min_a > min_b);
}

class FrameStage final : public Stage {
 public:
  std::string name() const override { return "frame"; }
  StageResult run(const StageInput& in, std::vector<Vector3d>& points) override;
};

StageResult FrameStage::run(const StageInput& in, std::vector<Vector3d>& points) {
  StageResult result;
  const int max_iter = in.options.max_iter;
  if (max_iter <= 0 || in.mesh.nhexes() == 0) {
    result.note = max_iter <= 0 ? "not run: max_iter is 0" : "not run: no hexes";
    return result;
  }
  // Polled inside the iteration (construction, assembly, every CG
  // iteration): the pipeline answers from its time limit and earlier
  // cancellation, without calling the caller's progress callback.
  int it = 0;
  auto stop = [&]() {
    if (!in.progress) return false;
    Progress pr;
    pr.stage = "frame";
    pr.iteration = it;
    pr.max_iter = max_iter;
    pr.poll = true;
    return !in.progress(pr);
  };
  FrameSystem sys(in, stop);
  std::vector<Vector3d> best;
  int best_inv = 0;
  double best_min = 0;
  bool solver_ok = true;
  int cut_total = 0;
  int best_it = 1;
  bool stalled = false, handed_off = false;
  constexpr int kStall = 3;
  for (it = 1; it <= max_iter && !sys.stopped(); ++it) {
    if (!sys.assemble(points)) {
      if (!sys.stopped()) result.note = "not run: every edge has zero length";
      break;
    }
    Eigen::VectorXd z = sys.current();
    const auto ts = std::chrono::steady_clock::now();
    const SolveInfo info = sys.solve(z);
    result.solver_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    result.solver_iterations.push_back(info.iterations);
    if (sys.stopped()) break;
    solver_ok = solver_ok && info.converged;
    std::vector<Vector3d> next = points;
    sys.rebuild(z, next);
    if (sys.stopped()) break;
    QualityStats stats = quality_stats(in.mesh, next, 0, in.options.threads);
    if (in.options.frame_step_control) {
      // The controlled step wins only when it is better: on heavily
      // perturbed meshes, untangling may pass through inverting valid hexes.
      // Where it also undid collapsing edges, it wins unless it leaves more
      // hexes inverted: a higher min SJ bought by a collapsing edge is no gain.
      std::vector<Vector3d> controlled = next;
      int ratio_cuts = 0;
      const int cut = sys.limit_steps(points, controlled, &ratio_cuts);
      if (cut > 0) {
        QualityStats cs = quality_stats(in.mesh, controlled, 0, in.options.threads);
        if (ratio_cuts > 0 ? cs.inverted <= stats.inverted
                           : better(cs.inverted, cs.min_sj, stats.inverted, stats.min_sj)) {
          next.swap(controlled);
          stats = std::move(cs);
          cut_total += cut;
        }
      }
    }
    points.swap(next);
    result.iterations = it;
    if (best.empty() || better(stats.inverted, stats.min_sj, best_inv, best_min)) {
      if (!best.empty() && stats.inverted < best_inv) best_it = it;
      best = points;
      best_inv = stats.inverted;
      best_min = stats.min_sj;
    }
    Progress pr;
    pr.stage = "frame";
    pr.iteration = it;
    pr.max_iter = max_iter;
    pr.min_sj = stats.min_sj;
    pr.inverted = stats.inverted;
    if (in.progress && !in.progress(pr)) {
      result.cancelled = true;
      break;
    }
    if (stats.inverted == 0) break;
    // Few enough left for the untangler's local passes: each further
    // iteration here costs a whole-mesh solve for a handful of hexes.
    if (stats.inverted <= std::floor(in.options.frame_handoff_fraction * in.mesh.nhexes())) {
      handed_off = true;
      break;
    }
    // Stalled: the inverted count has not gone down for kStall iterations.
    if (it - best_it >= kStall) {
      stalled = true;
      break;
    }
  }
  if (sys.stopped()) result.cancelled = true;
  if (best.empty() && result.cancelled) result.note = "cancelled before the first iteration ended";
  if (!best.empty()) {
    points = best;
    if (result.note.empty()) {
      result.note = best_inv == 0 ? "no inverted hex" : std::to_string(best_inv) + " inverted remain";
      if (result.cancelled) result.note += ", cancelled";
      if (stalled) result.note += ", stopped: no fewer inverted in 3 iterations";
      if (handed_off) result.note += ", stopped: few enough left for the untangle stage";
      if (!solver_ok) result.note += ", a linear solve did not converge";
      if (cut_total > 0)
        result.note += ", step control shortened " + std::to_string(cut_total) + " vertex moves";
    }
  }
  return result;
}

}  // namespace

std::unique_ptr<Stage> make_frame_stage() { return std::make_unique<FrameStage>(); }

FrameEnergies frame_energies(const StageInput& in, const std::vector<Vector3d>& points) {
  const HexMesh& mesh = in.mesh;
  const HexTopology& topo = in.topo;
  FrameEnergies e;
  auto unit = [](const Vector3d& v, bool* ok) {
    const double n = v.norm();
    *ok = n > 0;
    return n > 0 ? Vector3d(v / n) : Vector3d::Zero();
  };
  for (int h = 0; h < mesh.nhexes(); ++h) {
    const Vector3d c = hex_center(mesh, points, h);
    std::array<Vector3d, 6> v, u;
    std::array<bool, 6> ok{};
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      v[lf] = (n >= 0 ? hex_center(mesh, points, n) : face_center(mesh, points, h, lf)) - c;
      u[lf] = unit(v[lf], &ok[lf]);
    }
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        for (int a = 2 * i; a <= 2 * i + 1; ++a)
          for (int b = 2 * j; b <= 2 * j + 1; ++b) {
            const double d = v[a].dot(v[b]);
            e.orthogonality += d * d;
            const double dc = u[a].dot(u[b]);
            e.orthogonality_cos += dc * dc;
          }
    for (int d = 0; d < 3; ++d)
      if (ok[2 * d] && ok[2 * d + 1]) {
        const double s = u[2 * d].dot(u[2 * d + 1]) + 1.0;
        e.straightness += s * s;
      }
    for (int lf = 0; lf < 6; ++lf) {
      const int q = topo.hex_boundary[h][lf];
      if (q < 0 || !ok[lf]) continue;
      const auto& cls = in.classes;
      if (static_cast<int>(cls.quad_patch.size()) != topo.nboundary() || cls.quad_patch[q] < 0)
        continue;
      const Vector3d n =
          in.surface.closest_on_patch(cls.quad_patch[q], face_center(mesh, points, h, lf)).direction;
      const double s = u[lf].dot(n) - 1.0;
      e.align += s * s;
    }
  }
  FrameSystem sys(in, {});
  if (sys.assemble(points)) e.linearized = sys.energy_at(sys.current());
  return e;
}

}  // namespace hexframe
