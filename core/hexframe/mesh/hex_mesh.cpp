#include "hexframe/mesh/hex_mesh.h"

#include <algorithm>
#include <cmath>

#include "hexframe/util/error.h"

namespace hexframe {

void validate_mesh(const HexMesh& mesh, const std::string& name) {
  const int nv = mesh.nverts();
  for (int v = 0; v < nv; ++v)
    if (!mesh.points[v].allFinite())
      throw Error(name + ": vertex " + std::to_string(v + 1) + " has a non-finite coordinate");
  if (!mesh.hex_tags.empty() && mesh.hex_tags.size() != mesh.hexes.size())
    throw Error(name + ": internal error: hex_tags size differs from hex count");
  std::vector<std::array<int, 8>> sorted(mesh.hexes.size());
  for (int h = 0; h < mesh.nhexes(); ++h) {
    std::array<int, 8> s = mesh.hexes[h];
    for (int v : s)
      if (v < 0 || v >= nv)
        throw Error(name + ": hex " + std::to_string(h + 1) + " refers to vertex " +
                    std::to_string(v + 1) + ", which does not exist (" + std::to_string(nv) +
                    " vertices)");
    std::sort(s.begin(), s.end());
    if (std::adjacent_find(s.begin(), s.end()) != s.end())
      throw Error(name + ": hex " + std::to_string(h + 1) + " uses vertex " +
                  std::to_string(*std::adjacent_find(s.begin(), s.end()) + 1) + " twice");
    sorted[h] = s;
  }
  std::vector<int> order(sorted.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return sorted[a] < sorted[b]; });
  for (size_t i = 1; i < order.size(); ++i)
    if (sorted[order[i]] == sorted[order[i - 1]])
      throw Error(name + ": hexes " + std::to_string(std::min(order[i], order[i - 1]) + 1) +
                  " and " + std::to_string(std::max(order[i], order[i - 1]) + 1) +
                  " have the same vertices");
}

}  // namespace hexframe
