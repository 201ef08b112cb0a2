// write_msh: chooses between patching the source bytes (same version and
// mode), re-emitting the source's parsed model (another version or mode), and
// a clean 4.1 model built from the mesh (no MSH source, or a source whose node
// count no longer matches the mesh). See msh_emit.h for what each version
// change keeps and loses; element blocks a binary source left in its bytes
// are decoded first (msh_load_elements). A binary source is patched here: one copy of its
// bytes into memory advised to use huge pages (file_io.h), then 24 bytes per
// moved node, so the write costs about a memcpy of the file; text sources go
// through patch_coordinates.
#include "hexframe/io/write_msh.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "hexframe/io/msh_emit.h"
#include "hexframe/io/msh_model.h"
#include "hexframe/io/msh_model_from_mesh.h"
#include "hexframe/io/patch_coordinates.h"
#include "hexframe/util/assert.h"
#include "hexframe/util/error.h"
#include "hexframe/util/huge_pages.h"

namespace hexframe {

namespace {

// The binary source's bytes with each moved vertex's three doubles rewritten
// in the source's byte order (the bytes patch_coordinates gives), handed to
// sink in pieces of about 1 MB from one reused buffer: no copy of the file.
void patch_binary(const HexMesh& mesh, const SourceFile& src, const ByteSink& sink) {
  HF_ASSERT(src.coord_spans.size() == mesh.points.size() && src.points.size() == mesh.points.size());
  std::vector<int> moved;
  for (int v = 0; v < mesh.nverts(); ++v)
    if (mesh.points[v] != src.points[v]) moved.push_back(v);
  auto at = [&](int v) { return src.coord_spans[v].offset; };
  if (!std::is_sorted(moved.begin(), moved.end(), [&](int a, int b) { return at(a) < at(b); }))
    std::sort(moved.begin(), moved.end(), [&](int a, int b) { return at(a) < at(b); });
  const std::size_t size = src.bytes.size(), chunk = std::size_t{1} << 20;
  std::vector<char> buf;
  std::size_t pos = 0, next = 0;
  while (pos < size) {
    std::size_t end = std::min(size, pos + chunk);
    // a moved node's 24 bytes are never split between two pieces
    if (next < moved.size() && at(moved[next]) < end) {
      std::size_t k = next;
      while (k < moved.size() && at(moved[k]) < end) ++k;
      end = std::max(end, std::min(size, at(moved[k - 1]) + 24));
    }
    buf.assign(src.bytes.data() + pos, src.bytes.data() + end);
    for (; next < moved.size() && at(moved[next]) < end; ++next) {
      const int v = moved[next];
      HF_ASSERT(at(v) >= pos && at(v) + 24 <= end);
      point_bytes(mesh.points[v], src.big_endian, buf.data() + (at(v) - pos));
    }
    sink(buf.data(), end - pos);
    pos = end;
  }
}

// The mesh's MSH source when the output can be made from it (an MSH file
// read with its model and one coordinate span per vertex), else null.
const SourceFile* msh_source(const HexMesh& mesh) {
  const SourceFile* src = mesh.source.get();
  const bool usable = src != nullptr && src->format == Format::Msh && src->model != nullptr &&
                      src->points.size() == mesh.points.size() &&
                      src->coord_spans.size() == mesh.points.size();
  return usable ? src : nullptr;
}

// What write_msh does, decided once: patch a binary source, or build bytes.
bool patches_binary_source(const HexMesh& mesh, int version, int binary, const SourceFile** out) {
  if (version != 0 && version != 22 && version != 40 && version != 41)
    throw Error("write_msh: unsupported MSH version " + std::to_string(version) + " (22, 40 or 41)");
  const SourceFile* src = msh_source(mesh);
  if (src == nullptr || !src->binary || src->hexes_relabeled) return false;
  const int src_version = src->msh_version_major * 10 + src->msh_version_minor;
  if ((version == 0 ? src_version : version) != src_version || binary == 0) return false;
  *out = src;
  return true;
}

}  // namespace

void write_msh_to(const HexMesh& mesh, int version, int binary, const ByteSink& sink) {
  const SourceFile* src = nullptr;
  if (patches_binary_source(mesh, version, binary, &src)) return patch_binary(mesh, *src, sink);
  const std::string bytes = write_msh(mesh, version, binary);
  sink(bytes.data(), bytes.size());
}

std::string write_msh(const HexMesh& mesh, int version, int binary) {
  const SourceFile* psrc = nullptr;
  if (patches_binary_source(mesh, version, binary, &psrc)) {
    std::string out;
    reserve_huge(out, psrc->bytes.size());
    patch_binary(mesh, *psrc, [&](const char* data, std::size_t n) { out.append(data, n); });
    return out;
  }
  const SourceFile* src = msh_source(mesh);
  const bool from_source = src != nullptr;
  const int src_version = from_source ? src->msh_version_major * 10 + src->msh_version_minor : 41;
  const int out_version = version == 0 ? src_version : version;
  const bool out_binary = binary < 0 ? (from_source && src->binary) : binary != 0;
  if (from_source) {
    if (out_version == src_version && out_binary == src->binary && !src->hexes_relabeled)
      return patch_coordinates(mesh);  // text (binary sources are patched above)
    const auto& model = *static_cast<const MshModel*>(src->model.get());
    if (msh_elements_in_source(model)) {
      // a binary source's element records are decoded only now (msh_model.h)
      MshModel full = model;
      msh_load_elements(full, src->bytes);
      return msh_emit(full, mesh.points, out_version, out_binary);
    }
    return msh_emit(model, mesh.points, out_version, out_binary);
  }
  return msh_emit(msh_model_from_mesh(mesh), mesh.points, out_version, out_binary);
}

}  // namespace hexframe
