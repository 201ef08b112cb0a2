#include "hexframe/io/element_loss.h"

#include "hexframe/io/by_extension.h"
#include "hexframe/util/error.h"

namespace hexframe {

namespace {

// Formats whose writers carry boundary quads besides the hexes.
bool carries_quads(Format target) { return target != Format::Exodus; }

}  // namespace

std::string elements_lost(const HexMesh& mesh, Format target) {
  const SourceFile* src = mesh.source.get();
  // Same format: the MSH writer re-emits its model (with the relabeled
  // hexes); the others copy their source's bytes unless hexes were relabeled.
  if (src != nullptr && src->format == target && (target == Format::Msh || !src->hexes_relabeled)) return "";
  std::string out;
  if (!carries_quads(target) && !mesh.quads.empty())
    out = "boundary quadrangles (" + std::to_string(mesh.quads.size()) + ")";
  if (src == nullptr) return out;  // built in memory: hexes and quads only
  for (const auto& [kind, n] : src->other_elements) {
    if (n == 0) continue;
    if (!out.empty()) out += ", ";
    out += kind + " (" + std::to_string(n) + ")";
  }
  return out;
}

void refuse_element_loss(const HexMesh& mesh, Format target, const std::string& out) {
  const std::string lost = elements_lost(mesh, target);
  if (lost.empty()) return;
  const std::string in = mesh.source ? mesh.source->path : std::string("the input");
  const std::string format = format_name(target);
  const char* article = format[0] == 'A' || format[0] == 'E' ? "an " : "a ";  // an Abaqus, an Exodus II
  throw Error(out + ": " + article + format + " file written by hexframe cannot hold " + in + "'s " +
              lost.substr(0, 300) + (lost.size() > 300 ? "..." : "") +
              " (only hexahedra" + (carries_quads(target) ? " and quadrangles" : "") +
              "); keep the input's format, or convert with --drop-unsupported to drop them");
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
