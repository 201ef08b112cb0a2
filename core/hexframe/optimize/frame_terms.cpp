#include "hexframe/optimize/frame_terms.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hexframe/mesh/numbering.h"
#include "hexframe/util/error.h"

namespace hexframe {
namespace frame {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

void check_inputs(const StageInput& in) {
  const int nv = in.mesh.nverts();
  const HexTopology& topo = in.topo;
  const BoundaryClasses& cls = in.classes;
  if (static_cast<int>(topo.hex_neighbor.size()) != in.mesh.nhexes() ||
      static_cast<int>(topo.vert_is_boundary.size()) != nv)
    throw Error("frame stage: the topology was built for another mesh");
  if (static_cast<int>(cls.vert_class.size()) != nv ||
      static_cast<int>(cls.vert_entity.size()) != nv)
    throw Error("frame stage: boundary classes do not match the mesh (" +
                std::to_string(cls.vert_class.size()) + " classes for " + std::to_string(nv) +
                " vertices)");
  if (static_cast<int>(in.input_points.size()) != nv)
    throw Error("frame stage: input points do not match the mesh");
}

FrameRole role_of(const StageInput& in, int v, bool corners_mode) {
  const VertClass c = in.classes.vert_class[v];
  const int e = in.classes.vert_entity[v];
  if (in.topo.vert_nhexes(v) == 0 || c == VertClass::Fixed || in.mesh.vert_is_locked(v))
    return FrameRole::Constant;
  if (!in.topo.vert_is_boundary[v]) return FrameRole::Interior;
  if (c == VertClass::Surface && e >= 0) return FrameRole::Surface;
  if (c == VertClass::Feature && e >= 0) return FrameRole::Feature;
  if (c == VertClass::Corner && !corners_mode) return FrameRole::Corner;
  return FrameRole::Constant;
}

// Per hex its local nodes (CSR) and, per face with a neighbour, the lf of
// the shared face in it. False when stop(h) said so.
bool list_hex_nodes(const StageInput& in, const std::function<bool(int)>& stop, FrameUnknowns& u) {
  const HexTopology& topo = in.topo;
  u.nbr_lf.assign(u.nh, {-1, -1, -1, -1, -1, -1});
  u.hex_node_start.assign(u.nh + 1, 0);
  u.hex_node_list.reserve(static_cast<size_t>(u.nh) * 7);
  for (int h = 0; h < u.nh; ++h) {
    if (stop(h)) return false;
    const size_t first = u.hex_node_list.size();
    auto push = [&](int node) {
      if (std::find(u.hex_node_list.begin() + first, u.hex_node_list.end(), node) ==
          u.hex_node_list.end())
        u.hex_node_list.push_back(node);
    };
    u.hex_node_list.push_back(h);
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      if (n >= 0) {
        for (int lf2 = 0; lf2 < 6; ++lf2)
          if (topo.hex_neighbor[n][lf2] == h) {
            u.nbr_lf[h][lf] = lf2;
            break;
          }
        push(n);
      } else {
        for (int lv : kHexFaces[lf]) {
          const int node = u.vert_node[in.mesh.hexes[h][lv]];
          if (node >= 0) push(node);
        }
      }
    }
    u.hex_node_start[h + 1] = static_cast<int>(u.hex_node_list.size());
  }
  u.hex_node_list.shrink_to_fit();
  return true;
}

// The current frame normal of boundary quad q (face center f): the
// reference patch's normal at f, else the quad's own diagonal cross product
// (zero for a degenerate quad).
Vector3d boundary_normal(const StageInput& in, int q, const Vector3d& f,
                         const std::vector<Vector3d>& p) {
  const auto& cls = in.classes;
  if (static_cast<int>(cls.quad_patch.size()) == in.topo.nboundary() && cls.quad_patch[q] >= 0) {
    const Vector3d n = in.surface.closest_on_patch(cls.quad_patch[q], f).direction;
    const double len = n.norm();
    if (len > 0.5 && std::isfinite(len)) return n / len;
  }
  const auto& vs = in.topo.boundary[q].verts;
  const Vector3d n = (p[vs[2]] - p[vs[0]]).cross(p[vs[3]] - p[vs[1]]);
  const double len = n.norm();
  return len > 0 ? Vector3d(n / len) : Vector3d::Zero();
}

// The endpoint of frame vector (h, lf) in h's local nodes.
Lin endpoint(const StageInput& in, const FrameUnknowns& u, int h, int lf,
             const std::vector<Vector3d>& p) {
  Lin e;
  const int n = in.topo.hex_neighbor[h][lf];
  if (n >= 0) {
    e.add(u.local_of(h, n), 1.0);
    return e;
  }
  for (int lv : kHexFaces[lf]) {
    const int v = in.mesh.hexes[h][lv];
    if (u.vert_node[v] >= 0)
      e.add(u.local_of(h, u.vert_node[v]), 0.25);
    else
      e.c += 0.25 * p[v];
  }
  return e;
}

// Raw extents (distance between opposite face centers) into t.extent, and
// per hex its mean edge length.
std::vector<double> raw_extents(const HexMesh& mesh, const std::vector<Vector3d>& p, FrameTargets& t) {
  const int nh = mesh.nhexes();
  std::vector<double> medge(nh);
  for (int h = 0; h < nh; ++h) {
    for (int d = 0; d < 3; ++d)
      t.extent[h][d] = (frame_face_center(mesh, p, h, 2 * d + 1) - frame_face_center(mesh, p, h, 2 * d)).norm();
    double s = 0;
    for (const auto& e : kHexEdges) s += (p[mesh.hexes[h][e[0]]] - p[mesh.hexes[h][e[1]]]).norm();
    medge[h] = s / 12.0;
  }
  return medge;
}

// One smoothing pass along frame lines: (2 self + the two line neighbours) / 4.
void smooth_extents(const HexTopology& topo, const FrameUnknowns& u, FrameTargets& t) {
  std::vector<std::array<double, 3>> next(u.nh);
  for (int h = 0; h < u.nh; ++h)
    for (int d = 0; d < 3; ++d) {
      double s = 2.0 * t.extent[h][d];
      for (int lf = 2 * d; lf <= 2 * d + 1; ++lf) {
        const int n = topo.hex_neighbor[h][lf];
        s += (n >= 0 && u.nbr_lf[h][lf] >= 0) ? t.extent[n][u.nbr_lf[h][lf] / 2] : t.extent[h][d];
      }
      next[h][d] = s / 4.0;
    }
  t.extent.swap(next);
}

// Floors the extents at a fraction of the mean edge length around each hex
// and sets hex_scale; false when the mesh has no length scale.
bool floor_extents(const StageInput& in, const FrameUnknowns& u, const std::vector<double>& medge,
                   FrameTargets& t) {
  const HexTopology& topo = in.topo;
  double global = 0;
  for (double m : medge) global += m;
  global = u.nh > 0 ? global / u.nh : 0.0;
  if (!(global > 0)) return false;
  for (int h = 0; h < u.nh; ++h) {
    double s = medge[h];
    int count = 1;
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      if (n >= 0) {
        s += medge[n];
        ++count;
      }
    }
    const double floor_len = std::max(in.options.frame_length_floor * s / count, 1e-6 * global);
    double mean = 0;
    for (int d = 0; d < 3; ++d) {
      t.extent[h][d] = std::max(t.extent[h][d], floor_len);
      mean += t.extent[h][d];
    }
    t.hex_scale[h] = mean / 3.0;
  }
  return true;
}

}  // namespace

