#include "hexframe/analysis/mirrored_hexes.h"

#include "hexframe/analysis/quality.h"
#include "hexframe/mesh/numbering.h"

namespace hexframe {

int mirrored_hexes(const HexMesh& mesh) {
  int n = 0;
  for (int h = 0; h < mesh.nhexes(); ++h) {
    const std::array<Eigen::Vector3d, 8> p = mesh.hex_corners(h);
    if (hex_scaled_jacobian(p) > 0) continue;
    std::array<Eigen::Vector3d, 8> m;
    for (int lv = 0; lv < 8; ++lv) m[lv] = p[kMirrorOrder[lv]];
    if (hex_scaled_jacobian(m) > 0) ++n;
  }
  return n;
}

}  // namespace hexframe
