// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/analysis/boundary.h"
#include "hexframe/util/error.h"
namespace hexframe {
BoundaryClasses classify_boundary(const HexMesh&, const HexTopology&, const BoundaryOptions&) { throw Error("classify_boundary not built yet"); }
}
