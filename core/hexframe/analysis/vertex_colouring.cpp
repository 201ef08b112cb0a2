#include "hexframe/analysis/vertex_colouring.h"

#include <algorithm>

namespace hexframe {

void colour_by_hexes(const std::vector<int>& verts, const HexTopology& topo,
                     std::vector<std::uint64_t>& hex_masks, ColourClasses& classes) {
  std::vector<int> colour(verts.size());
  int ncolours = 0;
  for (size_t i = 0; i < verts.size(); ++i) {
    const int v = verts[i];
    std::uint64_t used = 0;
    for (int j = topo.vert_hex_start[v]; j < topo.vert_hex_start[v + 1]; ++j) used |= hex_masks[topo.vert_hexes[j]];
    int c = kCrowdedColour;
    if (~used) {
      c = 0;
      while (used >> c & 1u) ++c;
      for (int j = topo.vert_hex_start[v]; j < topo.vert_hex_start[v + 1]; ++j)
        hex_masks[topo.vert_hexes[j]] |= std::uint64_t{1} << c;
    }
    colour[i] = c;
    ncolours = std::max(ncolours, c + 1);
  }
  for (int v : verts)
    for (int j = topo.vert_hex_start[v]; j < topo.vert_hex_start[v + 1]; ++j) hex_masks[topo.vert_hexes[j]] = 0;
  // A stable counting sort by colour.
  classes.start.assign(ncolours + 1, 0);
  for (int c : colour) ++classes.start[c + 1];
  for (int c = 0; c < ncolours; ++c) classes.start[c + 1] += classes.start[c];
  classes.verts.resize(verts.size());
  std::vector<int> fill(classes.start.begin(), classes.start.end() - 1);
  for (size_t i = 0; i < verts.size(); ++i) classes.verts[fill[colour[i]]++] = verts[i];
}

void run_colour(const ColourClasses& classes, int c, WorkerPool& pool, const WorkerPool::Body& body) {
  const int b = classes.start[c], n = classes.start[c + 1] - b;
  if (c == kCrowdedColour || n < kMinParallelColour) {
    if (n > 0) body(0, b, b + n);
    return;
  }
  pool.run(n, kColourChunk, [&](int w, int lo, int hi) { body(w, b + lo, b + hi); });
}

}  // namespace hexframe
