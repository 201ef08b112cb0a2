// hexframe::gmsh::optimize: optimize the hexahedra of the current Gmsh model
// in place, keeping every boundary node on its CAD entity.
//
// Input : an initialized Gmsh API whose current model holds 8-node hexes
//         (after gmsh::model::mesh::generate(3), gmsh::open of a .msh, ...),
//         and the core's Options (the same fields as the CLI's flags).
// Steps : read_model_mesh (Gmsh's classification -> S/F/C), CadSurface (CAD
//         reference, the core's mesh reference for discrete entities), the
//         core's hexframe::optimize, then snap_to_model + setNode for every
//         moved node, with its new parametric coordinates. Periodic slaves
//         are Fixed during the run and set from their masters afterwards;
//         when that moved any slave, a second core run with masters and
//         slaves Fixed lets their neighbours adapt. Never worse: if the
//         snapped result has more inverted hexes or a lower min SJ than the
//         input, nothing is written and Report::kept_input is set.
// Output: the core's Report, with input/output quality measured here on the
//         positions as written to Gmsh; RunInfo (optional) says what the
//         translation did.
// Throws hexframe::Error on Gmsh errors (with Gmsh's message) and on bad
// input; the model is left unchanged then. Gmsh is never left busy: this
// layer only queries and calls setNode. Cost: that of the core, plus a few
// Gmsh queries per boundary vertex and core iteration.
#pragma once

#include <functional>
#include <string>

#include "hexframe/api.h"

namespace hexframe::gmsh {

struct RunInfo {
  int nhexes = 0;
  int nverts = 0;
  int corners = 0, features = 0, surfaces = 0, interior = 0, fixed = 0;
  int locked = 0;            // shared with non-hex 3D elements
  int periodic_slaves = 0;
  int npatches = 0, ncurves = 0;
  int mesh_only_patches = 0; // answered by the mesh reference (discrete)
  int mesh_only_curves = 0;
  bool discrete = false;     // no entity had a usable CAD
  bool partitioned = false;
  bool periodic_second_pass = false;
  int nodes_written = 0;     // setNode calls
  int nodes_unparametrized = 0;  // written without uv/t (Gmsh could not parametrize)
  long cad_queries = 0;      // CAD closest-point queries made for the core
  double seconds_cad = 0;    // time in them (part of seconds_core)
  double seconds_read = 0, seconds_core = 0, seconds_write = 0;
};

// The optimizer the layer calls; tests substitute their own. Default:
// hexframe::optimize.
using CoreOptimizer = std::function<Report(HexMesh&, const Options&, const ProgressFn&,
                                           const BoundaryClasses*, const ReferenceSurface*)>;

Report optimize(const Options& options, const ProgressFn& progress = {}, RunInfo* info = nullptr,
                const CoreOptimizer& core = {});

// RunInfo as one JSON object (the "gmsh" member of the C ABI's report).
std::string run_info_json(const RunInfo& info);

}  // namespace hexframe::gmsh
