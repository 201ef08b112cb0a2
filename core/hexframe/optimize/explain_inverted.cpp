#include "hexframe/optimize/explain_inverted.h"

#include <algorithm>

#include "hexframe/analysis/folded_hexes.h"
#include "hexframe/analysis/quality.h"
#include "hexframe/mesh/numbering.h"

namespace hexframe {

namespace {

// Share of the bound within which a vertex counts as held by it.
constexpr double kAtBound = 0.9;

bool vert_pinned(const BoundaryClasses& classes, int v, bool corners_move) {
  const VertClass c = classes.vert_class[v];
  return c == VertClass::Fixed || (c == VertClass::Corner && !corners_move);
}

}  // namespace

bool has_still_inverted_frame(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points, int h,
                              const std::vector<std::uint8_t>& still) {
  const auto& hv = mesh.hexes[h];
  std::array<Eigen::Vector3d, 8> p;
  for (int lv = 0; lv < 8; ++lv) p[lv] = points[hv[lv]];
  for (int f = 0; f < 9; ++f) {
    bool degenerate = false;
    if (hex_frame_sj(p, f, degenerate) > 0) continue;
    bool all_still = true;
    if (f == 0) {
      for (int lv = 0; lv < 8 && all_still; ++lv) all_still = still[hv[lv]] != 0;
    } else {
      const int lv = f - 1;
      all_still = still[hv[lv]] != 0;
      for (int k : kHexCornerFrame[lv]) all_still = all_still && still[hv[k]] != 0;
    }
    if (all_still) return true;
  }
  return false;
}

std::vector<InvertedHex> explain_inverted(const HexMesh& mesh, const HexTopology& topo,
                                          const BoundaryClasses& classes,
                                          const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<double>& sj, bool corners_move,
                                          const std::vector<double>& vert_deviation, double bound) {
  std::vector<InvertedHex> out;
  std::vector<std::uint8_t> pinned(mesh.nverts(), 0);
  for (int v = 0; v < mesh.nverts(); ++v) pinned[v] = vert_pinned(classes, v, corners_move);
  std::vector<int> folded;
  bool folded_done = false;
  for (int h = 0; h < mesh.nhexes(); ++h) {
    if (sj[h] > 0) continue;
    if (!folded_done) {  // only when some hex is inverted
      folded = folded_hexes(mesh, topo, classes);
      folded_done = true;
    }
    InvertedHex e;
    e.hex = h;
    if (has_still_inverted_frame(mesh, points, h, pinned)) {
      e.reason = InvertedReason::Pinned;
    } else if (std::binary_search(folded.begin(), folded.end(), h)) {
      e.reason = InvertedReason::Folded;
    } else if (bound >= 0 &&
               std::any_of(mesh.hexes[h].begin(), mesh.hexes[h].end(), [&](int v) {
                 return topo.vert_is_boundary[v] && vert_deviation[v] >= kAtBound * bound;
               })) {
      e.reason = InvertedReason::AtBound;
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace hexframe
