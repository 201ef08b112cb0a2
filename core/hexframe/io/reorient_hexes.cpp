#include "hexframe/io/reorient_hexes.h"

#include <memory>

#include "hexframe/io/msh_model.h"

namespace hexframe {

namespace {

template <class T>
void mirror(T* nodes) {
  T m[8];
  for (int lv = 0; lv < 8; ++lv) m[lv] = nodes[kMirrorOrder[lv]];
  for (int lv = 0; lv < 8; ++lv) nodes[lv] = m[lv];
}

}  // namespace

void reorient_hexes(HexMesh& mesh) {
  for (auto& hex : mesh.hexes) mirror(hex.data());
  if (!mesh.source) return;
  auto src = std::make_shared<SourceFile>(*mesh.source);
  src->hexes_relabeled = true;
  if (src->format == Format::Msh && src->model) {
    auto model = std::make_shared<MshModel>(*static_cast<const MshModel*>(src->model.get()));
    if (msh_elements_in_source(*model)) msh_load_elements(*model, src->bytes);
    for (auto& sec : model->elements)
      for (auto& blk : sec)
        if (blk.type == 5)
          for (std::size_t e = 0; e + 1 <= blk.nodes.size() / 8; ++e) mirror(blk.nodes.data() + 8 * e);
    src->model = std::move(model);
  }
  mesh.source = std::move(src);
}

}  // namespace hexframe
