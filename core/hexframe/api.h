// hexframe's public entry: read, measure, optimize, write.
//
// Front ends (the CLI, gmsh_plugin, wasm) call these functions and nothing
// deeper. Bad input throws hexframe::Error with a one-line message naming the
// file and place; expected outcomes (inverted hexes remain, the input was
// kept) are Report fields.
#pragma once

#include <memory>
#include <string>

#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/io/file_io.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/optimize/options.h"
#include "hexframe/util/error.h"

namespace hexframe {

// Output variant. msh_version: 0 = as the input (4.1 for non-MSH inputs), or
// 22, 40, 41. binary: -1 = as the input (text for non-MSH inputs), 0, 1.
// drop_unsupported: write without the element records the output format
// cannot hold (io/element_loss.h); false refuses such a write with
// hexframe::Error naming each kind and its count.
struct WriteOptions {
  int msh_version = 0;
  int binary = -1;
  bool drop_unsupported = false;
};

// Reads a mesh; the format comes from the extension (.msh, .mesh, .vtk, .vtu,
// .inp; .exo and .e in a build with Exodus II). A file without 8-node
// hexahedra is refused ("no hexahedra in NAME").
// `read_mesh_bytes` takes the file's bytes and a name used for the format and
// in messages (the wasm and test path). Validates the mesh (validate_mesh and
// build_topology's manifold check) before returning. When `topology` is not
// null it receives that topology, so that optimize need not build it again
// (building it is one of the larger serial phases of a run).
HexMesh read_mesh(const std::string& path, HexTopology* topology = nullptr);
HexMesh read_mesh_bytes(const std::string& bytes, const std::string& name,
                        HexTopology* topology = nullptr);

// Writes `mesh` with its current points. When the output format is the
// source's format and variant, every byte but the moved vertices'
// coordinates is copied from the source. write_mesh writes a temporary file
// beside `path` and renames it into place, so a failed or interrupted write
// leaves no partial file. A write that would drop element records of the
// source (boundary quads in .inp and Exodus, the tetrahedra, prisms, lines,
// ... of another format: io/element_loss.h) throws hexframe::Error naming
// them before writing anything, unless options.drop_unsupported.
void write_mesh(const HexMesh& mesh, const std::string& path, const WriteOptions& options = {});
std::string write_mesh_bytes(const HexMesh& mesh, const std::string& name,
                             const WriteOptions& options = {});
// The bytes write_mesh would write to a file named `name`, handed to `sink`
// in consecutive pieces (MSH streamed from the source, other formats in
// pieces of at most 1 MB), for a front end that writes them itself, e.g. to
// an io/atomic_file.h AtomicFile committed together with other outputs.
void write_mesh_to(const HexMesh& mesh, const std::string& name, const WriteOptions& options,
                   const ByteSink& sink);

// Optimizes `mesh.points` in place with `options`. `surface` and `classes`
// let a front end supply its own boundary (Gmsh's CAD); null means the core
// classifies the boundary itself and uses the input boundary as reference.
// Never worse: if the result is worse than the input by
// optimize/quality_order.h (more hexes inverted or collapsed, else more
// inverted, else a lower min SJ) or its boundary leaves the bound, the input
// positions are kept and Report::kept_input is set.
// Options outside their ranges (optimize/option_registry.h) throw
// hexframe::Error before anything moves.
Report optimize(HexMesh& mesh, const Options& options, const ProgressFn& progress = {},
                const BoundaryClasses* classes = nullptr, const ReferenceSurface* surface = nullptr);
// The same with the mesh's topology from read_mesh, so that it is not built
// a second time; a topology of another mesh throws hexframe::Error. (A
// separate name: front ends take &optimize as a function of five arguments.)
Report optimize_with_topology(HexMesh& mesh, const HexTopology& topology, const Options& options,
                              const ProgressFn& progress = {});

// The paper's test protocol: moves every interior, unlocked vertex by a
// random offset of length up to `amount` times its mean incident edge length
// (uniform direction, uniform radius), with a fixed seed. Boundary untouched.
void perturb(HexMesh& mesh, double amount, unsigned seed);

// The report as one JSON object (the CLI's --report, wasm, Python).
std::string report_json(const Report& report);
// Quality statistics as one JSON object (`hexframe quality --json`).
std::string quality_json(const QualityStats& stats);
// `text` as a JSON string literal (quotes, escapes), for front ends that
// build JSON around these.
std::string json_string(const std::string& text);

// "0.1.0"
const char* version();

}  // namespace hexframe
