#include "hexframe/io/write_vtk.h"

#include "hexframe/io/patch_coordinates.h"

namespace hexframe {

namespace {

// A new legacy file: POINTS double, the hexes then the boundary quads as
// CELLS / CELL_TYPES 12 and 9 (read_vtk reads type 9 back as quads) and,
// when some vertices are locked, a POINT_DATA scalar "fixed" (1 = locked, as
// Mesquite writes it) so that read_vtk locks them again. Tags and other
// formats' extra sections are not written.
std::string write_clean(const HexMesh& mesh) {
  std::string out;
  out.reserve(128 + mesh.points.size() * 64 + mesh.hexes.size() * 64);
  out += "# vtk DataFile Version 3.0\nhexframe\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS ";
  append_int(out, mesh.nverts());
  out += " double\n";
  for (const Eigen::Vector3d& p : mesh.points) {
    out += format_point(p);
    out += '\n';
  }
  const long long nquads = static_cast<long long>(mesh.quads.size());
  out += "\nCELLS ";
  append_int(out, mesh.nhexes() + nquads);
  out += ' ';
  append_int(out, 9LL * mesh.nhexes() + 5LL * nquads);
  out += '\n';
  for (const auto& hex : mesh.hexes) {
    out += '8';
    for (int v : hex) {
      out += ' ';
      append_int(out, v);
    }
    out += '\n';
  }
  for (const auto& quad : mesh.quads) {
    out += '4';
    for (int v : quad) {
      out += ' ';
      append_int(out, v);
    }
    out += '\n';
  }
  out += "\nCELL_TYPES ";
  append_int(out, mesh.nhexes() + nquads);
  out += '\n';
  for (int h = 0; h < mesh.nhexes(); ++h) out += "12\n";
  for (long long q = 0; q < nquads; ++q) out += "9\n";
  bool any_locked = false;
  for (auto l : mesh.locked) any_locked = any_locked || l != 0;
  if (any_locked) {
    out += "\nPOINT_DATA ";
    append_int(out, mesh.nverts());
    out += "\nSCALARS fixed int 1\nLOOKUP_TABLE default\n";
    for (int v = 0; v < mesh.nverts(); ++v) out += mesh.vert_is_locked(v) ? "1\n" : "0\n";
  }
  return out;
}

}  // namespace

std::string write_vtk(const HexMesh& mesh) {
  if (mesh.source && mesh.source->format == Format::Vtk && !mesh.source->binary &&
      !mesh.source->hexes_relabeled)
    return patch_coordinates(mesh);
  return write_clean(mesh);
}

}  // namespace hexframe
