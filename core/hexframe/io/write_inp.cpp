#include "hexframe/io/write_inp.h"

#include "hexframe/io/patch_coordinates.h"
#include "hexframe/util/error.h"

namespace hexframe {

namespace {

std::string write_clean(const HexMesh& mesh) {
  std::string out = "*HEADING\nhexframe\n*NODE\n";
  out.reserve(64 + mesh.points.size() * 64 + mesh.hexes.size() * 64);
  for (int v = 0; v < mesh.nverts(); ++v) {
    append_int(out, v + 1);
    out += ", ";
    out += format_point(mesh.points[v], ", ");
    out += '\n';
  }
  // Hexes in their order; a new *ELEMENT block where the tag changes.
  for (int h = 0; h < mesh.nhexes(); ++h) {
    const int tag = mesh.hex_tags.empty() ? 0 : mesh.hex_tags[h];
    if (h == 0 || tag != mesh.hex_tags[h - 1]) {
      out += "*ELEMENT, TYPE=C3D8, ELSET=TAG";
      append_int(out, tag);
      out += '\n';
    }
    append_int(out, h + 1);
    for (int v : mesh.hexes[h]) {
      out += ", ";
      append_int(out, v + 1);
    }
    out += '\n';
  }
  // Boundary quads as SFM3D4 surface elements, which read_inp reads back as quads.
  for (std::size_t q = 0; q < mesh.quads.size(); ++q) {
    if (q == 0) out += "*ELEMENT, TYPE=SFM3D4, ELSET=BOUNDARY\n";
    append_int(out, mesh.nhexes() + static_cast<long long>(q) + 1);
    for (int v : mesh.quads[q]) {
      out += ", ";
      append_int(out, v + 1);
    }
    out += '\n';
  }
  int n = 0;
  for (int v = 0; v < mesh.nverts(); ++v) {
    if (!mesh.vert_is_locked(v)) continue;
    if (n == 0) out += "*NSET, NSET=FIXED\n";
    if (n > 0) out += n % 16 == 0 ? ",\n" : ", ";
    append_int(out, v + 1);
    ++n;
  }
  if (n > 0) out += '\n';
  return out;
}

}  // namespace

std::string write_inp(const HexMesh& mesh, int binary) {
  if (binary == 1) throw Error("Abaqus .inp files are text only (no --binary)");
  // A source whose hexes were relabeled (reorient_hexes) is written anew.
  if (mesh.source && mesh.source->format == Format::Inp && !mesh.source->hexes_relabeled)
    return patch_coordinates(mesh, ", ");
  return write_clean(mesh);
}

}  // namespace hexframe
