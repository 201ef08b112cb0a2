#include "hexframe/analysis/reference_surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <string>
#include <utility>

#include "hexframe/analysis/bvh.h"
#include "hexframe/util/error.h"

namespace hexframe {

namespace {

using Eigen::Vector3d;

Vector3d normalized_or_zero(const Vector3d& v) {
  const double n = v.norm();
  return n > 0 ? Vector3d(v / n) : Vector3d::Zero();
}

// Index of `key` in the sorted, unique vector `keys` (it must be there).
int slot_of(const std::vector<std::pair<int, int>>& keys, std::pair<int, int> key) {
  return static_cast<int>(std::lower_bound(keys.begin(), keys.end(), key) - keys.begin());
}

// For classes made without feature edges (e.g. from a CAD model) that still
// name curves: a boundary edge is a curve segment when it lies between two
// patches (or is not shared by exactly two boundary quads), in the curve of
// a Feature end vertex (-1, reachable by unfiltered queries only, when
// neither end is Feature); or when both ends are Feature vertices of one
// curve (a seam inside a single patch, as on a CAD cylinder).
void derive_feature_edges(const HexTopology& topo, const BoundaryClasses& classes,
                          std::vector<std::array<int, 2>>& edges, std::vector<int>& curves) {
  std::vector<std::array<int, 3>> slots;  // a < b, quad
  for (int q = 0; q < topo.nboundary(); ++q)
    for (int i = 0; i < 4; ++i) {
      const int a = topo.boundary[q].verts[i], b = topo.boundary[q].verts[(i + 1) % 4];
      slots.push_back({std::min(a, b), std::max(a, b), q});
    }
  std::sort(slots.begin(), slots.end());
  const int nv = static_cast<int>(classes.vert_class.size());
  auto curve_of = [&](int v) {
    return v < nv && classes.vert_class[v] == VertClass::Feature ? classes.vert_entity[v] : -1;
  };
  for (size_t i = 0; i < slots.size();) {
    size_t j = i + 1;
    while (j < slots.size() && slots[j][0] == slots[i][0] && slots[j][1] == slots[i][1]) ++j;
    const int ca = curve_of(slots[i][0]), cb = curve_of(slots[i][1]);
    const bool between =
        j - i != 2 || classes.quad_patch[slots[i][2]] != classes.quad_patch[slots[i + 1][2]];
    if (between || (ca >= 0 && ca == cb)) {
      edges.push_back({slots[i][0], slots[i][1]});
      curves.push_back(ca >= 0 ? ca : cb);
    }
    i = j;
  }
}

class MeshSurface final : public ReferenceSurface {
 public:
  MeshSurface(const HexMesh& mesh, const std::vector<Vector3d>& points, const HexTopology& topo,
              const BoundaryClasses& classes, int threads);

  SurfacePoint closest_on_patch(int patch, const Vector3d& p) const override;
  SurfacePoint closest_on_curve(int curve, const Vector3d& p) const override;

 private:
  // Construction, in this order; `local` maps a mesh vertex to its index in
  // `pts`, the boundary vertices' reference positions (-1 off the boundary).
  void build_patches(const std::vector<Vector3d>& points, const HexTopology& topo,
                     const BoundaryClasses& classes, const std::vector<int>& local,
                     const std::vector<Vector3d>& pts, int threads);
  void build_curves(const std::vector<Vector3d>& points, const HexTopology& topo,
                    const BoundaryClasses& classes, const std::vector<int>& local,
                    const std::vector<Vector3d>& pts, int threads);
  Vector3d normal_near(int q, const Vector3d& p) const;

