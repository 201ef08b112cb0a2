// Elements a conversion would lose: the counting readers use, and the check
// writers of another format make before writing anything.
//
// OtherElements::add counts one element of a kind ("VTK type 10", "C3D4");
// store() writes the total and "N of KIND, ..." (kinds in first-seen order)
// into a SourceFile. refuse_dropping_elements throws hexframe::Error
// "PATH: holds N elements other than hexahedra (KINDS); writing it as TARGET
// would lose them" when `mesh` comes from a file of another format
// that holds any. Cost O(number of kinds).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/util/error.h"

namespace hexframe {

class OtherElements {
 public:
  void add(const std::string& kind) {
    ++total_;
    for (auto& k : kinds_)
      if (k.first == kind) {
        ++k.second;
        return;
      }
    kinds_.push_back({kind, 1});
  }
  void store(SourceFile& src) const {
    src.other_elements = total_;
    src.other_element_kinds.clear();
    for (const auto& k : kinds_) {
      if (!src.other_element_kinds.empty()) src.other_element_kinds += ", ";
      src.other_element_kinds += std::to_string(k.second) + " " + k.first;
    }
  }

 private:
  std::size_t total_ = 0;
  std::vector<std::pair<std::string, std::size_t>> kinds_;
};

inline void refuse_dropping_elements(const HexMesh& mesh, Format target, const char* target_name) {
  if (!mesh.source || mesh.source->format == target || mesh.source->other_elements == 0) return;
  const SourceFile& s = *mesh.source;
  throw Error(s.path + ": holds " + std::to_string(s.other_elements) + " element" +
              (s.other_elements == 1 ? "" : "s") + " other than hexahedra (" + s.other_element_kinds.substr(0, 200) +
              "); writing it as " + target_name + " would lose them");
}

}  // namespace hexframe
