#include "hexframe/analysis/bvh.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "hexframe/analysis/bilinear_patch.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/cores.h"
#include "hexframe/util/error.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

using Eigen::Vector3d;

Vector3d closest_on_segment(const Vector3d& p, const Vector3d& a, const Vector3d& b, double& t) {
  const Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

// By the Voronoi regions (Ericson, Real-Time Collision Detection, 5.1.5).
Vector3d closest_on_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                             const Vector3d& c, Vector3d& w) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    w = {1, 0, 0};
    return a;
  }
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    w = {0, 1, 0};
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    w = {1 - v, v, 0};
    return a + v * ab;
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    w = {0, 0, 1};
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    w = {1 - t, 0, t};
    return a + t * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    w = {0, 1 - t, t};
    return b + t * (c - b);
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {
    // Degenerate (collinear) triangle: the best of its three edges.
    double t0, t1, t2;
    const Vector3d q0 = closest_on_segment(p, a, b, t0);
    const Vector3d q1 = closest_on_segment(p, b, c, t1);
    const Vector3d q2 = closest_on_segment(p, c, a, t2);
    const double e0 = (p - q0).squaredNorm(), e1 = (p - q1).squaredNorm(),
                 e2 = (p - q2).squaredNorm();
    if (e0 <= e1 && e0 <= e2) {
      w = {1 - t0, t0, 0};
      return q0;
    }
    if (e1 <= e2) {
      w = {0, 1 - t1, t1};
      return q1;
    }
    w = {t2, 0, 1 - t2};
    return q2;
  }
  const double v = vb / sum, t = vc / sum;
  w = {1 - v - t, v, t};
  return a + v * ab + t * ac;
}

namespace {

double box_dist2(const Vector3d& p, const Vector3d& lo, const Vector3d& hi) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double d = std::max({lo[i] - p[i], 0.0, p[i] - hi[i]});
    d2 += d * d;
  }
  return d2;
}

}  // namespace

Bvh Bvh::triangles(const std::vector<Vector3d>& points, const std::vector<std::array<int, 3>>& tris,
                   const std::vector<int>& entity, int threads) {
  if (entity.size() != tris.size())
    throw Error("bvh: " + std::to_string(tris.size()) + " triangles but " +
                std::to_string(entity.size()) + " entity ids");
  Bvh b;
  b.points_ = points;
  b.prim_verts_.reserve(tris.size());
  for (const auto& t : tris) b.prim_verts_.push_back({t[0], t[1], t[2], t[2]});
  b.prim_entity_ = entity;
  b.build(3, threads);
  return b;
}

Bvh Bvh::quads(const std::vector<Vector3d>& points, const std::vector<std::array<int, 4>>& quads,
               const std::vector<int>& entity, int threads) {
  if (entity.size() != quads.size())
    throw Error("bvh: " + std::to_string(quads.size()) + " quads but " +
                std::to_string(entity.size()) + " entity ids");
  Bvh b;
  b.points_ = points;
  b.prim_verts_ = quads;
  b.prim_entity_ = entity;
  b.build(4, threads);
  return b;
}

Bvh Bvh::segments(const std::vector<Vector3d>& points, const std::vector<std::array<int, 2>>& segs,
                  const std::vector<int>& entity, int threads) {
  if (entity.size() != segs.size())
    throw Error("bvh: " + std::to_string(segs.size()) + " segments but " +
                std::to_string(entity.size()) + " entity ids");
  Bvh b;
  b.points_ = points;
  b.prim_verts_.reserve(segs.size());
  for (const auto& s : segs) b.prim_verts_.push_back({s[0], s[1], s[1], s[1]});
  b.prim_entity_ = entity;
  b.build(2, threads);
  return b;
}

