// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/util/error.h"
namespace hexframe {
std::unique_ptr<ReferenceSurface> make_mesh_surface(const HexMesh&, const std::vector<Eigen::Vector3d>&, const HexTopology&, const BoundaryClasses&) { throw Error("make_mesh_surface not built yet"); }
}
