#include "hexframe/io/write_vtk.h"

#include <cstdint>
#include <cstring>

#include "hexframe/io/patch_coordinates.h"
#include "hexframe/io/read_vtk.h"
#include "hexframe/util/error.h"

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
  // One cell line: its vertex count, then its vertices.
  auto put_cell = [&](char count, const auto& cell) {
    out += count;
    for (int v : cell) {
      out += ' ';
      append_int(out, v);
    }
    out += '\n';
  };
  for (const auto& hex : mesh.hexes) put_cell('8', hex);
  for (const auto& quad : mesh.quads) put_cell('4', quad);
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

void append_be(std::string& out, std::uint64_t bits, int size) {
  for (int i = size - 1; i >= 0; --i) out += static_cast<char>((bits >> (8 * i)) & 0xff);
}

void append_be_int(std::string& out, int value) {
  append_be(out, static_cast<std::uint32_t>(value), 4);
}

// The same content as write_clean, BINARY: big-endian doubles and 4-byte
// ints, each block followed by '\n' as VTK writes it.
std::string write_clean_binary(const HexMesh& mesh) {
  std::string out;
  out.reserve(128 + mesh.points.size() * 28 + mesh.hexes.size() * 40);
  out += "# vtk DataFile Version 3.0\nhexframe\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS ";
  append_int(out, mesh.nverts());
  out += " double\n";
  char xyz[24];
  for (const Eigen::Vector3d& p : mesh.points) {
    point_bytes(p, /*big_endian=*/true, xyz);
    out.append(xyz, 24);
  }
  const long long nquads = static_cast<long long>(mesh.quads.size());
  out += "\nCELLS ";
  append_int(out, mesh.nhexes() + nquads);
  out += ' ';
  append_int(out, 9LL * mesh.nhexes() + 5LL * nquads);
  out += '\n';
  for (const auto& hex : mesh.hexes) {
    append_be_int(out, 8);
    for (int v : hex) append_be_int(out, v);
  }
  for (const auto& quad : mesh.quads) {
    append_be_int(out, 4);
    for (int v : quad) append_be_int(out, v);
  }
  out += "\nCELL_TYPES ";
  append_int(out, mesh.nhexes() + nquads);
  out += '\n';
  for (int h = 0; h < mesh.nhexes(); ++h) append_be_int(out, 12);
  for (long long q = 0; q < nquads; ++q) append_be_int(out, 9);
  out += '\n';
  bool any_locked = false;
  for (auto l : mesh.locked) any_locked = any_locked || l != 0;
  if (any_locked) {
    out += "POINT_DATA ";
    append_int(out, mesh.nverts());
    out += "\nSCALARS fixed int 1\nLOOKUP_TABLE default\n";
    for (int v = 0; v < mesh.nverts(); ++v) append_be_int(out, mesh.vert_is_locked(v) ? 1 : 0);
    out += '\n';
  }
  return out;
}

// A BINARY source whose POINTS are float: moved points rounded to float.
std::string patch_float_points(const HexMesh& mesh) {
  const SourceFile& src = *mesh.source;
  std::string out = src.bytes;
  for (int v = 0; v < mesh.nverts(); ++v) {
    if (mesh.points[v] == src.points[v]) continue;
    std::size_t at = src.coord_spans[v].offset;
    for (int k = 0; k < 3; ++k, at += 4) {
      const float f = static_cast<float>(mesh.points[v][k]);
      std::uint32_t bits;
      std::memcpy(&bits, &f, 4);
      std::string be;
      append_be(be, bits, 4);
      out.replace(at, 4, be);
    }
  }
  return out;
}

}  // namespace

std::string write_vtk(const HexMesh& mesh, int binary) {
  // A source whose hexes were relabeled (reorient_hexes) is written anew:
  // its element records no longer match the mesh.
  const bool vtk_source = mesh.source && mesh.source->format == Format::Vtk && !mesh.source->hexes_relabeled;
  if (binary < 0) binary = mesh.source && mesh.source->format == Format::Vtk && mesh.source->binary ? 1 : 0;
  if (vtk_source) {
    const SourceFile& src = *mesh.source;
    if ((binary != 0) != src.binary)
      throw Error(src.path + ": rewriting a legacy VTK " + (src.binary ? "BINARY" : "ASCII") +
                  " file as " + (binary ? "BINARY" : "ASCII") +
                  " is not supported (its data sections would be lost); write it in its own variant");
    if (!src.binary) return patch_coordinates(mesh);
    const auto* layout = static_cast<const VtkLayout*>(src.model.get());
    if (layout && layout->coord_bytes == 4) return patch_float_points(mesh);
    return patch_coordinates(mesh);  // doubles, big-endian
  }
  return binary ? write_clean_binary(mesh) : write_clean(mesh);
}

}  // namespace hexframe
