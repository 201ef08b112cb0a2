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

// The input's own boundary as the reference: each boundary quad split into
// triangles, one bounding-volume hierarchy per query kind, filtered by patch
// or curve id. `points` are the reference positions (usually the input's).
// Build O(n log n), query O(log n) typical.
std::unique_ptr<ReferenceSurface> make_mesh_surface(const HexMesh& mesh,
                                                    const std::vector<Eigen::Vector3d>& points,
                                                    const HexTopology& topo,
                                                    const BoundaryClasses& classes);

}  // namespace hexframe
