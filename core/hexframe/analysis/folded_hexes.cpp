#include "hexframe/analysis/folded_hexes.h"

#include <algorithm>

#include "hexframe/mesh/numbering.h"

namespace hexframe {

std::vector<int> folded_hexes(const HexMesh& mesh, const HexTopology& topo, const BoundaryClasses& classes) {
  std::vector<int> out;
  if (static_cast<int>(classes.quad_patch.size()) != topo.nboundary()) return out;
  auto patch_of = [&](int h, int lf) {
    const int q = topo.hex_boundary[h][lf];
    return q < 0 ? -1 : classes.quad_patch[q];
  };
  auto has = [](const std::array<int, 4>& face, int lv) {
    return std::find(face.begin(), face.end(), lv) != face.end();
  };
  for (int h = 0; h < mesh.nhexes(); ++h) {
    bool folded = false;
    // Two faces share an edge unless they are opposite (lf / 2 equal).
    for (int f = 0; f < 6 && !folded; ++f) {
      const int pf = patch_of(h, f);
      if (pf < 0) continue;
      for (int g = f + 1; g < 6 && !folded; ++g) {
        if (g / 2 == f / 2 || patch_of(h, g) != pf) continue;
        int shared = 0;
        for (int lv : kHexFaces[f]) shared += has(kHexFaces[g], lv);
        folded = shared == 2;
      }
    }
    if (folded) out.push_back(h);
  }
  return out;
}

}  // namespace hexframe
