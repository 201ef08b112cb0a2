#include "hexframe/optimize/frame_stage.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/numbering.h"
#include "hexframe/optimize/linear_solve.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/error.h"

namespace hexframe {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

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
class FrameSystem {
 public:
  explicit FrameSystem(const StageInput& in);

  // Targets and normal equations from the mesh at `p`; false when the mesh
  // has no length scale (every edge of zero length).
  bool assemble(const std::vector<Vector3d>& p);
  // The unknowns at the mesh assemble() was called with.
  const Eigen::VectorXd& current() const { return z0_; }
  double energy_at(const Eigen::VectorXd& z) const {
    return z.dot(A_ * z) - 2.0 * b_.dot(z) + constant_;
  }
  SolveInfo solve(Eigen::VectorXd& z) const {
    SolveOptions so;
    so.tolerance = in_.options.frame_solver_tolerance;
    return solve_spd(A_, b_, z, so);
  }
  // Vertex positions from solved unknowns z (see frame_stage.h, step 3);
  // `p` holds the current positions on entry.
  void rebuild(const Eigen::VectorXd& z, std::vector<Vector3d>& p) const;
  // Step control: where a hex valid in `cur` is inverted in `next`, its
  // vertices' steps are halved (then undone) until no valid hex inverts.
  // Returns how many vertices had their step cut.
  int limit_steps(const std::vector<Vector3d>& cur, std::vector<Vector3d>& next) const;

 private:
  // The endpoint of frame vector (h, lf) in h's local nodes.
  Lin endpoint(int h, int lf, const std::vector<Vector3d>& p) const;
  int local_of(int h, int node) const {
    const auto& nodes = hex_nodes_[h];
    for (int k = 0; k < static_cast<int>(nodes.size()); ++k)
      if (nodes[k] == node) return k;
    HF_ASSERT(false);
    return -1;
  }
  // False when every hex has zero mean edge length.
  bool compute_targets(const std::vector<Vector3d>& p);
  Vector3d boundary_normal(int q, const Vector3d& f, const std::vector<Vector3d>& p) const;
  void add_vertex_terms(int v, const std::vector<Vector3d>& p);
  void scatter(int h, const LocalSystem& ls);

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
  std::vector<std::vector<int>> hex_nodes_; // per hex: itself, neighbours, boundary unknowns
  std::vector<std::array<int, 6>> nbr_lf_;  // lf of the shared face in the neighbour
  // Reconstruction of the Interior vertices (docs/FRAME_ENERGY.md): index
  // among them, their edge neighbours, and the fixed matrix
  // sum_h (1/64) P_h^T P_h + lambda I of the least-squares fit.
  // Boundary edges with at least one unknown end, for the surface
  // membrane term on boundary displacements.
  std::vector<std::array<int, 2>> surface_edges_;
  std::vector<int> vert_int_;               // per vertex, its row or -1
  std::vector<int> int_vert_;               // per row, its vertex
  std::vector<std::vector<int>> vert_adj_;  // per row, Interior edge neighbours (rows)
  Eigen::SparseMatrix<double> R_;
  double lambda_ = 0;
  // Working state, refilled by assemble().
  std::vector<std::array<double, 3>> extent_;  // smoothed, floored extent per hex direction
  std::vector<std::array<double, 6>> target_;  // L_{h,lf}
  std::vector<double> hex_scale_;              // mean extent per hex
  std::vector<double> vert_scale_;             // mean hex_scale_ of incident hexes
  Eigen::SparseMatrix<double> A_;
  Eigen::VectorXd b_;
  Eigen::VectorXd z0_;
  double constant_ = 0;
};

FrameSystem::FrameSystem(const StageInput& in) : in_(in) {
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
  hex_nodes_.resize(nh_);
  for (int h = 0; h < nh_; ++h) {
    auto& nodes = hex_nodes_[h];
    nodes.push_back(h);
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      if (n >= 0) {
        for (int lf2 = 0; lf2 < 6; ++lf2)
          if (topo.hex_neighbor[n][lf2] == h) {
            nbr_lf_[h][lf] = lf2;
            break;
          }
        if (std::find(nodes.begin(), nodes.end(), n) == nodes.end()) nodes.push_back(n);
      } else {
        for (int lv : kHexFaces[lf]) {
          const int node = vert_node_[mesh.hexes[h][lv]];
          if (node >= 0 && std::find(nodes.begin(), nodes.end(), node) == nodes.end())
            nodes.push_back(node);
        }
      }
    }
  }