bool build_frame_unknowns(const StageInput& in, const std::function<bool(int)>& stop,
                          FrameUnknowns& u) {
  check_inputs(in);
  const HexMesh& mesh = in.mesh;
  const int nv = mesh.nverts();
  const bool corners_mode = in.options.boundary.mode == BoundaryMode::Corners;
  u.nh = mesh.nhexes();
  u.role.assign(nv, FrameRole::Constant);
  u.vert_node.assign(nv, -1);
  u.vert_adof.assign(nv, -1);
  u.nnodes = u.nh;
  for (int v = 0; v < nv; ++v) {
    const FrameRole r = role_of(in, v, corners_mode);
    u.role[v] = r;
    if (r == FrameRole::Surface || r == FrameRole::Feature || r == FrameRole::Corner) {
      u.vert_node[v] = u.nnodes++;
      u.node_vert.push_back(v);
    }
  }
  u.ndofs = 3 * u.nnodes;
  for (int v = 0; v < nv; ++v)
    if (u.role[v] == FrameRole::Feature) u.vert_adof[v] = u.ndofs++;
  if (!list_hex_nodes(in, stop, u)) return false;

  for (const auto& q : in.topo.boundary)
    for (int i = 0; i < 4; ++i) {
      int a = q.verts[i], b = q.verts[(i + 1) % 4];
      if (a > b) std::swap(a, b);
      if (u.vert_node[a] >= 0 || u.vert_node[b] >= 0) u.surface_edges.push_back({a, b});
    }
  std::sort(u.surface_edges.begin(), u.surface_edges.end());
  u.surface_edges.erase(std::unique(u.surface_edges.begin(), u.surface_edges.end()),
                        u.surface_edges.end());
  return true;
}

