#include "hexframe/optimize/hex_jacobian.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "hexframe/mesh/numbering.h"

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
        coeff[k][kHexCornerFrame[k][col]][col] += 1.0;
        coeff[k][k][col] -= 1.0;
      }
    // X_d = sum_lv xi_lv[d] p[lv]: (p1 - p0) + (p2 - p3) + ... for d = 0, etc.
    for (int lv = 0; lv < 8; ++lv)
      for (int col = 0; col < 3; ++col) coeff[8][lv][col] = 0.25 * kRefCorner[lv][col];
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
  if (k < 8) {
    const auto& f = kHexCornerFrame[k];
    for (int col = 0; col < 3; ++col) m.col(col) = p[f[col]] - p[k];
    return m;
  }
  m.setZero();
  const auto& c = table().coeff[8];
  for (int lv = 0; lv < 8; ++lv) m += p[lv] * c[lv].transpose();
  return m;
}

double frame_scaled_det(const Eigen::Matrix3d& m) {
  const double la = m.col(0).squaredNorm(), lb = m.col(1).squaredNorm(),
               lc = m.col(2).squaredNorm();
  const double tiny = std::numeric_limits<double>::min();
  if (la <= tiny || lb <= tiny || lc <= tiny) return -1.0;
  return m.determinant() / std::sqrt(la * lb * lc);
}

Eigen::Matrix3d cofactor(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d c;
  c.col(0) = m.col(1).cross(m.col(2));
  c.col(1) = m.col(2).cross(m.col(0));
  c.col(2) = m.col(0).cross(m.col(1));
  return c;
}

bool frame_scaled_det_gradient(const Eigen::Matrix3d& m, double& q, Eigen::Matrix3d& dq_dm) {
  const double la = m.col(0).squaredNorm(), lb = m.col(1).squaredNorm(),
               lc = m.col(2).squaredNorm();
  const double tiny = std::numeric_limits<double>::min();
  if (la <= tiny || lb <= tiny || lc <= tiny) return false;
  const double inv = 1.0 / std::sqrt(la * lb * lc);
  const Eigen::Matrix3d cof = cofactor(m);
  q = m.col(0).dot(cof.col(0)) * inv;
  // q = det / (|a||b||c|): dq/da = cof_a / (|a||b||c|) - q a / |a|^2, etc.
  dq_dm.col(0) = cof.col(0) * inv - (q / la) * m.col(0);
  dq_dm.col(1) = cof.col(1) * inv - (q / lb) * m.col(1);
  dq_dm.col(2) = cof.col(2) * inv - (q / lc) * m.col(2);
  return true;
}

}  // namespace hexframe
