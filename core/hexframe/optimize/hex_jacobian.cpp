#include "hexframe/optimize/hex_jacobian.h"

#include "hexframe/util/sj_columns.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/numbering.h"
#include "hexframe/util/assert.h"

namespace hexframe {

namespace {

// The reference corners of mesh/numbering.h, for the centre frame.
constexpr int kRefCorner[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                  {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

struct FrameTable {
  std::array<std::array<Eigen::Vector3d, 8>, kHexNumFrames> coeff;
  std::array<std::array<bool, 8>, kHexNumFrames> uses;
  FrameTable() {
    for (int k = 0; k < kHexNumFrames; ++k)
      for (int lv = 0; lv < 8; ++lv) coeff[k][lv].setZero();
    for (int k = 0; k < 8; ++k)
      for (int col = 0; col < 3; ++col) {
        coeff[1 + k][kHexCornerFrame[k][col]][col] += 1.0;
        coeff[1 + k][k][col] -= 1.0;
      }
    // X_d = sum_lv xi_lv[d] p[lv]: (p1 - p0) + (p2 - p3) + ... for d = 0, etc.
    for (int lv = 0; lv < 8; ++lv)
      for (int col = 0; col < 3; ++col) coeff[0][lv][col] = 0.25 * kRefCorner[lv][col];
    for (int k = 0; k < kHexNumFrames; ++k)
      for (int lv = 0; lv < 8; ++lv) uses[k][lv] = coeff[k][lv].squaredNorm() > 0;
  }
};

const FrameTable& table() {
  static const FrameTable t;
  return t;
}

}  // namespace

const Eigen::Vector3d& hex_frame_coeff(int k, int lv) { return table().coeff[k][lv]; }

bool hex_frame_uses(int k, int lv) { return table().uses[k][lv]; }

Eigen::Matrix3d hex_frame_matrix(const std::array<Eigen::Vector3d, 8>& p, int k) {
  Eigen::Matrix3d m;
  if (k > 0) {
    const int lv = k - 1;
    const auto& f = kHexCornerFrame[lv];
    for (int col = 0; col < 3; ++col) m.col(col) = p[f[col]] - p[lv];
    return m;
  }
  // Verdict's principal axes, a quarter of each.
  m.col(0) = 0.25 * ((p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7]));
  m.col(1) = 0.25 * ((p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5]));
  m.col(2) = 0.25 * ((p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3]));
  return m;
}

namespace {

// m with each column scaled as util/sj_columns.h says when its squared norms
// are out of range; e[j] the exponent of column j (0 when unscaled).
// Returns false for a zero column; a non-finite column gives NaN entries.
bool sj_scaled(Eigen::Matrix3d& m, double& la, double& lb, double& lc, int e[3]) {
  e[0] = e[1] = e[2] = 0;
  la = m.col(0).squaredNorm();
  lb = m.col(1).squaredNorm();
  lc = m.col(2).squaredNorm();
  if (sj_norms_in_range(la, lb, lc)) return true;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d v = m.col(j);
    const SjColumn r = sj_normalize_column(v, e[j]);
    if (r == SjColumn::Zero) return false;
    if (r == SjColumn::NonFinite) v.setConstant(std::numeric_limits<double>::quiet_NaN());
    m.col(j) = v;
  }
  la = m.col(0).squaredNorm();
  lb = m.col(1).squaredNorm();
  lc = m.col(2).squaredNorm();
  return true;
}

}  // namespace

double frame_scaled_det(const Eigen::Matrix3d& m_in) {
  Eigen::Matrix3d m = m_in;
  double la, lb, lc;
  int e[3];
  if (!sj_scaled(m, la, lb, lc, e)) return -1.0;
  return m.determinant() / std::sqrt(la * lb * lc);
}

Eigen::Matrix3d cofactor(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d c;
  c.col(0) = m.col(1).cross(m.col(2));
  c.col(1) = m.col(2).cross(m.col(0));
  c.col(2) = m.col(0).cross(m.col(1));
  return c;
}

bool frame_scaled_det_gradient(const Eigen::Matrix3d& m_in, double& q, Eigen::Matrix3d& dq_dm) {
  Eigen::Matrix3d m = m_in;
  double la, lb, lc;
  int e[3];
  if (!sj_scaled(m, la, lb, lc, e)) return false;
  const double inv = 1.0 / std::sqrt(la * lb * lc);
  const Eigen::Matrix3d cof = cofactor(m);
  q = m.col(0).dot(cof.col(0)) * inv;
  // q = det / (|a||b||c|): dq/da = cof_a / (|a||b||c|) - q a / |a|^2, etc.
  dq_dm.col(0) = cof.col(0) * inv - (q / la) * m.col(0);
  dq_dm.col(1) = cof.col(1) * inv - (q / lb) * m.col(1);
  dq_dm.col(2) = cof.col(2) * inv - (q / lc) * m.col(2);
  // back to the unscaled columns: dq/dcol = 2^-e dq/d(scaled col)
  for (int j = 0; j < 3; ++j)
    if (e[j] != 0)
      for (int i = 0; i < 3; ++i) dq_dm(i, j) = std::scalbn(dq_dm(i, j), -e[j]);
  return true;
}

