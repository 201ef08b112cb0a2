#include "hexframe/io/write_medit.h"

#include "hexframe/io/patch_coordinates.h"

namespace hexframe {

namespace {

// A new file: the model's vertices (reference 0: HexMesh keeps no vertex
// references), hexes with hex_tags, boundary quads with quad_tags. Sections
// of other formats that HexMesh does not model (tets, physical names, data)
// are not carried over.
std::string write_clean(const HexMesh& mesh) {
  std::string out;
  out.reserve(64 + mesh.points.size() * 64 + mesh.hexes.size() * 64 + mesh.quads.size() * 32);
  out += "MeshVersionFormatted 2\nDimension 3\n\nVertices\n";
  append_int(out, mesh.nverts());
  out += '\n';
  for (const Eigen::Vector3d& p : mesh.points) {
    out += format_point(p);
    out += " 0\n";
  }
  out += "\nHexahedra\n";
  append_int(out, mesh.nhexes());
  out += '\n';
  for (int h = 0; h < mesh.nhexes(); ++h) {
    for (int lv = 0; lv < 8; ++lv) {
      append_int(out, mesh.hexes[h][lv] + 1);
      out += ' ';
    }
    append_int(out, h < static_cast<int>(mesh.hex_tags.size()) ? mesh.hex_tags[h] : 0);
    out += '\n';
  }
  if (!mesh.quads.empty()) {
    out += "\nQuadrilaterals\n";
    append_int(out, static_cast<long long>(mesh.quads.size()));
    out += '\n';
    for (std::size_t q = 0; q < mesh.quads.size(); ++q) {
      for (int k = 0; k < 4; ++k) {
        append_int(out, mesh.quads[q][k] + 1);
        out += ' ';
      }
      append_int(out, q < mesh.quad_tags.size() ? mesh.quad_tags[q] : 0);
      out += '\n';
    }
  }
  out += "\nEnd\n";
  return out;
}

}  // namespace

std::string write_medit(const HexMesh& mesh) {
  if (mesh.source && mesh.source->format == Format::Medit && !mesh.source->binary &&
      !mesh.source->hexes_relabeled)
    return patch_coordinates(mesh);
  return write_clean(mesh);
}

}  // namespace hexframe
