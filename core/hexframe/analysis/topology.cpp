#include "hexframe/analysis/topology.h"

#include <algorithm>

#include "hexframe/mesh/numbering.h"
#include "hexframe/util/error.h"

namespace hexframe {

namespace {

struct FaceKey {
  std::array<int, 4> sorted;
  int hex;
  int lf;
};

}  // namespace

HexTopology build_topology(const HexMesh& mesh, const std::string& name) {
  const int nh = mesh.nhexes();
  const int nv = mesh.nverts();
  HexTopology t;
  t.hex_neighbor.assign(nh, {-1, -1, -1, -1, -1, -1});
  t.hex_boundary.assign(nh, {-1, -1, -1, -1, -1, -1});

  // Sorting the 6n face keys pairs each interior face with its twin.
  std::vector<FaceKey> faces;
  faces.reserve(static_cast<size_t>(nh) * 6);
  for (int h = 0; h < nh; ++h)
    for (int lf = 0; lf < 6; ++lf) {
      FaceKey k;
      for (int i = 0; i < 4; ++i) k.sorted[i] = mesh.hexes[h][kHexFaces[lf][i]];
      std::sort(k.sorted.begin(), k.sorted.end());
      k.hex = h;
      k.lf = lf;
      faces.push_back(k);
    }
  std::sort(faces.begin(), faces.end(), [](const FaceKey& a, const FaceKey& b) {
    return a.sorted < b.sorted || (a.sorted == b.sorted && a.hex < b.hex);
  });
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].sorted == faces[i].sorted) ++j;
    if (j - i > 2)
      throw Error(name + ": face (" + std::to_string(faces[i].sorted[0] + 1) + " " +
                  std::to_string(faces[i].sorted[1] + 1) + " " +
                  std::to_string(faces[i].sorted[2] + 1) + " " +
                  std::to_string(faces[i].sorted[3] + 1) + ") is shared by " +
                  std::to_string(j - i) + " hexes (non-manifold mesh)");
    if (j - i == 2) {
      t.hex_neighbor[faces[i].hex][faces[i].lf] = faces[i + 1].hex;
      t.hex_neighbor[faces[i + 1].hex][faces[i + 1].lf] = faces[i].hex;
    }
    i = j;
  }

  t.vert_is_boundary.assign(nv, 0);
  for (int h = 0; h < nh; ++h)
    for (int lf = 0; lf < 6; ++lf) {
      if (t.hex_neighbor[h][lf] >= 0) continue;
      BoundaryQuad q;
      q.hex = h;
      q.lf = lf;
      for (int i = 0; i < 4; ++i) q.verts[i] = mesh.hexes[h][kHexFaces[lf][i]];
      for (int v : q.verts) t.vert_is_boundary[v] = 1;
      t.hex_boundary[h][lf] = static_cast<int>(t.boundary.size());
      t.boundary.push_back(q);
    }

  t.vert_hex_start.assign(nv + 1, 0);
  for (const auto& hex : mesh.hexes)
    for (int v : hex) ++t.vert_hex_start[v + 1];
  for (int v = 0; v < nv; ++v) t.vert_hex_start[v + 1] += t.vert_hex_start[v];
  t.vert_hexes.resize(t.vert_hex_start[nv]);
  std::vector<int> fill(t.vert_hex_start.begin(), t.vert_hex_start.end() - 1);
  for (int h = 0; h < nh; ++h)
    for (int v : mesh.hexes[h]) t.vert_hexes[fill[v]++] = h;
  return t;
}

std::vector<std::array<int, 2>> mesh_edges(const HexMesh& mesh) {
  std::vector<std::array<int, 2>> edges;
  edges.reserve(static_cast<size_t>(mesh.nhexes()) * 12);
  for (const auto& hex : mesh.hexes)
    for (const auto& e : kHexEdges) {
      int a = hex[e[0]], b = hex[e[1]];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

}  // namespace hexframe