SurfacePoint frame_foot(const StageInput& in, const FrameUnknowns& u, int v, const Vector3d& x) {
  const int e = in.classes.vert_entity[v];
  return u.role[v] == FrameRole::Surface ? in.surface.closest_on_patch(e, x)
                                         : in.surface.closest_on_curve(e, x);
}

Vector3d frame_hex_center(const HexMesh& mesh, const std::vector<Vector3d>& p, int h) {
  Vector3d c = Vector3d::Zero();
  for (int v : mesh.hexes[h]) c += p[v];
  return c / 8.0;
}

Vector3d frame_face_center(const HexMesh& mesh, const std::vector<Vector3d>& p, int h, int lf) {
  Vector3d c = Vector3d::Zero();
  for (int lv : kHexFaces[lf]) c += p[mesh.hexes[h][lv]];
  return c / 4.0;
}

bool frame_targets(const StageInput& in, const FrameUnknowns& u, const std::vector<Vector3d>& p,
                   FrameTargets& t) {
  const HexMesh& mesh = in.mesh;
  const HexTopology& topo = in.topo;
  t.extent.resize(u.nh);
  t.target.resize(u.nh);
  t.hex_scale.resize(u.nh);
  t.vert_scale.resize(mesh.nverts());
  const std::vector<double> medge = raw_extents(mesh, p, t);
  for (int pass = 0; pass < in.options.frame_length_smoothing; ++pass) smooth_extents(topo, u, t);
  if (!floor_extents(in, u, medge, t)) return false;
  for (int h = 0; h < u.nh; ++h)
    for (int lf = 0; lf < 6; ++lf) {
      const int n = topo.hex_neighbor[h][lf];
      const double own = t.extent[h][lf / 2];
      t.target[h][lf] = (n >= 0 && u.nbr_lf[h][lf] >= 0)
                            ? 0.5 * (own + t.extent[n][u.nbr_lf[h][lf] / 2])
                            : 0.5 * own;
    }
  for (int v = 0; v < mesh.nverts(); ++v) {
    double s = 0;
    const int k0 = topo.vert_hex_start[v], k1 = topo.vert_hex_start[v + 1];
    for (int k = k0; k < k1; ++k) s += t.hex_scale[topo.vert_hexes[k]];
    t.vert_scale[v] = k1 > k0 ? s / (k1 - k0) : 1.0;
  }
  return true;
}

void LocalSystem::reset(int nodes) {
  m = nodes;
  K.setZero(3 * m, 3 * m);
  r.setZero(3 * m);
  constant = 0;
}

