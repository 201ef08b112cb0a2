#include "hexframe/analysis/vertex_rings.h"

namespace hexframe {

std::vector<std::uint8_t> vertex_rings(const HexMesh& mesh, const HexTopology& topo,
                                       const std::vector<int>& hexes, int rings) {
  std::vector<std::uint8_t> in(mesh.nverts(), 0);
  std::vector<int> frontier;
  for (int h : hexes)
    for (int v : mesh.hexes[h])
      if (!in[v]) {
        in[v] = 1;
        frontier.push_back(v);
      }
  for (int r = 0; r < rings && !frontier.empty(); ++r) {
    std::vector<int> next;
    for (int v : frontier)
      for (int i = topo.vert_hex_start[v]; i < topo.vert_hex_start[v + 1]; ++i)
        for (int w : mesh.hexes[topo.vert_hexes[i]])
          if (!in[w]) {
            in[w] = 1;
            next.push_back(w);
          }
    frontier.swap(next);
  }
  return in;
}

}  // namespace hexframe