  // Fixed pattern: every pair of nodes that share a hex, 3x3 blocks, plus
  // each a-dof with its vertex's block.
  std::vector<std::vector<int>> adj(nnodes_);
  for (int h = 0; h < nh_; ++h)
    for (int a : hex_nodes_[h])
      for (int b : hex_nodes_[h]) adj[a].push_back(b);
  for (auto& list : adj) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  Eigen::VectorXi sizes(ndofs_);
  for (int k = 0; k < nnodes_; ++k) {
    const int extra = (k >= nh_ && vert_adof_[node_vert_[k - nh_]] >= 0) ? 1 : 0;
    for (int c = 0; c < 3; ++c) sizes[3 * k + c] = 3 * static_cast<int>(adj[k].size()) + extra;
  }
  for (int v = 0; v < nv; ++v)
    if (vert_adof_[v] >= 0) sizes[vert_adof_[v]] = 4;
  A_.resize(ndofs_, ndofs_);
  A_.reserve(sizes);
  for (int k = 0; k < nnodes_; ++k) {
    const int adof = k >= nh_ ? vert_adof_[node_vert_[k - nh_]] : -1;
    for (int c = 0; c < 3; ++c) {
      const int col = 3 * k + c;
      for (int l : adj[k])
        for (int r = 0; r < 3; ++r) A_.insert(3 * l + r, col) = 0.0;
      if (adof >= 0) A_.insert(adof, col) = 0.0;
    }
  }
  for (int v = 0; v < nv; ++v) {
    const int adof = vert_adof_[v];
    if (adof < 0) continue;
    for (int r = 0; r < 3; ++r) A_.insert(3 * vert_node_[v] + r, adof) = 0.0;
    A_.insert(adof, adof) = 0.0;
  }
  A_.makeCompressed();

  for (const auto& q : topo.boundary)
    for (int i = 0; i < 4; ++i) {
      int a = q.verts[i], b = q.verts[(i + 1) % 4];
      if (a > b) std::swap(a, b);
      if (vert_node_[a] >= 0 || vert_node_[b] >= 0) surface_edges_.push_back({a, b});
    }
  std::sort(surface_edges_.begin(), surface_edges_.end());
  surface_edges_.erase(std::unique(surface_edges_.begin(), surface_edges_.end()),
                       surface_edges_.end());

  vert_int_.assign(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (role_[v] == Role::Interior) {
      vert_int_[v] = static_cast<int>(int_vert_.size());
      int_vert_.push_back(v);
    }
  const int ni = static_cast<int>(int_vert_.size());
  vert_adj_.assign(ni, {});
  for (const auto& e : mesh_edges(mesh)) {
    const int a = vert_int_[e[0]], b = vert_int_[e[1]];
    if (a >= 0 && b >= 0) {
      vert_adj_[a].push_back(b);
      vert_adj_[b].push_back(a);
    }
  }
  lambda_ = in.options.frame_rebuild_weight;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<size_t>(nh_) * 64 + ni);
  for (int h = 0; h < nh_; ++h)
    for (int va : mesh.hexes[h])
      for (int vb : mesh.hexes[h])
        if (vert_int_[va] >= 0 && vert_int_[vb] >= 0)
          trip.emplace_back(vert_int_[va], vert_int_[vb], 1.0 / 64.0);
  for (int j = 0; j < ni; ++j) trip.emplace_back(j, j, lambda_);
  R_.resize(ni, ni);
  R_.setFromTriplets(trip.begin(), trip.end());
  b_.setZero(ndofs_);
  z0_.setZero(ndofs_);
  extent_.resize(nh_);
  target_.resize(nh_);
  hex_scale_.resize(nh_);
  vert_scale_.resize(nv);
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

void FrameSystem::scatter(int h, const LocalSystem& ls) {
  const auto& nodes = hex_nodes_[h];
  for (int k = 0; k < ls.m; ++k) {
    const int gk = nodes[k];
    b_.segment<3>(3 * gk) += ls.r.segment<3>(3 * k);
    for (int l = 0; l < ls.m; ++l) {
      const int gl = nodes[l];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) {
          const double val = ls.K(3 * l + r, 3 * k + c);
          if (val != 0.0) A_.coeffRef(3 * gl + r, 3 * gk + c) += val;
        }
    }
  }
  constant_ += ls.constant;
}