void LocalSystem::add_iso(const Lin& a, const Vector3d& t, double w) {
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

void LocalSystem::add_dir(const Lin& a, const Vector3d& u, double t, double w) {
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

void frame_hex_terms(const StageInput& in, const FrameUnknowns& u, const FrameTargets& t, int h,
                     const std::vector<Vector3d>& p, LocalSystem& ls) {
  const HexMesh& mesh = in.mesh;
  const HexTopology& topo = in.topo;
  const Options& o = in.options;
  std::array<Lin, 6> vec;       // frame vectors as functions of the unknowns
  std::array<Vector3d, 6> cur;  // the current frame vectors
  std::array<Lin, 6> svec;      // vec[lf] / L[lf]
  std::array<bool, 6> has_dir{};
  ls.reset(u.hex_nnodes(h));
  const Vector3d c = frame_hex_center(mesh, p, h);
  const auto& L = t.target[h];
  for (int lf = 0; lf < 6; ++lf) {
    Lin e = endpoint(in, u, h, lf, p);
    const int n = topo.hex_neighbor[h][lf];
    const Vector3d end = n >= 0 ? frame_hex_center(mesh, p, n) : frame_face_center(mesh, p, h, lf);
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
      const Vector3d nrm = boundary_normal(in, q, frame_face_center(mesh, p, h, lf), p);
      if (nrm.squaredNorm() == 0) continue;
      ls.add_iso(svec[lf], nrm, o.w_align);
    }
  // Regularization: |c - c_cur|^2 / L^2.
  Lin self;
  self.add(0, 1.0 / t.hex_scale[h]);
  ls.add_iso(self, c / t.hex_scale[h], o.w_regularization);
}

double* FrameEquations::entry(Eigen::SparseMatrix<double>& M, int row, int col) {
  const int* inner = M.innerIndexPtr();
  const int* lo = inner + M.outerIndexPtr()[col];
  const int* hi = inner + M.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(lo, hi, row);
  HF_ASSERT(it != hi && *it == row);
  return M.valuePtr() + (it - inner);
}

void frame_vertex_terms(const StageInput& in, const FrameUnknowns& u, const FrameTargets& t, int v,
                        const SurfacePoint& sp, const std::vector<Vector3d>& p, FrameEquations& eq) {
  const Options& o = in.options;
  const int k = u.vert_node[v];
  const double L = t.vert_scale[v];
  const double il2 = 1.0 / (L * L);
  const Vector3d& x = p[v];
  auto add_iso = [&](double w, const Vector3d& target) {  // w |x - target|^2 / L^2
    for (int c = 0; c < 3; ++c) eq.add(3 * k + c, 3 * k + c, w * il2);
    eq.b.segment<3>(3 * k) += w * il2 * target;
    eq.constant += w * il2 * target.squaredNorm();
  };
  add_iso(o.w_regularization, x);
  switch (u.role[v]) {
    case FrameRole::Surface: {  // beta ((n . x + d) / L)^2, d = -n . v_hat
      Vector3d n = sp.direction;
      if (!(n.norm() > 0.5)) break;
      n.normalize();
      const double tn = n.dot(sp.point);
      const Matrix3d nn = n * n.transpose();
      for (int c = 0; c < 3; ++c)
        for (int r = c; r < 3; ++r) eq.add(3 * k + r, 3 * k + c, o.beta * il2 * nn(r, c));
      eq.b.segment<3>(3 * k) += o.beta * il2 * tn * n;
      eq.constant += o.beta * il2 * tn * tn;
      break;
    }
    case FrameRole::Feature: {  // alpha |(x - v_hat) / L - a t|^2 + a^2
      Vector3d tg = sp.direction;
      const double tl = tg.norm();
      tg = tl > 0.5 ? Vector3d(tg / tl) : Vector3d::Zero();
      const int ad = u.vert_adof[v];
      const double il = 1.0 / L;
      for (int c = 0; c < 3; ++c) {
        eq.add(3 * k + c, 3 * k + c, o.alpha * il2);
        eq.add(ad, 3 * k + c, -(o.alpha * il * tg[c]));
      }
      eq.add(ad, ad, o.alpha * tg.squaredNorm() + 1.0);
      eq.b.segment<3>(3 * k) += o.alpha * il2 * sp.point;
      eq.b[ad] -= o.alpha * il * tg.dot(sp.point);
      eq.constant += o.alpha * il2 * sp.point.squaredNorm();
      break;
    }
    case FrameRole::Corner:  // alpha |x - v_hat|^2 / L^2, v_hat the input position
      add_iso(o.alpha, in.input_points[v]);
      break;
    default:
      HF_ASSERT(false);
  }
}

void frame_membrane_terms(const StageInput& in, const FrameUnknowns& u, const FrameTargets& t,
                          const std::vector<Vector3d>& p, FrameEquations& eq) {
  const double ws = in.options.frame_surface_smoothing;
  if (!(ws > 0)) return;
  for (const auto& e : u.surface_edges) {
    const int ka = u.vert_node[e[0]], kb = u.vert_node[e[1]];
    const double L = 0.5 * (t.vert_scale[e[0]] + t.vert_scale[e[1]]);
    const double w = ws / (L * L);
    // residual (x_a - x_b) - (p_a - p_b), unknown ends only.
    const Vector3d d = p[e[0]] - p[e[1]];
    for (int c = 0; c < 3; ++c) {
      if (ka >= 0) eq.add(3 * ka + c, 3 * ka + c, w);
      if (kb >= 0) eq.add(3 * kb + c, 3 * kb + c, w);
      if (ka >= 0 && kb >= 0) eq.add(3 * ka + c, 3 * kb + c, -w);
    }
    // Constant ends keep x = p, so the target of the unknown end is its p.
    const Vector3d ta = ka >= 0 && kb >= 0 ? Vector3d(d) : Vector3d(p[e[0]]);
    const Vector3d tb = ka >= 0 && kb >= 0 ? Vector3d(-d) : Vector3d(p[e[1]]);
    if (ka >= 0) eq.b.segment<3>(3 * ka) += w * ta;
    if (kb >= 0) eq.b.segment<3>(3 * kb) += w * tb;
    eq.constant += w * (ka >= 0 && kb >= 0 ? d.squaredNorm()
                                            : (ka >= 0 ? p[e[0]] : p[e[1]]).squaredNorm());
  }
}

}  // namespace frame
}  // namespace hexframe