void Bvh::build(int nverts_per_prim, int threads) {
  nverts_per_prim_ = nverts_per_prim;
  const int n = nprims();
  const int nv = static_cast<int>(points_.size());
  PrimBoxes boxes;
  boxes.centroid.resize(n);
  boxes.lo.resize(n);
  boxes.hi.resize(n);
  for (int i = 0; i < n; ++i) {
    Vector3d c = Vector3d::Zero();
    for (int k = 0; k < nverts_per_prim_; ++k) {
      const int v = prim_verts_[i][k];
      if (v < 0 || v >= nv)
        throw Error("bvh: primitive " + std::to_string(i) + " has vertex " + std::to_string(v) +
                    " out of range [0, " + std::to_string(nv) + ")");
      c += points_[v];
      boxes.lo[i] = k == 0 ? points_[v] : Vector3d(boxes.lo[i].cwiseMin(points_[v]));
      boxes.hi[i] = k == 0 ? points_[v] : Vector3d(boxes.hi[i].cwiseMax(points_[v]));
    }
    boxes.centroid[i] = c / nverts_per_prim_;
  }

  // order_ = the primitives with an entity, grouped by entity, then all of them.
  std::vector<int> with_entity;
  int max_entity = -1;
  for (int i = 0; i < n; ++i)
    if (prim_entity_[i] >= 0) {
      with_entity.push_back(i);
      max_entity = std::max(max_entity, prim_entity_[i]);
    }
  std::stable_sort(with_entity.begin(), with_entity.end(),
                   [&](int a, int b) { return prim_entity_[a] < prim_entity_[b]; });
  order_ = with_entity;
  order_.resize(with_entity.size() + n);
  std::iota(order_.begin() + with_entity.size(), order_.end(), 0);

  // The entity trees and the tree over all primitives sort disjoint ranges
  // of order_ and have the same cost: on large inputs they are built side by
  // side into separate node arrays, then the second is appended with its
  // child indices shifted, which is the layout of building them in turn.
  nodes_.clear();
  nodes_.reserve(2 * static_cast<size_t>(n) + 2);  // each of the two has < n nodes
  entity_root_.assign(max_entity + 1, -1);
  std::vector<Node> all_nodes;
  all_nodes.reserve(static_cast<size_t>(n) + 1);
  auto build_entity_trees = [&] {
    for (size_t i = 0; i < with_entity.size();) {
      size_t j = i;
      while (j < with_entity.size() && prim_entity_[with_entity[j]] == prim_entity_[with_entity[i]]) ++j;
      entity_root_[prim_entity_[with_entity[i]]] =
          build_node(static_cast<int>(i), static_cast<int>(j - i), boxes, nodes_);
      i = j;
    }
  };
  int all_root = -1;
  auto build_all_tree = [&] {
    if (n > 0) all_root = build_node(static_cast<int>(with_entity.size()), n, boxes, all_nodes);
  };
  WorkerPool pool(n >= kMinPrimsForTwoThreads ? std::min(2, worker_threads(threads)) : 1);
  pool.run(2, 1, [&](int, int b, int e) {
    for (int t = b; t < e; ++t) t == 0 ? build_entity_trees() : build_all_tree();
  });
  const int base = static_cast<int>(nodes_.size());
  for (Node node : all_nodes) {
    if (node.left >= 0) {  // internal
      node.left += base;
      node.right += base;
    }
    nodes_.push_back(node);
  }
  all_root_ = all_root < 0 ? -1 : all_root + base;
}

int Bvh::build_node(int first, int count, const PrimBoxes& boxes, std::vector<Node>& nodes) {
  const int id = static_cast<int>(nodes.size());
  nodes.emplace_back();
  const std::vector<Vector3d>& centroid = boxes.centroid;
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vector3d clo = lo, chi = hi;
  for (int i = first; i < first + count; ++i) {
    const int prim = order_[i];
    lo = lo.cwiseMin(boxes.lo[prim]);
    hi = hi.cwiseMax(boxes.hi[prim]);
    clo = clo.cwiseMin(centroid[prim]);
    chi = chi.cwiseMax(centroid[prim]);
  }
  nodes[id].lo = lo;
  nodes[id].hi = hi;
  if (count <= kLeafSize) {
    nodes[id].first = first;
    nodes[id].count = count;
    return id;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count,
                   [&](int a, int b) { return centroid[a][axis] < centroid[b][axis]; });
  const int left = build_node(first, half, boxes, nodes);
  const int right = build_node(first + half, count - half, boxes, nodes);
  nodes[id].left = left;
  nodes[id].right = right;
  return id;
}

BvhHit Bvh::closest_on_prim(int prim, const Vector3d& p, double prune2) const {
  BvhHit hit;
  hit.prim = prim;
  const auto& pv = prim_verts_[prim];
  if (nverts_per_prim_ == 4) {
    const BilinearHit b = closest_on_bilinear(p, points_[pv[0]], points_[pv[1]], points_[pv[2]],
                                              points_[pv[3]], prune2);
    hit.point = b.point;
    hit.bary = {b.u, b.v, 0};
    hit.dist2 = b.dist2;
    return hit;
  }
  if (nverts_per_prim_ == 3) {
    hit.point = closest_on_triangle(p, points_[pv[0]], points_[pv[1]], points_[pv[2]], hit.bary);
  } else {
    double t;
    hit.point = closest_on_segment(p, points_[pv[0]], points_[pv[1]], t);
    hit.bary = {1 - t, t, 0};
  }
  hit.dist2 = (p - hit.point).squaredNorm();
  return hit;
}

BvhHit Bvh::closest(const Vector3d& p, int entity) const {
  const int root = has_entity(entity) ? entity_root_[entity] : all_root_;
  BvhHit best;
  best.point = p;
  if (root < 0) return best;
  // Depth of a median-split tree is about log2(n / kLeafSize); each level
  // leaves at most one node pending, so 128 entries is far more than needed.
  struct Pending {
    int node;
    double dist2;
  };
  std::array<Pending, 128> stack;
  int top = 0;
  stack[top++] = {root, box_dist2(p, nodes_[root].lo, nodes_[root].hi)};
  while (top > 0) {
    const Pending cur = stack[--top];
    if (cur.dist2 >= best.dist2) continue;
    const Node& node = nodes_[cur.node];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const BvhHit hit = closest_on_prim(order_[i], p, best.dist2);
        if (hit.dist2 < best.dist2 || (hit.dist2 == best.dist2 && hit.prim < best.prim)) best = hit;
      }
      continue;
    }
    double dl = box_dist2(p, nodes_[node.left].lo, nodes_[node.left].hi);
    double dr = box_dist2(p, nodes_[node.right].lo, nodes_[node.right].hi);
    int near = node.left, far = node.right;
    if (dr < dl) {
      std::swap(near, far);
      std::swap(dl, dr);
    }
    HF_DEBUG_ASSERT(top + 2 <= static_cast<int>(stack.size()));
    stack[top++] = {far, dr};
    stack[top++] = {near, dl};
  }
  return best;
}

}  // namespace hexframe
