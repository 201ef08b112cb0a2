// PLACEHOLDER until its owner lands the real implementation.
#include "hexframe/optimize/pipeline.h"
#include "hexframe/util/error.h"
namespace hexframe {
Report run_pipeline(const HexMesh&, std::vector<Eigen::Vector3d>&, const Options&, const ProgressFn&, const BoundaryClasses*, const ReferenceSurface*) { throw Error("optimizer not built yet"); }
}
