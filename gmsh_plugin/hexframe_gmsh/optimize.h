// hexframe::gmsh::optimize: optimize the hexahedra of the current Gmsh model
// in place, with every boundary node on its CAD entity or, where that
// cannot give valid hexes, within Options::max_boundary_deviation of it.
//
// Input : an initialized Gmsh API whose current model holds 8-node hexes
//         (after gmsh::model::mesh::generate(3), gmsh::open of a .msh, ...),
//         and the core's Options (the same fields as the CLI's flags).
// Steps : read_model_mesh (Gmsh's classification -> S/F/C), CadSurface (CAD
//         reference, the core's mesh reference for discrete entities), the
//         core's hexframe::optimize on CadSurface::inner() (closed forms and
//         the mesh reference: no Gmsh query in the inner iterations), with
//         untangle_rescue and polish_release off and at most 50 untangle
//         iterations per pass; then finish: snap_to_model and keep_off_cad
//         (write_back.h). When hexes are still inverted there, an off-CAD
//         pass (untangle with its rescue, without its sliding levels, then
//         polish, on the full untangle_max_iter) runs around them and is
//         adopted when better.
//         Periodic slaves are Fixed during the run and set from their
//         masters afterwards; when that moved any slave, a second core run
//         with masters and slaves Fixed lets their neighbours adapt.
//         Never worse, fewer inverted wins: if the written result has more
//         inverted hexes than the input, or as many with a lower min SJ,
//         nothing is written and Report::kept_input is set.
//         max_boundary_deviation 0 keeps every node on its entity.
// Output: the core's Report, with input/output quality, boundary_deviation
//         (the CAD deviation), folded_hexes and the message measured here on
//         the positions as written to Gmsh; RunInfo (optional) says what the
//         translation did, including each node left off the CAD.
// Throws hexframe::Error on Gmsh errors (with Gmsh's message) and on bad
// input; the model is left unchanged then. Gmsh is never left busy: this
// layer only queries and calls setNode. Cost: that of the core (up to three
// runs), plus a few Gmsh queries per entity at construction and a batch of
// evaluations per surface at the write-back.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "hexframe/api.h"

namespace hexframe::gmsh {

// A node written off its CAD entity: its Gmsh tag, its entity, and its
// distance from the entity's closest point relative to the diagonal.
struct OffCadRecord {
  std::size_t node = 0;
  int dim = -1, tag = -1;
  double distance = 0;
};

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
  bool off_cad_pass = false;  // the off-CAD pass (optimize.cpp) was adopted
  int nodes_written = 0;     // setNode calls
  int nodes_unparametrized = 0;  // written without uv/t (Gmsh could not parametrize)
  long cad_queries = 0;      // CAD closest-point queries made for the core
  double seconds_cad = 0;    // time in them (part of seconds_core)
  double seconds_read = 0, seconds_core = 0, seconds_write = 0;
  // With every moved node snapped onto its CAD entity (before any node is
  // left off it): inverted hexes and min SJ.
  int inverted_on_cad = 0;
  double min_sj_on_cad = 0;
  // Nodes written off their CAD entity (keep_off_cad, within
  // Options::max_boundary_deviation), and the largest distance, relative to
  // the bounding-box diagonal; off_cad lists each such node.
  int nodes_off_cad = 0;
  double cad_deviation = 0;
  std::vector<OffCadRecord> off_cad;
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