int hex_local_vertex(const std::array<int, 8>& hex, int v) {
  for (int lv = 0; lv < 8; ++lv)
    if (hex[lv] == v) return lv;
  return -1;
}

namespace {

// An orthonormal completion of the unit vector u into (u, e1, e2).
void orthonormal_complement(const Eigen::Vector3d& u, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d seed =
      std::abs(u.x()) < 0.6 ? Eigen::Vector3d::UnitX()
                            : (std::abs(u.y()) < 0.6 ? Eigen::Vector3d::UnitY()
                                                     : Eigen::Vector3d::UnitZ());
  e1 = (seed - seed.dot(u) * u).normalized();
  e2 = u.cross(e1);
}

}  // namespace

VertexMotion vertex_motion(VertClass cls, int entity, const ReferenceSurface& surface,
                           const Eigen::Vector3d& x) {
  VertexMotion m;
  // A boundary vertex without a patch or curve id has nowhere to slide.
  if ((cls == VertClass::Surface || cls == VertClass::Feature) && entity < 0) return m;
  switch (cls) {
    case VertClass::Interior:
      m.dims = 3;
      break;
    case VertClass::Surface: {
      Eigen::Vector3d n = surface.closest_on_patch(entity, x).direction;
      if (!(n.squaredNorm() > 0.5)) break;  // no usable normal: do not move
      n.normalize();
      Eigen::Vector3d e1, e2;
      orthonormal_complement(n, e1, e2);
      m.dims = 2;
      m.basis.col(0) = e1;
      m.basis.col(1) = e2;
      m.basis.col(2) = n;
      break;
    }
    case VertClass::Feature: {
      Eigen::Vector3d t = surface.closest_on_curve(entity, x).direction;
      if (!(t.squaredNorm() > 0.5)) break;
      t.normalize();
      Eigen::Vector3d e1, e2;
      orthonormal_complement(t, e1, e2);
      m.dims = 1;
      m.basis.col(0) = t;
      m.basis.col(1) = e1;
      m.basis.col(2) = e2;
      break;
    }
    default:
      break;
  }
  return m;
}

Eigen::Vector3d vertex_project(VertClass cls, int entity, const ReferenceSurface& surface,
                               const Eigen::Vector3d& x) {
  if (entity < 0) return x;
  if (cls == VertClass::Surface) return surface.closest_on_patch(entity, x).point;
  if (cls == VertClass::Feature) return surface.closest_on_curve(entity, x).point;
  return x;
}

std::vector<double> vertex_mean_edge_length(const HexMesh& mesh, const HexTopology& topo,
                                            const std::vector<Eigen::Vector3d>& points,
                                            WorkerPool& pool) {
  const int nv = mesh.nverts();
  HF_ASSERT(static_cast<int>(topo.vert_hex_start.size()) == nv + 1);
  std::vector<double> mean(nv, 0.0);
  // Each vertex on its own: its neighbours along hex edges are the three
  // frame neighbours of its corner in each of its hexes.
  pool.run(nv, 4096, [&](int, int begin, int end) {
    std::vector<int> nbr;
    for (int v = begin; v < end; ++v) {
      nbr.clear();
      for (int i = topo.vert_hex_start[v]; i < topo.vert_hex_start[v + 1]; ++i) {
        const auto& hex = mesh.hexes[topo.vert_hexes[i]];
        for (int k : kHexCornerFrame[topo.vert_hex_corner[i]]) nbr.push_back(hex[k]);
      }
      if (nbr.empty()) continue;
      std::sort(nbr.begin(), nbr.end());
      nbr.erase(std::unique(nbr.begin(), nbr.end()), nbr.end());
      double sum = 0;
      for (int u : nbr) sum += (points[u] - points[v]).norm();
      mean[v] = sum / static_cast<double>(nbr.size());
    }
  });
  return mean;
}

double mean_positive_size(const std::vector<double>& sizes) {
  double sum = 0;
  int n = 0;
  for (double s : sizes)
    if (s > 0) {
      sum += s;
      ++n;
    }
  return n && sum > 0 ? sum / n : 1.0;
}

}  // namespace hexframe
