#include "hexframe/mesh/hex_mesh.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "hexframe/util/error.h"

namespace hexframe {

void validate_mesh(const HexMesh& mesh, const std::string& name) {
  const int nv = mesh.nverts(), nh = mesh.nhexes();
  for (int v = 0; v < nv; ++v)
    if (!mesh.points[v].allFinite())
      throw Error(name + ": vertex " + std::to_string(v + 1) + " has a non-finite coordinate");
  if (!mesh.hex_tags.empty() && mesh.hex_tags.size() != mesh.hexes.size())
    throw Error(name + ": internal error: hex_tags size differs from hex count");
  auto sorted_hex = [&](int h) {
    std::array<int, 8> s = mesh.hexes[h];
    std::sort(s.begin(), s.end());
    return s;
  };
  // Hexes bucketed by their smallest vertex (a counting sort, O(n)): two
  // hexes with the same vertex set share that bucket, and buckets hold a
  // handful of hexes. A global O(n log n) sort of the sorted vertex lists
  // was a visible share of reading and writing a large mesh.
  std::vector<int> start(static_cast<size_t>(nv) + 1, 0);
  for (int h = 0; h < nh; ++h) {
    for (int v : mesh.hexes[h])
      if (v < 0 || v >= nv)
        throw Error(name + ": hex " + std::to_string(h + 1) + " refers to vertex " +
                    std::to_string(v + 1) + ", which does not exist (" + std::to_string(nv) +
                    " vertices)");
    const std::array<int, 8> s = sorted_hex(h);
    const auto twice = std::adjacent_find(s.begin(), s.end());
    if (twice != s.end())
      throw Error(name + ": hex " + std::to_string(h + 1) + " uses vertex " + std::to_string(*twice + 1) +
                  " twice");
    ++start[s[0] + 1];
  }
  for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int> bucket(nh), fill(start.begin(), start.end() - 1);
  for (int h = 0; h < nh; ++h) {
    const auto& hex = mesh.hexes[h];
    bucket[fill[*std::min_element(hex.begin(), hex.end())]++] = h;
  }
  // In vertex order, then by sorted vertex list and index: the first pair
  // found is the first of a global sort.
  std::vector<std::pair<std::array<int, 8>, int>> group;
  for (int v = 0; v < nv; ++v) {
    if (start[v + 1] - start[v] < 2) continue;
    group.clear();
    for (int i = start[v]; i < start[v + 1]; ++i) group.push_back({sorted_hex(bucket[i]), bucket[i]});
    std::sort(group.begin(), group.end());
    for (size_t i = 1; i < group.size(); ++i)
      if (group[i].first == group[i - 1].first)
        throw Error(name + ": hexes " + std::to_string(group[i - 1].second + 1) + " and " +
                    std::to_string(group[i].second + 1) + " have the same vertices");
  }
}

}  // namespace hexframe
