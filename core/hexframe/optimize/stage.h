// Stage: the one small interface every optimizer stage implements.
//
// A stage reads the shared, read-only StageInput and moves `points` (one per
// mesh vertex) toward a better mesh. It never changes connectivity, never
// moves a vertex classed Fixed, keeps boundary vertices on the reference
// surface (within Options::max_boundary_deviation), and reports progress
// through StageInput::progress, stopping early when it returns false.
// Expected outcomes (no gain, still inverted) go in StageResult, not in
// exceptions.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/boundary_deviation.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/optimize/options.h"

namespace hexframe {

struct StageInput {
  const HexMesh& mesh;                          // connectivity
  const HexTopology& topo;
  const BoundaryClasses& classes;
  const ReferenceSurface& surface;
  const std::vector<Eigen::Vector3d>& input_points;  // positions before the pipeline
  const Options& options;
  double diagonal;                              // input bounding-box diagonal
  // Returns false when the run must stop (cancel or time limit).
  std::function<bool(const Progress&)> progress;
  // What the pipeline bounds after every stage (analysis/boundary_deviation.h)
  // and the bound (absolute; < 0: none): a stage that moves the boundary
  // may refuse a trial that would break it. Null when the caller (a test
  // driving one stage) has no meter.
  const BoundaryDeviation* deviation = nullptr;
  double deviation_bound = -1;
};

struct StageResult {
  int iterations = 0;
  bool cancelled = false;
  std::string note;
  std::vector<int> solver_iterations;  // per iteration, CG iterations of its main solve (frame)
  double solver_seconds = 0;           // time in those solves
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string name() const = 0;
  virtual StageResult run(const StageInput& in, std::vector<Eigen::Vector3d>& points) = 0;
};

}  // namespace hexframe