void FrameSystem::add_vertex_terms(int v, const std::vector<Vector3d>& p) {
  const Options& o = in_.options;
  const int k = vert_node_[v];
  const double L = vert_scale_[v];
  const double il2 = 1.0 / (L * L);
  const Vector3d& x = p[v];
  auto add_iso = [&](double w, const Vector3d& target) {  // w |x - target|^2 / L^2
    for (int c = 0; c < 3; ++c) A_.coeffRef(3 * k + c, 3 * k + c) += w * il2;
    b_.segment<3>(3 * k) += w * il2 * target;
    constant_ += w * il2 * target.squaredNorm();
  };
  add_iso(o.w_regularization, x);
  switch (role_[v]) {
    case Role::Surface: {  // beta ((n . x + d) / L)^2, d = -n . v_hat
      const SurfacePoint sp = in_.surface.closest_on_patch(in_.classes.vert_entity[v], x);
      Vector3d n = sp.direction;
      if (!(n.norm() > 0.5)) break;
      n.normalize();
      const double t = n.dot(sp.point);
      const Matrix3d nn = n * n.transpose();
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) A_.coeffRef(3 * k + r, 3 * k + c) += o.beta * il2 * nn(r, c);
      b_.segment<3>(3 * k) += o.beta * il2 * t * n;
      constant_ += o.beta * il2 * t * t;
      break;
    }
    case Role::Feature: {  // alpha |(x - v_hat) / L - a t|^2 + a^2
      const SurfacePoint sp = in_.surface.closest_on_curve(in_.classes.vert_entity[v], x);
      Vector3d t = sp.direction;
      const double tl = t.norm();
      t = tl > 0.5 ? Vector3d(t / tl) : Vector3d::Zero();
      const int ad = vert_adof_[v];
      const double il = 1.0 / L;
      for (int c = 0; c < 3; ++c) {
        A_.coeffRef(3 * k + c, 3 * k + c) += o.alpha * il2;
        A_.coeffRef(3 * k + c, ad) -= o.alpha * il * t[c];
        A_.coeffRef(ad, 3 * k + c) -= o.alpha * il * t[c];
      }
      A_.coeffRef(ad, ad) += o.alpha * t.squaredNorm() + 1.0;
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

bool FrameSystem::assemble(const std::vector<Vector3d>& p) {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const Options& o = in_.options;
  if (!compute_targets(p)) return false;
  std::fill(A_.valuePtr(), A_.valuePtr() + A_.nonZeros(), 0.0);
  b_.setZero();
  constant_ = 0;

  LocalSystem ls;
  std::array<Lin, 6> vec;       // frame vectors as functions of the unknowns
  std::array<Vector3d, 6> cur;  // the current frame vectors
  std::array<bool, 6> has_dir{};
  for (int h = 0; h < nh_; ++h) {
    ls.reset(static_cast<int>(hex_nodes_[h].size()));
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
    }
    // E_o: <v_a / L_a, u_b> for every cross-direction pair, both factors in turn.
    if (o.w_orthogonality > 0)
      for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
          for (int a = 2 * i; a <= 2 * i + 1; ++a)
            for (int b = 2 * j; b <= 2 * j + 1; ++b) {
              if (has_dir[b]) ls.add_dir(vec[a].scaled(1.0 / L[a]), cur[b], 0.0, 0.5 * o.w_orthogonality);
              if (has_dir[a]) ls.add_dir(vec[b].scaled(1.0 / L[b]), cur[a], 0.0, 0.5 * o.w_orthogonality);
            }
    // E_s: |v_- / L_- + v_+ / L_+|^2 per direction.
    if (o.w_straightness > 0)
      for (int d = 0; d < 3; ++d) {
        Lin s = vec[2 * d].scaled(1.0 / L[2 * d]);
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
        ls.add_iso(vec[lf].scaled(1.0 / L[lf]), nrm, o.w_align);
      }
    // Regularization: |c - c_cur|^2 / L^2.
    Lin self;
    self.add(0, 1.0 / hex_scale_[h]);
    ls.add_iso(self, c / hex_scale_[h], o.w_regularization);
    scatter(h, ls);
  }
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
        if (ka >= 0) A_.coeffRef(3 * ka + c, 3 * ka + c) += w;
        if (kb >= 0) A_.coeffRef(3 * kb + c, 3 * kb + c) += w;
        if (ka >= 0 && kb >= 0) {
          A_.coeffRef(3 * ka + c, 3 * kb + c) -= w;
          A_.coeffRef(3 * kb + c, 3 * ka + c) -= w;
        }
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

void FrameSystem::rebuild(const Eigen::VectorXd& z, std::vector<Vector3d>& p) const {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const std::vector<Vector3d> cur = p;
  // Boundary unknowns: solved, then projected back onto the reference.
  for (int v = 0; v < mesh.nverts(); ++v) {
    switch (role_[v]) {
      case Role::Surface:
        p[v] = in_.surface.closest_on_patch(in_.classes.vert_entity[v],
                                            z.segment<3>(3 * vert_node_[v])).point;
        break;
      case Role::Feature:
        p[v] = in_.surface.closest_on_curve(in_.classes.vert_entity[v],
                                            z.segment<3>(3 * vert_node_[v])).point;
        break;
      case Role::Corner:
        p[v] = in_.input_points[v];
        break;
      default:
        break;
    }
  }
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
    for (int n : vert_adj_[j]) o += offset[n];
    o /= static_cast<double>(1 + vert_adj_[j].size());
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
  SolveOptions so;
  so.tolerance = in_.options.frame_solver_tolerance;
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd x(ni);
    for (int j = 0; j < ni; ++j) x[j] = cur[int_vert_[j]][c];
    const Eigen::VectorXd b = rhs.col(c);
    solve_spd(R_, b, x, so);
    for (int j = 0; j < ni; ++j) p[int_vert_[j]][c] = x[j];
  }
}

int FrameSystem::limit_steps(const std::vector<Vector3d>& cur,
                             std::vector<Vector3d>& next) const {
  const HexMesh& mesh = in_.mesh;
  const HexTopology& topo = in_.topo;
  const int nv = mesh.nverts();
  std::vector<double> sj_cur(nh_), sj_next(nh_);
  std::vector<int> bad;
  for (int h = 0; h < nh_; ++h) {
    sj_cur[h] = hex_scaled_jacobian(mesh, cur, h);
    sj_next[h] = hex_scaled_jacobian(mesh, next, h);
    if (sj_cur[h] > 0 && sj_next[h] <= 0) bad.push_back(h);
  }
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
        if (role_[v] == Role::Surface)
          x = in_.surface.closest_on_patch(in_.classes.vert_entity[v], x).point;
        else if (role_[v] == Role::Feature)
          x = in_.surface.closest_on_curve(in_.classes.vert_entity[v], x).point;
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
        sj_next[h] = hex_scaled_jacobian(mesh, next, h);
        if (sj_cur[h] > 0 && sj_next[h] <= 0) bad.push_back(h);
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
  FrameSystem sys(in);
  std::vector<Vector3d> best;
  int best_inv = 0;
  double best_min = 0;
  bool solver_ok = true;
  int cut_total = 0;
  int best_it = 1;
  bool stalled = false;
  constexpr int kStall = 3;
  for (int it = 1; it <= max_iter; ++it) {
    if (!sys.assemble(points)) {
      result.note = "not run: every edge has zero length";
      break;
    }
    Eigen::VectorXd z = sys.current();
    const SolveInfo info = sys.solve(z);
    solver_ok = solver_ok && info.converged;
    std::vector<Vector3d> next = points;
    sys.rebuild(z, next);
    QualityStats stats = quality_stats(in.mesh, next, 0);
    if (in.options.frame_step_control && stats.inverted > 0) {
      // The controlled step wins only when it is better: on heavily
      // perturbed meshes, untangling may pass through inverting valid hexes.
      std::vector<Vector3d> controlled = next;
      const int cut = sys.limit_steps(points, controlled);
      if (cut > 0) {
        QualityStats cs = quality_stats(in.mesh, controlled, 0);
        if (better(cs.inverted, cs.min_sj, stats.inverted, stats.min_sj)) {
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
    // Stalled: the inverted count has not gone down for kStall iterations.
    if (it - best_it >= kStall) {
      stalled = true;
      break;
    }
  }
  if (!best.empty()) {
    points = best;
    if (result.note.empty()) {
      result.note = best_inv == 0 ? "no inverted hex" : std::to_string(best_inv) + " inverted remain";
      if (result.cancelled) result.note += ", cancelled";
      if (stalled) result.note += ", stopped: no fewer inverted in 3 iterations";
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
  FrameSystem sys(in);
  if (sys.assemble(points)) e.linearized = sys.energy_at(sys.current());
  return e;
}

}  // namespace hexframe
