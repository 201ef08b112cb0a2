#include "hexframe/api.h"

#include <algorithm>
#include <utility>

#include "hexframe/analysis/topology.h"
#include "hexframe/io/by_extension.h"
#include "hexframe/io/element_loss.h"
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
  // One rule for every format (the readers themselves accept a file without
  // hexes, e.g. to read its other elements in tests).
  if (mesh.hexes.empty()) throw Error("no hexahedra in " + name + " (hexframe works on 8-node hexahedra)");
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
    throw Error(path + ": unknown mesh format (expected " + std::string(known_extensions()) + ")");
  return read_checked(read_file(path), path, topology);  // the file's bytes move into the mesh
}

std::string write_mesh_bytes(const HexMesh& mesh, const std::string& name,
                             const WriteOptions& options) {
  const Format format = format_of_name(name);
  if (format == Format::Unknown)
    throw Error(name + ": unknown output format (expected " + std::string(known_extensions()) + ")");
  if (!options.drop_unsupported) refuse_element_loss(mesh, format, name);
  return write_by_format(format, mesh, options.msh_version, options.binary);
}

void write_mesh_to(const HexMesh& mesh, const std::string& name, const WriteOptions& options,
                   const ByteSink& sink) {
  if (format_of_name(name) == Format::Msh) {  // streamed: a binary source is not copied in memory first
    if (!options.drop_unsupported) refuse_element_loss(mesh, Format::Msh, name);
    return write_msh_to(mesh, options.msh_version, options.binary, sink);
  }
  const std::string bytes = write_mesh_bytes(mesh, name, options);
  constexpr std::size_t kPiece = std::size_t{1} << 20;
  for (std::size_t at = 0; at < bytes.size(); at += kPiece)
    sink(bytes.data() + at, std::min(kPiece, bytes.size() - at));
}

void write_mesh(const HexMesh& mesh, const std::string& path, const WriteOptions& options) {
  write_file_atomic_from(path, [&](const ByteSink& sink) { write_mesh_to(mesh, path, options, sink); });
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
