#include "hexframe/analysis/mirrored_hexes.h"

#include "hexframe/analysis/quality.h"
#include "hexframe/mesh/numbering.h"

namespace hexframe {

namespace {

bool hex_is_mirrored(const HexMesh& mesh, int h) {
  const std::array<Eigen::Vector3d, 8> p = mesh.hex_corners(h);
  if (hex_scaled_jacobian(p) > 0) return false;
  std::array<Eigen::Vector3d, 8> m;
  for (int lv = 0; lv < 8; ++lv) m[lv] = p[kMirrorOrder[lv]];
  return hex_scaled_jacobian(m) > 0;
}

}  // namespace

int mirrored_hexes(const HexMesh& mesh) {
  int n = 0;
  for (int h = 0; h < mesh.nhexes(); ++h) n += hex_is_mirrored(mesh, h) ? 1 : 0;
  return n;
}

bool mesh_is_mirrored(const HexMesh& mesh) {
  if (mesh.nhexes() == 0) return false;
  const double allowed = (1.0 - kMirroredFraction) * mesh.nhexes();  // hexes that may not count
  int others = 0;
  for (int h = 0; h < mesh.nhexes(); ++h)
    if (!hex_is_mirrored(mesh, h) && ++others > allowed) return false;
  return true;
}

}  // namespace hexframe
