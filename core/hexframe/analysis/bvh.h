// Bvh: an axis-aligned bounding-box tree over triangles, segments or bilinear
// quads, for closest-point queries, optionally restricted to one entity
// (patch / curve).
//
// Input : vertex positions, primitives as vertex-index triples (triangles),
//         pairs (segments) or quadruples (quads, each the bilinear patch of
//         its four corners in order, analysis/bilinear_patch.h), and one
//         entity id per primitive (any int; ids < 0 belong to no entity and
//         are found only by unfiltered queries).
// Build : one tree per entity id >= 0 plus one tree over all primitives, all
//         in one node array. Each tree is built top-down by a median split of
//         the primitive centroids along the longest axis of their bounding
//         box (std::nth_element), at most kLeafSize primitives per leaf.
//         Cost O(n log n) time, O(n) memory (about 4n nodes).
// Query : closest(p, entity) returns the closest point over the primitives of
//         `entity`, or over all primitives when entity < 0 or has none.
//         Depth-first, nearer child first, boxes farther than the best
//         distance found so far are pruned; O(log n) typical. A box bounds
//         its primitives' corners, hence their convex hulls, hence a
//         bilinear patch too: the pruning never drops a closer primitive.
//         A quad is solved only when its 4-triangle split less the split's
//         gap is nearer than the best so far. The query is
//         const and keeps its state on the stack, so any number of threads
//         may query one Bvh at once. An empty Bvh returns a hit with
//         prim = -1 and point = p.
// Bad input: vertex indices out of range throw hexframe::Error.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <vector>

namespace hexframe {

struct BvhHit {
  int prim = -1;                 // index of the primitive hit, -1 when none
  Eigen::Vector3d point;         // closest point
  Eigen::Vector3d bary{0, 0, 0}; // weights of the primitive's vertices (segments: 2;
                                 // quads: (u, v, 0), the patch parameters)
  double dist2 = std::numeric_limits<double>::infinity();  // squared distance
};

// The primitive tests. Closest point of segment [a, b] to p, t in [0, 1]
// the weight of b; of triangle abc to p, w the weights of a, b, c (by the
// Voronoi regions of its vertices, edges and face; a degenerate triangle by
// its best edge).
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, double& t);
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                    Eigen::Vector3d& w);

class Bvh {
 public:
  static constexpr int kLeafSize = 4;
  // Below this many primitives the two kinds of tree are built on one thread.
  static constexpr int kMinPrimsForTwoThreads = 20000;

  Bvh() = default;
  // threads: as Options::threads (0: every usable core); the build uses
  // two when allowed and the input is large.
  static Bvh triangles(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<std::array<int, 3>>& tris, const std::vector<int>& entity,
                       int threads = 0);
  static Bvh segments(const std::vector<Eigen::Vector3d>& points,
                      const std::vector<std::array<int, 2>>& segs, const std::vector<int>& entity,
                      int threads = 0);
  static Bvh quads(const std::vector<Eigen::Vector3d>& points,
                   const std::vector<std::array<int, 4>>& quads, const std::vector<int>& entity,
                   int threads = 0);

  BvhHit closest(const Eigen::Vector3d& p, int entity = -1) const;

  int nprims() const { return static_cast<int>(prim_verts_.size()); }
  // Whether some primitive carries entity id e.
  bool has_entity(int e) const {
    return e >= 0 && e < static_cast<int>(entity_root_.size()) && entity_root_[e] >= 0;
  }
  // The positions and a primitive's vertex indices, as given to the build
  // (a triangle's fourth index repeats its third, a segment's its second).
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const std::array<int, 4>& prim_verts(int prim) const { return prim_verts_[prim]; }
  // Closest point of one primitive (exposed for tests and brute force).
  // prune2: a quad that provably has no point within this squared distance
  // is not solved (dist2 = infinity).
  BvhHit closest_on_prim(int prim, const Eigen::Vector3d& p,
                         double prune2 = std::numeric_limits<double>::infinity()) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1;   // internal: index of the first child (the second is `right`)
    int right = -1;
    int first = 0;   // leaf: range [first, first + count) of `order_`
    int count = 0;   // > 0 for leaves
  };

  struct PrimBoxes {  // per primitive, during the build only
    std::vector<Eigen::Vector3d> centroid, lo, hi;
  };

  void build(int nverts_per_prim, int threads);
  // Builds the subtree over order_[first, first + count) into `nodes`
  // (child indices into `nodes`); returns its root there.
  int build_node(int first, int count, const PrimBoxes& boxes, std::vector<Node>& nodes);

  std::vector<Eigen::Vector3d> points_;
  std::vector<std::array<int, 4>> prim_verts_;  // segments use the first two, triangles three
  int nverts_per_prim_ = 3;
  std::vector<int> prim_entity_;
  std::vector<int> order_;        // primitive indices, grouped per tree
  std::vector<Node> nodes_;
  std::vector<int> entity_root_;  // per entity id, -1 when it has no primitive
  int all_root_ = -1;
};

}  // namespace hexframe