  Bvh quads_;                               // the boundary quads as bilinear patches, entity = patch
  std::vector<std::array<int, 4>> quad_vn_; // per quad corner, its row of vert_normal_
  std::vector<Vector3d> vert_normal_;       // unit, per (vertex, patch)
  std::vector<Vector3d> center_normal_;     // unit, per quad: at the center of its split
  Bvh segs_;                                // one segment per feature edge, entity = curve
  std::vector<std::array<Vector3d, 2>> seg_tangent_;  // unit tangent at its two ends
  std::vector<Vector3d> seg_dir_;           // unit direction, the fallback
};

MeshSurface::MeshSurface(const HexMesh& mesh, const std::vector<Vector3d>& points,
                         const HexTopology& topo, const BoundaryClasses& classes, int threads) {
  const int nv = mesh.nverts();
  const int nb = topo.nboundary();
  if (static_cast<int>(points.size()) != nv)
    throw Error("make_mesh_surface: " + std::to_string(points.size()) +
                " reference points for a mesh of " + std::to_string(nv) + " vertices");
  if (static_cast<int>(topo.vert_is_boundary.size()) != nv)
    throw Error("make_mesh_surface: the topology was built for another mesh");
  if (static_cast<int>(classes.quad_patch.size()) != nb ||
      classes.edge_curve.size() != classes.feature_edges.size())
    throw Error("make_mesh_surface: boundary classes do not match the topology");

  // Compact points: the boundary vertices.
  std::vector<int> local(nv, -1);
  std::vector<Vector3d> pts;
  for (int v = 0; v < nv; ++v)
    if (topo.vert_is_boundary[v]) {
      local[v] = static_cast<int>(pts.size());
      pts.push_back(points[v]);
    }
  build_patches(points, topo, classes, local, pts, threads);
  build_curves(points, topo, classes, local, pts, threads);
}

void MeshSurface::build_patches(const std::vector<Vector3d>& points, const HexTopology& topo,
                                const BoundaryClasses& classes, const std::vector<int>& local,
                                const std::vector<Vector3d>& pts, int threads) {
  const int nb = topo.nboundary();
  // Normal slots: one per (vertex, patch) pair.
  std::vector<std::pair<int, int>> vp;
  vp.reserve(4 * static_cast<size_t>(nb));
  for (int q = 0; q < nb; ++q)
    for (int v : topo.boundary[q].verts) vp.emplace_back(v, classes.quad_patch[q]);
  std::sort(vp.begin(), vp.end());
  vp.erase(std::unique(vp.begin(), vp.end()), vp.end());
  vert_normal_.assign(vp.size(), Vector3d::Zero());

  // A corner's normal sums the areas of the two triangles of the 4-triangle
  // split (around the quad's center) that touch it, the center's the four.
  std::vector<std::array<int, 4>> quads(nb);
  quad_vn_.resize(nb);
  center_normal_.assign(nb, Vector3d::Zero());
  for (int q = 0; q < nb; ++q) {
    const auto& qv = topo.boundary[q].verts;
    const int patch = classes.quad_patch[q];
    Vector3d center = Vector3d::Zero();
    for (int v : qv) center += points[v];
    center /= 4;
    for (int i = 0; i < 4; ++i) {
      const int a = qv[i], b = qv[(i + 1) % 4];
      // Outward, as the quad: (a, b, center) is counter-clockwise from outside.
      const Vector3d area2 = (points[b] - points[a]).cross(center - points[a]);
      vert_normal_[slot_of(vp, {a, patch})] += area2;
      vert_normal_[slot_of(vp, {b, patch})] += area2;
      center_normal_[q] += area2;
      quad_vn_[q][i] = slot_of(vp, {a, patch});
      quads[q][i] = local[a];
    }
  }
  for (auto& n : vert_normal_) n = normalized_or_zero(n);
  for (auto& n : center_normal_) n = normalized_or_zero(n);
  quads_ = Bvh::quads(pts, quads, classes.quad_patch, threads);
}

void MeshSurface::build_curves(const std::vector<Vector3d>& points, const HexTopology& topo,
                               const BoundaryClasses& classes, const std::vector<int>& local,
                               const std::vector<Vector3d>& pts, int threads) {
  const int nv = static_cast<int>(local.size());
  // Curves: orient the edges of each chain one way (walking through the
  // vertices where exactly two edges of one curve meet), then give each edge
  // end the mean direction of the two edges there when the vertex is
  // interior to its chain (exactly two feature edges, both of this curve).
  std::vector<std::array<int, 2>> feature_edges = classes.feature_edges;
  std::vector<int> edge_curve = classes.edge_curve;
  if (feature_edges.empty() && classes.ncurves > 0) {
    if (classes.vert_class.size() != classes.vert_entity.size())
      throw Error("make_mesh_surface: boundary classes do not match the topology");
    derive_feature_edges(topo, classes, feature_edges, edge_curve);
  }
  const int nfe = static_cast<int>(feature_edges.size());
  std::vector<std::pair<int, int>> vert_edge;  // (vertex, feature edge), sorted
  vert_edge.reserve(2 * static_cast<size_t>(nfe));
  for (int e = 0; e < nfe; ++e)
    for (int v : feature_edges[e]) {
      if (v < 0 || v >= nv || local[v] < 0)
        throw Error("make_mesh_surface: feature edge " + std::to_string(e) +
                    " has a vertex that is not on the boundary");
      vert_edge.emplace_back(v, e);
    }
  std::sort(vert_edge.begin(), vert_edge.end());
  // The other edge at v when v has exactly two feature edges of one curve, else -1.
  auto chain_next = [&](int v, int e) {
    auto it = std::lower_bound(vert_edge.begin(), vert_edge.end(), std::make_pair(v, -1));
    auto end = std::upper_bound(vert_edge.begin(), vert_edge.end(), std::make_pair(v, nfe));
    if (end - it != 2) return -1;
    const int other = it->second == e ? (it + 1)->second : it->second;
    return edge_curve[other] == edge_curve[e] ? other : -1;
  };
  std::vector<std::array<int, 2>> oriented(nfe, {-1, -1});
  std::vector<int> queue;
  for (int e0 = 0; e0 < nfe; ++e0) {
    if (oriented[e0][0] >= 0) continue;
    oriented[e0] = feature_edges[e0];
    queue.assign(1, e0);
    while (!queue.empty()) {
      const int e = queue.back();
      queue.pop_back();
      for (int end = 0; end < 2; ++end) {
        const int v = oriented[e][end];
        const int f = chain_next(v, e);
        if (f < 0 || oriented[f][0] >= 0) continue;
        const auto& fv = feature_edges[f];
        const int w = fv[0] == v ? fv[1] : fv[0];
        // Continue the direction of e through v: e ends at v -> f starts there.
        oriented[f] = end == 1 ? std::array<int, 2>{v, w} : std::array<int, 2>{w, v};
        queue.push_back(f);
      }
    }
  }
  seg_dir_.resize(nfe);
  for (int e = 0; e < nfe; ++e)
    seg_dir_[e] = normalized_or_zero(points[oriented[e][1]] - points[oriented[e][0]]);
  seg_tangent_.resize(nfe);
  std::vector<std::array<int, 2>> segs(nfe);
  for (int e = 0; e < nfe; ++e) {
    for (int end = 0; end < 2; ++end) {
      const int f = chain_next(oriented[e][end], e);
      // No blending across a turn of more than 90 degrees (a loop's own corner).
      const bool blend = f >= 0 && seg_dir_[e].dot(seg_dir_[f]) > 0;
      seg_tangent_[e][end] = blend ? normalized_or_zero(seg_dir_[e] + seg_dir_[f]) : seg_dir_[e];
    }
    segs[e] = {local[oriented[e][0]], local[oriented[e][1]]};
  }
  segs_ = Bvh::segments(pts, segs, edge_curve, threads);
}

SurfacePoint MeshSurface::closest_on_patch(int patch, const Vector3d& p) const {
  const BvhHit hit = quads_.closest(p, patch);
  if (hit.prim < 0) return {p, Vector3d::Zero()};
  return {hit.point, normal_near(hit.prim, p)};
}

// The normal of quad q near p, as on its 4-triangle split: the corner and
// center normals interpolated by the barycentric weights of p's closest
// point on the split's nearest triangle (within the split's gap of the
// patch's closest point), then normalized; that triangle's own normal where
// the interpolation vanishes. Continuous over the split, and across quads
// of one patch, since an edge's weights involve its two corners only.
Vector3d MeshSurface::normal_near(int q, const Vector3d& p) const {
  const auto& qv = quads_.prim_verts(q);
  const auto& pts = quads_.points();
  const Vector3d m = (pts[qv[0]] + pts[qv[1]] + pts[qv[2]] + pts[qv[3]]) / 4;
  double best = std::numeric_limits<double>::infinity();
  int tri = 0;
  Vector3d w_best(0, 0, 1);
  for (int i = 0; i < 4; ++i) {
    Vector3d w;
    const double d2 = (p - closest_on_triangle(p, pts[qv[i]], pts[qv[(i + 1) % 4]], m, w)).squaredNorm();
    if (d2 < best) {
      best = d2;
      tri = i;
      w_best = w;
    }
  }
  const int j = (tri + 1) % 4;
  const auto& vn = quad_vn_[q];
  Vector3d n = normalized_or_zero(w_best[0] * vert_normal_[vn[tri]] + w_best[1] * vert_normal_[vn[j]] +
                                  w_best[2] * center_normal_[q]);
  if (n.isZero()) n = normalized_or_zero((pts[qv[j]] - pts[qv[tri]]).cross(m - pts[qv[tri]]));
  return n;
}

SurfacePoint MeshSurface::closest_on_curve(int curve, const Vector3d& p) const {
  if (segs_.nprims() == 0) return {closest_on_patch(-1, p).point, Vector3d::Zero()};
  const BvhHit hit = segs_.closest(p, curve);
  Vector3d t = normalized_or_zero(hit.bary[0] * seg_tangent_[hit.prim][0] +
                                  hit.bary[1] * seg_tangent_[hit.prim][1]);
  if (t.isZero()) t = seg_dir_[hit.prim];
  return {hit.point, t};
}

}  // namespace

std::unique_ptr<ReferenceSurface> make_mesh_surface(const HexMesh& mesh,
                                                    const std::vector<Vector3d>& points,
                                                    const HexTopology& topo,
                                                    const BoundaryClasses& classes, int threads) {
  return std::make_unique<MeshSurface>(mesh, points, topo, classes, threads);
}

}  // namespace hexframe
