#include "hexframe/analysis/boundary.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "hexframe/util/error.h"

namespace hexframe {

namespace {

using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr long long kUnlisted = LLONG_MIN;  // region of a boundary quad the file does not list

// Union-find with the smaller index as the root, path halving.
int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

// Dense ids 0.. for the union-find classes, in order of their first member.
std::vector<int> dense_labels(std::vector<int>& parent, int& nlabels) {
  const int n = static_cast<int>(parent.size());
  std::vector<int> label(n, -1), root_label(n, -1);
  nlabels = 0;
  for (int i = 0; i < n; ++i) {
    const int r = find_root(parent, i);
    if (root_label[r] < 0) root_label[r] = nlabels++;
    label[i] = root_label[r];
  }
  return label;
}

// The file's region tag of every boundary quad, kUnlisted when absent.
std::vector<long long> boundary_file_tags(const HexMesh& mesh, const HexTopology& topo) {
  std::vector<long long> tag(topo.nboundary(), kUnlisted);
  if (mesh.quads.empty()) return tag;
  const bool has_tags = mesh.quad_tags.size() == mesh.quads.size();
  std::vector<std::pair<std::array<int, 4>, int>> listed;
  listed.reserve(mesh.quads.size());
  for (size_t i = 0; i < mesh.quads.size(); ++i) {
    std::array<int, 4> key = mesh.quads[i];
    std::sort(key.begin(), key.end());
    listed.emplace_back(key, has_tags ? mesh.quad_tags[i] : 0);
  }
  // A quad listed twice (e.g. in two physical groups) takes its smallest tag.
  std::sort(listed.begin(), listed.end());
  for (int q = 0; q < topo.nboundary(); ++q) {
    std::array<int, 4> key = topo.boundary[q].verts;
    std::sort(key.begin(), key.end());
    auto it = std::lower_bound(listed.begin(), listed.end(), std::make_pair(key, INT_MIN));
    if (it != listed.end() && it->first == key) tag[q] = it->second;
  }
  return tag;
}

struct EdgeSlot {
  int a, b;  // a < b
  int quad;
  bool operator<(const EdgeSlot& o) const {
    return a < o.a || (a == o.a && (b < o.b || (b == o.b && quad < o.quad)));
  }
};

}  // namespace

BoundaryClasses classify_boundary(const HexMesh& mesh, const HexTopology& topo,
                                  const BoundaryOptions& options) {
  const int nv = mesh.nverts();
  const int nb = topo.nboundary();
  if (static_cast<int>(topo.vert_is_boundary.size()) != nv ||
      static_cast<int>(topo.vert_hex_start.size()) != nv + 1 ||
      static_cast<int>(topo.hex_neighbor.size()) != mesh.nhexes())
    throw Error("classify_boundary: the topology was built for another mesh");
  if (!(options.feature_angle_deg >= 0 && options.feature_angle_deg <= 180))
    throw Error("classify_boundary: feature angle must be in [0, 180] degrees, got " +
                std::to_string(options.feature_angle_deg));
  const double cos_limit = std::cos(options.feature_angle_deg * kPi / 180.0);

  // Outward quad normals from the diagonals (zero for a degenerate quad).
  std::vector<Vector3d> normal(nb);
  for (int q = 0; q < nb; ++q) {
    const auto& qv = topo.boundary[q].verts;
    const Vector3d n =
        (mesh.points[qv[2]] - mesh.points[qv[0]]).cross(mesh.points[qv[3]] - mesh.points[qv[1]]);
    const double len = n.norm();
    normal[q] = len > 0 ? Vector3d(n / len) : Vector3d::Zero();
  }
  const std::vector<long long> file_tag = boundary_file_tags(mesh, topo);
  const bool use_hex_tags = static_cast<int>(mesh.hex_tags.size()) == mesh.nhexes();

  // Boundary edges: the four edges of every boundary quad, sorted so that the
  // quads sharing an edge are adjacent.
  std::vector<EdgeSlot> slots;
  slots.reserve(4 * static_cast<size_t>(nb));
  for (int q = 0; q < nb; ++q) {
    const auto& qv = topo.boundary[q].verts;
    for (int i = 0; i < 4; ++i) {
      const int a = qv[i], b = qv[(i + 1) % 4];
      slots.push_back({std::min(a, b), std::max(a, b), q});
    }
  }
  std::sort(slots.begin(), slots.end());

  BoundaryClasses out;
  std::vector<int> quad_parent(nb);
  std::iota(quad_parent.begin(), quad_parent.end(), 0);
  for (size_t i = 0; i < slots.size();) {
    size_t j = i + 1;
    while (j < slots.size() && slots[j].a == slots[i].a && slots[j].b == slots[i].b) ++j;
    bool feature = j - i != 2;
    if (!feature) {
      const int q0 = slots[i].quad, q1 = slots[i + 1].quad;
      const bool degenerate = normal[q0].isZero() || normal[q1].isZero();
      if (!degenerate && normal[q0].dot(normal[q1]) < cos_limit) feature = true;
      if (file_tag[q0] != file_tag[q1]) feature = true;
      if (use_hex_tags && mesh.hex_tags[topo.boundary[q0].hex] != mesh.hex_tags[topo.boundary[q1].hex])
        feature = true;
      if (!feature) unite(quad_parent, q0, q1);
    }
    if (feature) out.feature_edges.push_back({slots[i].a, slots[i].b});
    i = j;
  }
  out.quad_patch = dense_labels(quad_parent, out.npatches);

  // Feature edges at each vertex: their number and the first two.
  const int nfe = static_cast<int>(out.feature_edges.size());
  std::vector<int> fdeg(nv, 0);
  std::vector<std::array<int, 2>> fedge(nv, {-1, -1});
  for (int e = 0; e < nfe; ++e)
    for (int v : out.feature_edges[e]) {
      if (fdeg[v] < 2) fedge[v][fdeg[v]] = e;
      ++fdeg[v];
    }
  // A chain vertex (two feature edges) is a corner where the line turns by
  // more than the feature angle.
  auto sharp_turn = [&](int v) {
    const auto other = [&](int e) {
      const auto& ev = out.feature_edges[e];
      return ev[0] == v ? ev[1] : ev[0];
    };
    const Vector3d d0 = mesh.points[v] - mesh.points[other(fedge[v][0])];
    const Vector3d d1 = mesh.points[other(fedge[v][1])] - mesh.points[v];
    const double l = d0.norm() * d1.norm();
    return l > 0 && d0.dot(d1) < cos_limit * l;
  };
  std::vector<std::uint8_t> geometric_corner(nv, 0);
  std::vector<int> edge_parent(nfe);
  std::iota(edge_parent.begin(), edge_parent.end(), 0);
  for (int v = 0; v < nv; ++v) {
    if (fdeg[v] == 0) continue;
    if (fdeg[v] != 2 || sharp_turn(v))
      geometric_corner[v] = 1;
    else
      unite(edge_parent, fedge[v][0], fedge[v][1]);
  }
  out.edge_curve = dense_labels(edge_parent, out.ncurves);

  // The patch of each boundary vertex (smallest over its quads).
  std::vector<int> vert_patch(nv, INT_MAX);
  for (int q = 0; q < nb; ++q)
    for (int v : topo.boundary[q].verts) vert_patch[v] = std::min(vert_patch[v], out.quad_patch[q]);

  out.vert_class.assign(nv, VertClass::Interior);
  out.vert_entity.assign(nv, -1);
  for (int v = 0; v < nv; ++v) {
    VertClass& c = out.vert_class[v];
    if (topo.vert_nhexes(v) == 0 || mesh.vert_is_locked(v)) {
      c = VertClass::Fixed;
      continue;
    }
    if (!topo.vert_is_boundary[v]) continue;
    switch (options.mode) {
      case BoundaryMode::Fixed:
        c = VertClass::Fixed;
        break;
      case BoundaryMode::Corners:
        c = VertClass::Corner;
        break;
      case BoundaryMode::Features:
        if (fdeg[v] == 0) {
          c = VertClass::Surface;
          out.vert_entity[v] = vert_patch[v];
        } else if (geometric_corner[v]) {
          c = VertClass::Corner;
        } else {
          c = VertClass::Feature;
          out.vert_entity[v] = out.edge_curve[fedge[v][0]];
        }
        break;
    }
  }
  return out;
}

}  // namespace hexframe
