#include "hexframe/io/element_loss.h"

namespace hexframe {

std::string elements_lost(const HexMesh& mesh, Format target) {
  const SourceFile* src = mesh.source.get();
  if (src == nullptr) return "";  // built in memory: hexes and quads only, which every writer carries
  // Same format: the MSH writer re-emits its model (with the relabeled
  // hexes); MEDIT and VTK copy their source's bytes unless hexes were relabeled.
  if (src->format == target && (target == Format::Msh || !src->hexes_relabeled)) return "";
  std::string out;
  for (const auto& [kind, n] : src->other_elements) {
    if (n == 0) continue;
    if (!out.empty()) out += ", ";
    out += kind + " (" + std::to_string(n) + ")";
  }
  return out;
}

void note_other_element(SourceFile& src, const std::string& kind, std::size_t n) {
  for (auto& entry : src.other_elements)
    if (entry.first == kind) {
      entry.second += n;
      return;
    }
  src.other_elements.emplace_back(kind, n);
}

}  // namespace hexframe
