#include "hexframe/analysis/topology.h"

#include <algorithm>

#include "hexframe/mesh/numbering.h"
#include "hexframe/util/error.h"

namespace hexframe {

// Both functions pair up equal keys by a counting sort on the smallest vertex
// (one bucket per vertex, O(n) and cache-friendly), then a sort of each small
// bucket (a vertex is the smallest of a bounded number of faces
// and edges), instead of an O(n log n) comparison sort of all 6n face keys
// and 12n edge pairs, which was several times slower on large meshes. The
// results are the same as the sorted order: buckets ascending, entries
// within a bucket ascending by the remaining vertices, then by face id
// (hex, lf).

namespace {

// One face in the bucket of its smallest vertex: the other three, ascending,
// and the face id 6h + lf.
struct FaceEntry {
  int b, c, d;
  int face;
};

bool face_less(const FaceEntry& x, const FaceEntry& y) {
  if (x.b != y.b) return x.b < y.b;
  if (x.c != y.c) return x.c < y.c;
  if (x.d != y.d) return x.d < y.d;
  return x.face < y.face;
}

bool same_face(const FaceEntry& x, const FaceEntry& y) {
  return x.b == y.b && x.c == y.c && x.d == y.d;
}

inline void order2(int& a, int& b) {
  if (b < a) std::swap(a, b);
}

// The four vertices of face lf of `hex`, ascending (a sorting network).
inline std::array<int, 4> sorted_face(const std::array<int, 8>& hex, int lf) {
  int a = hex[kHexFaces[lf][0]], b = hex[kHexFaces[lf][1]];
  int c = hex[kHexFaces[lf][2]], d = hex[kHexFaces[lf][3]];
  order2(a, b);
  order2(c, d);
  order2(a, c);
  order2(b, d);
  order2(b, c);
  return {a, b, c, d};
}

// Buckets are small; a large one (a vertex of very high valence) falls back
// to std::sort so the worst case stays O(k log k).
template <class T, class Less>
void sort_bucket(T* first, T* last, Less less) {
  if (last - first > 32) {
    std::sort(first, last, less);
    return;
  }
  for (T* i = first + 1; i < last; ++i) {
    T x = *i;
    T* j = i;
    for (; j > first && less(x, *(j - 1)); --j) *j = *(j - 1);
    *j = x;
  }
}

// CSR start offsets of the buckets, from per-vertex counts in start[v + 1].
void prefix_sum(std::vector<int>& start) {
  for (size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
}

}  // namespace

HexTopology build_topology(const HexMesh& mesh, const std::string& name) {
  const int nh = mesh.nhexes();
  const int nv = mesh.nverts();
  HexTopology t;
  t.hex_neighbor.assign(nh, {-1, -1, -1, -1, -1, -1});
  t.hex_boundary.assign(nh, {-1, -1, -1, -1, -1, -1});

  // Faces bucketed by their smallest vertex pair each interior face with its twin.
  std::vector<int> start(static_cast<size_t>(nv) + 1, 0);
  for (const auto& hex : mesh.hexes)
    for (int lf = 0; lf < 6; ++lf) {
      int a = hex[kHexFaces[lf][0]];
      for (int i = 1; i < 4; ++i) a = std::min(a, hex[kHexFaces[lf][i]]);
      ++start[a + 1];
    }
  prefix_sum(start);
  std::vector<FaceEntry> faces(static_cast<size_t>(nh) * 6);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int h = 0; h < nh; ++h)
      for (int lf = 0; lf < 6; ++lf) {
        const std::array<int, 4> s = sorted_face(mesh.hexes[h], lf);
        faces[fill[s[0]]++] = {s[1], s[2], s[3], 6 * h + lf};
      }
  }
  for (int a = 0; a < nv; ++a) {
    FaceEntry* first = faces.data() + start[a];
    FaceEntry* last = faces.data() + start[a + 1];
    if (last - first < 2) continue;
    sort_bucket(first, last, face_less);
    for (FaceEntry* i = first; i < last;) {
      FaceEntry* j = i + 1;
      while (j < last && same_face(*j, *i)) ++j;
      if (j - i > 2)
        throw Error(name + ": face (" + std::to_string(a + 1) + " " + std::to_string(i->b + 1) + " " +
                    std::to_string(i->c + 1) + " " + std::to_string(i->d + 1) + ") is shared by " +
                    std::to_string(j - i) + " hexes (non-manifold mesh)");
      if (j - i == 2) {
        const int f0 = i[0].face, f1 = i[1].face;
        t.hex_neighbor[f0 / 6][f0 % 6] = f1 / 6;
        t.hex_neighbor[f1 / 6][f1 % 6] = f0 / 6;
      }
      i = j;
    }
  }
  std::vector<FaceEntry>().swap(faces);
  std::vector<int>().swap(start);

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
  t.vert_hex_corner.resize(t.vert_hex_start[nv]);
  std::vector<int> fill(t.vert_hex_start.begin(), t.vert_hex_start.end() - 1);
  for (int h = 0; h < nh; ++h)
    for (int lv = 0; lv < 8; ++lv) {
      const int i = fill[mesh.hexes[h][lv]]++;
      t.vert_hexes[i] = h;
      t.vert_hex_corner[i] = static_cast<std::uint8_t>(lv);
    }
  return t;
}

std::vector<std::array<int, 2>> mesh_edges(const HexMesh& mesh) {
  const int nv = mesh.nverts();
  // Each edge (a < b) in the bucket of a, as b.
  std::vector<int> start(static_cast<size_t>(nv) + 1, 0);
  for (const auto& hex : mesh.hexes)
    for (const auto& e : kHexEdges) ++start[std::min(hex[e[0]], hex[e[1]]) + 1];
  prefix_sum(start);
  std::vector<int> other(start[nv]);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (const auto& hex : mesh.hexes)
      for (const auto& e : kHexEdges) {
        const int a = hex[e[0]], b = hex[e[1]];
        if (a < b)
          other[fill[a]++] = b;
        else
          other[fill[b]++] = a;
      }
  }
  // Sort and deduplicate each bucket in place, then emit.
  std::vector<int> count(nv, 0);
  size_t total = 0;
  for (int a = 0; a < nv; ++a) {
    int* first = other.data() + start[a];
    int* last = other.data() + start[a + 1];
    if (first == last) continue;
    sort_bucket(first, last, [](int x, int y) { return x < y; });
    count[a] = static_cast<int>(std::unique(first, last) - first);
    total += count[a];
  }
  std::vector<std::array<int, 2>> edges;
  edges.reserve(total);
  for (int a = 0; a < nv; ++a)
    for (int i = 0; i < count[a]; ++i) edges.push_back({a, other[start[a] + i]});
  return edges;
}

}  // namespace hexframe
