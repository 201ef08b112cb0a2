#include "hexframe/io/write_vtu.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "hexframe/io/patch_coordinates.h"
#include "hexframe/io/read_vtu.h"
#include "hexframe/util/error.h"

namespace hexframe {

namespace {

void put_double(std::string& out, double d, int size, bool little_endian) {
  if (size == 4) {
    const float f = static_cast<float>(d);
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    vtu_put_word(out, u, 4, little_endian);
  } else {
    std::uint64_t u;
    std::memcpy(&u, &d, 8);
    vtu_put_word(out, u, 8, little_endian);
  }
}

struct Edit {
  std::size_t begin, end;
  std::string text;
};

std::string apply(const std::string& bytes, std::vector<Edit> edits) {
  std::sort(edits.begin(), edits.end(), [](const Edit& a, const Edit& b) { return a.begin < b.begin; });
  std::string out;
  out.reserve(bytes.size() + 64);
  std::size_t at = 0;
  for (const Edit& e : edits) {
    out.append(bytes, at, e.begin - at);
    out += e.text;
    at = e.end;
  }
  out.append(bytes, at, std::string::npos);
  return out;
}

std::string patch_vtu(const HexMesh& mesh) {
  const SourceFile& src = *mesh.source;
  const auto& m = *static_cast<const VtuModel*>(src.model.get());
  bool moved = false;
  for (int v = 0; v < mesh.nverts() && !moved; ++v) moved = mesh.points[v] != src.points[v];
  if (!moved) return src.bytes;
  if (m.layout == VtuModel::Layout::Ascii) return patch_coordinates(mesh);
  const bool in_place = !m.base64 && !m.block.compressed;
  if (in_place && m.coord_bytes == 8) return patch_coordinates(mesh);  // binary spans, file byte order
  if (in_place) {
    std::string out = src.bytes;
    for (int v = 0; v < mesh.nverts(); ++v) {
      if (mesh.points[v] == src.points[v]) continue;
      std::string b;
      for (int k = 0; k < 3; ++k) put_double(b, mesh.points[v][k], 4, m.block.little_endian);
      out.replace(src.coord_spans[v].offset, 12, b);
    }
    return out;
  }
  std::string data;
  data.reserve(mesh.points.size() * 3 * m.coord_bytes);
  for (const Eigen::Vector3d& p : mesh.points)
    for (int k = 0; k < 3; ++k) put_double(data, p[k], m.coord_bytes, m.block.little_endian);
  const VtuEncoded e = vtu_block_encode(data, m.block, m.block_size, src.path);
  std::string block;
  if (!m.base64) block = e.header + e.data;
  else if (m.header_apart) block = base64_encode(e.header) + base64_encode(e.data);
  else block = base64_encode(e.header + e.data);
  std::vector<Edit> edits;
  const long long delta = static_cast<long long>(block.size()) - static_cast<long long>(m.end - m.begin);
  edits.push_back({m.begin, m.end, std::move(block)});
  if (m.layout == VtuModel::Layout::Appended && delta != 0)
    for (const VtuModel::Offset& o : m.later_offsets) {
      std::string digits;
      append_int(digits, static_cast<long long>(o.offset) + delta);
      edits.push_back({o.value_begin, o.value_end, digits});
    }
  return apply(src.bytes, std::move(edits));
}

// One DataArray of a new file: base64 of an uncompressed UInt64-header block,
// or the ascii values.
void data_array(std::string& out, const char* type, const char* name, int ncomp, bool binary,
                const std::string& le_bytes, const std::string& ascii) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\" Name=\"";
  out += name;
  out += '"';
  if (ncomp != 1) {
    out += " NumberOfComponents=\"";
    append_int(out, ncomp);
    out += '"';
  }
  out += binary ? " format=\"binary\">\n          " : " format=\"ascii\">\n";
  if (binary) {
    std::string block;
    vtu_put_word(block, le_bytes.size(), 8, true);
    block += le_bytes;
    out += base64_encode(block);
    out += '\n';
  } else {
    out += ascii;
  }
  out += "        </DataArray>\n";
}

// The "fixed" point array: 1 for locked vertices.
void fixed_array(std::string& out, const HexMesh& mesh, bool binary) {
  std::string raw, text;
  for (int v = 0; v < mesh.nverts(); ++v) {
    const bool l = mesh.vert_is_locked(v);
    if (binary) raw += static_cast<char>(l ? 1 : 0);
    else text += l ? "          1\n" : "          0\n";
  }
  data_array(out, "UInt8", "fixed", 1, binary, raw, text);
}

void points_array(std::string& out, const HexMesh& mesh, bool binary) {
  std::string raw, text;
  for (const Eigen::Vector3d& p : mesh.points) {
    if (binary) {
      for (int k = 0; k < 3; ++k) put_double(raw, p[k], 8, true);
    } else {
      text += "          ";
      text += format_point(p);
      text += '\n';
    }
  }
  data_array(out, "Float64", "Points", 3, binary, raw, text);
}

// The hexes' then the quads' vertex lists.
void connectivity_array(std::string& out, const HexMesh& mesh, bool binary) {
  std::string raw, text;
  // One cell's vertex list (8 for a hex, 4 for a quad), in either variant.
  auto put_cell = [&](const auto& cell) {
    if (!binary) text += "         ";
    for (int v : cell) {
      if (binary) {
        vtu_put_word(raw, static_cast<std::uint64_t>(static_cast<long long>(v)), 8, true);
      } else {
        text += ' ';
        append_int(text, v);
      }
    }
    if (!binary) text += '\n';
  };
  for (const auto& hex : mesh.hexes) put_cell(hex);
  for (const auto& quad : mesh.quads) put_cell(quad);
  data_array(out, "Int64", "connectivity", 1, binary, raw, text);
}

// Where each cell's vertex list ends, and each cell's VTK type (12 hex, 9 quad).
void offsets_and_types_arrays(std::string& out, const HexMesh& mesh, bool binary) {
  std::string raw, text;
  const long long nhexes = mesh.nhexes(), ncells = nhexes + static_cast<long long>(mesh.quads.size());
  for (long long c = 1; c <= ncells; ++c) {
    const long long offset = c <= nhexes ? 8 * c : 8 * nhexes + 4 * (c - nhexes);
    if (binary) {
      vtu_put_word(raw, static_cast<std::uint64_t>(offset), 8, true);
    } else {
      text += "          ";
      append_int(text, offset);
      text += '\n';
    }
  }
  data_array(out, "Int64", "offsets", 1, binary, raw, text);
  raw.assign(mesh.hexes.size(), static_cast<char>(12));
  raw.append(mesh.quads.size(), static_cast<char>(9));
  text.clear();
  for (int h = 0; h < mesh.nhexes(); ++h) text += "          12\n";
  for (std::size_t q = 0; q < mesh.quads.size(); ++q) text += "          9\n";
  data_array(out, "UInt8", "types", 1, binary, raw, text);
}

std::string write_clean(const HexMesh& mesh, bool binary) {
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"";
  append_int(out, mesh.nverts());
  out += "\" NumberOfCells=\"";
  append_int(out, mesh.nhexes() + static_cast<long long>(mesh.quads.size()));
  out += "\">\n";
  bool any_locked = false;
  for (auto l : mesh.locked) any_locked = any_locked || l != 0;
  if (any_locked) {
    out += "      <PointData>\n";
    fixed_array(out, mesh, binary);
    out += "      </PointData>\n";
  }
  out += "      <Points>\n";
  points_array(out, mesh, binary);
  out += "      </Points>\n      <Cells>\n";
  connectivity_array(out, mesh, binary);
  offsets_and_types_arrays(out, mesh, binary);
  out += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

}  // namespace

std::string write_vtu(const HexMesh& mesh, int binary) {
  // A source whose hexes were relabeled (reorient_hexes) is written anew.
  const bool vtu_source = mesh.source && mesh.source->format == Format::Vtu && mesh.source->model &&
                          !mesh.source->hexes_relabeled;
  if (vtu_source) {
    const auto& m = *static_cast<const VtuModel*>(mesh.source->model.get());
    const bool src_binary = m.layout != VtuModel::Layout::Ascii;
    if (binary >= 0 && (binary != 0) != src_binary)
      throw Error(mesh.source->path + ": rewriting a " + (src_binary ? "binary" : "ascii") + " VTU as " +
                  (binary ? "binary" : "ascii") +
                  " is not supported (its other arrays would not follow); write it in its own variant");
    return patch_vtu(mesh);
  }
  if (binary < 0 && mesh.source && mesh.source->format == Format::Vtu && mesh.source->model)  // relabeled
    binary = static_cast<const VtuModel*>(mesh.source->model.get())->layout != VtuModel::Layout::Ascii;
  return write_clean(mesh, binary != 0);
}

}  // namespace hexframe
