// ReferenceSurface: where boundary vertices must stay, as closest-point queries.
//
// The optimizer asks for the closest point of a surface patch (with its unit
// normal, pointing out of the volume) or of a feature curve (with its unit
// tangent). Entity ids are those of BoundaryClasses (patch ids for surfaces,
// curve ids for curves). The core implements it over the input mesh's own
// boundary (make_mesh_surface); gmsh_plugin implements it with CAD queries.
// Implementations must be safe to call from several threads at once.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

struct SurfacePoint {
  Eigen::Vector3d point;
  Eigen::Vector3d direction;  // unit normal (surfaces) or unit tangent (curves)
};

class ReferenceSurface {
 public:
  virtual ~ReferenceSurface() = default;
  // Closest point to p on surface patch `patch`, and the outward unit normal.
  virtual SurfacePoint closest_on_patch(int patch, const Eigen::Vector3d& p) const = 0;
  // Closest point to p on feature curve `curve`, and the unit tangent.
  virtual SurfacePoint closest_on_curve(int curve, const Eigen::Vector3d& p) const = 0;
};

// The input's own boundary as the reference surface.
//   points   the reference positions, one per mesh vertex (usually the
//            input's mesh.points; kept by value, later edits do not matter).
//   classes  classify_boundary's result for this mesh and topology: patches
//            from quad_patch, curves from feature_edges / edge_curve. Classes
//            made elsewhere with ncurves > 0 but no feature_edges (e.g. from
//            Gmsh's classification) get their curves rebuilt: the boundary
//            edges between two patches (or not shared by two boundary quads),
//            each in the curve of a Feature end vertex (in no curve when
//            neither end is Feature), and the edges joining two Feature
//            vertices of one curve (seams inside one patch).
// Surfaces: each boundary quad is the bilinear patch of its four corners
// (analysis/bilinear_patch.h), the surface the hex mesh's faces stand for,
// and carries the quad's patch; closest_on_patch returns the closest point
// of those patches. The 4-triangle split of each quad around its center
// (the mean of its corners) is only the search's first test: a quad is
// solved exactly when its split, less the split's proven gap to the patch
// (|twist| / 16), is nearer than the best so far. The stages that project
// onto this surface and BoundaryDeviation that bounds the distance to it
// thus work on one surface: the input's faces.
// The normal returned is the split's, a smooth stand-in for the patches':
// the area-weighted vertex normals, averaged per (vertex, patch), and the
// quad center's, interpolated by the barycentric weights of p's closest
// point on the nearest triangle of the winning quad's split, then
// normalized. Continuous across the quads of one patch; on a feature the
// normal of the patch asked for is not blended with the neighbouring
// patch's. Outward, as the boundary quads of build_topology. (Where the interpolated normal vanishes
// the triangle's own normal is returned.)
// Curves: one segment per feature edge, carrying its curve id. Edges of a
// chain are oriented consistently, and the tangent is interpolated along the
// segment between end tangents: the mean direction of the two edges at a
// vertex inside its chain, the edge's own direction at a chain end.
// Unknown or negative ids (no quad / segment carries them) query the
// whole surface / all curves. With no curve at all, closest_on_curve returns
// the closest surface point and a zero tangent; with an empty boundary,
// p itself and a zero direction.
// Queries are const and allocation-free: safe from any number of threads.
// Bad input: `points` of another size, a topology or classes of another mesh
// throw hexframe::Error. Build O(n log n), query O(log n) typical (one BVH
// per kind with a tree per entity, see analysis/bvh.h; `threads` bounds the
// build's threads as Options::threads does, 0: every usable core). A surface
// query solves the few quads the split does not rule out, each with a
// Newton iteration of about 2 steps on a mesh face; answers are the same on
// every platform and thread count (plain arithmetic in a fixed order).
std::unique_ptr<ReferenceSurface> make_mesh_surface(const HexMesh& mesh,
                                                    const std::vector<Eigen::Vector3d>& points,
                                                    const HexTopology& topo,
                                                    const BoundaryClasses& classes,
                                                    int threads = 0);

}  // namespace hexframe
