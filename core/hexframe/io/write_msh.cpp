// write_msh: chooses between patching the source bytes (same version and
// mode), re-emitting the source's parsed model (another version or mode), and
// a clean 4.1 model built from the mesh (no MSH source, or a source whose node
// count no longer matches the mesh). See msh_emit.h for what each version
// change keeps and loses.
#include "hexframe/io/write_msh.h"

#include "hexframe/io/msh_emit.h"
#include "hexframe/io/msh_model.h"
#include "hexframe/io/patch_coordinates.h"
#include "hexframe/util/error.h"

namespace hexframe {

std::string write_msh(const HexMesh& mesh, int version, int binary) {
  if (version != 0 && version != 22 && version != 40 && version != 41)
    throw Error("write_msh: unsupported MSH version " + std::to_string(version) + " (22, 40 or 41)");
  const SourceFile* src = mesh.source.get();
  const bool from_source = src != nullptr && src->format == Format::Msh && src->model != nullptr &&
                           src->points.size() == mesh.points.size() &&
                           src->coord_spans.size() == mesh.points.size();
  const int src_version = from_source ? src->msh_version_major * 10 + src->msh_version_minor : 41;
  const int out_version = version == 0 ? src_version : version;
  const bool out_binary = binary < 0 ? (from_source && src->binary) : binary != 0;
  if (from_source) {
    if (out_version == src_version && out_binary == src->binary) return patch_coordinates(mesh);
    const auto& model = *static_cast<const MshModel*>(src->model.get());
    return msh_emit(model, mesh.points, out_version, out_binary);
  }
  return msh_emit(msh_model_from_mesh(mesh), mesh.points, out_version, out_binary);
}

}  // namespace hexframe
