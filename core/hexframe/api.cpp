#include "hexframe/api.h"

#include <utility>

#include "hexframe/analysis/topology.h"
#include "hexframe/io/by_extension.h"
#include "hexframe/io/file_io.h"
#include "hexframe/io/write_msh.h"
#include "hexframe/optimize/option_registry.h"
#include "hexframe/optimize/pipeline.h"

namespace hexframe {

namespace {

// read_mesh_bytes on a copy of the bytes or on bytes the reader may keep.
template <class Bytes>
HexMesh read_checked(Bytes&& bytes, const std::string& name, HexTopology* topology) {
  const Format format = format_of_name(name);
  HexMesh mesh = read_by_format(format, std::forward<Bytes>(bytes), name);
  validate_mesh(mesh, name);
  HexTopology topo = build_topology(mesh, name);  // refuses non-manifold meshes
  if (topology) *topology = std::move(topo);
  return mesh;
}

}  // namespace

HexMesh read_mesh_bytes(const std::string& bytes, const std::string& name,
                        HexTopology* topology) {
  return read_checked(bytes, name, topology);
}

HexMesh read_mesh(const std::string& path, HexTopology* topology) {
  if (format_of_name(path) == Format::Unknown)
    throw Error(path + ": unknown mesh format (expected .msh, .mesh or .vtk)");
  return read_checked(read_file(path), path, topology);  // the file's bytes move into the mesh
}

std::string write_mesh_bytes(const HexMesh& mesh, const std::string& name,
                             const WriteOptions& options) {
  const Format format = format_of_name(name);
  if (format == Format::Unknown)
    throw Error(name + ": unknown output format (expected .msh, .mesh or .vtk)");
  return write_by_format(format, mesh, options.msh_version, options.binary);
}

void write_mesh(const HexMesh& mesh, const std::string& path, const WriteOptions& options) {
  if (format_of_name(path) == Format::Msh) {  // streamed: a binary source is not copied in memory first
    write_file_atomic_from(path, [&](const ByteSink& sink) {
      write_msh_to(mesh, options.msh_version, options.binary, sink);
    });
    return;
  }
  write_file_atomic(path, write_mesh_bytes(mesh, path, options));
}

Report optimize(HexMesh& mesh, const Options& options, const ProgressFn& progress,
                const BoundaryClasses* classes, const ReferenceSurface* surface) {
  validate_options(options);  // the front ends' ranges hold for C++ callers too
  std::vector<Eigen::Vector3d> points = mesh.points;
  Report report = run_pipeline(mesh, points, options, progress, classes, surface);
  mesh.points = std::move(points);
  return report;
}

Report optimize_with_topology(HexMesh& mesh, const HexTopology& topology, const Options& options,
                              const ProgressFn& progress) {
  validate_options(options);
  std::vector<Eigen::Vector3d> points = mesh.points;
  Report report = run_pipeline(mesh, points, options, progress, nullptr, nullptr, &topology);
  mesh.points = std::move(points);
  return report;
}

const char* version() { return HEXFRAME_VERSION; }

}  // namespace hexframe
