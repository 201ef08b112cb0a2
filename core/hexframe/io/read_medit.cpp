#include "hexframe/io/read_medit.h"

#include <climits>
#include <memory>
#include <string_view>

#include "hexframe/io/element_loss.h"
#include "hexframe/io/text_scan.h"
#include "hexframe/util/error.h"

// The file is read as a stream of whitespace-separated tokens: a keyword,
// then its values. Layout across lines does not matter, which covers
// "Dimension 3" and "Dimension\n3", CRLF and extra blanks. Sections used:
// MeshVersionFormatted, Dimension (must be 3), Vertices (x y z ref),
// Hexahedra (also "Hexaedra"), Quadrilaterals or Quads. Tetrahedra, Prisms,
// Pyramids, TetrahedraP2 and HexahedraQ2 are read only to lock their
// vertices. Any other keyword is skipped with the numbers that follow it; the
// bytes stay in `source`, so writing copies them. Parsing stops at End or at
// the end of the file.

namespace hexframe {

namespace {

struct ElementSection {
  const char* keyword;  // lower case
  int nodes;            // vertex indices per record (a reference follows)
};

// Sections whose vertices are shared with non-hex 3D elements: locked.
constexpr ElementSection kLockingSections[] = {
    {"tetrahedra", 4}, {"prisms", 6}, {"pyramids", 5}, {"tetrahedrap2", 10}, {"hexahedraq2", 27}};

class MeditReader {
 public:
  MeditReader(const std::string& bytes, const std::string& name)
      : scan_(bytes, name, /*hash_comments=*/true), name_(name) {}

  HexMesh read(const std::string& bytes) {
    auto src = std::make_shared<SourceFile>();
    src->path = name_;
    src->format = Format::Medit;
    src->bytes = bytes;
    src_ = src.get();

    for (;;) {
      const TextToken kw = scan_.next();
      if (kw.empty() || equals_lower(kw.text, "end")) break;
      if (looks_numeric(kw.text))
        throw scan_.error(kw.line, "expected a keyword, found the number \"" +
                                       std::string(kw.text.substr(0, 40)) +
                                       "\" (does the section before hold more records than "
                                       "its count says?)");
      if (equals_lower(kw.text, "meshversionformatted")) {
        const long long version = scan_.read_int("the MeshVersionFormatted number");
        if (version < 1 || version > 4)
          throw scan_.error(kw.line, "unsupported MeshVersionFormatted " + std::to_string(version));
      } else if (equals_lower(kw.text, "dimension")) {
        const TextToken t = scan_.next();
        const long long dim = scan_.parse_int(t, "the Dimension");
        if (dim != 3)
          throw scan_.error(t.line, "Dimension " + std::to_string(dim) +
                                        " is not supported (hexahedral meshes need 3)");
        dimension_ = 3;
      } else if (equals_lower(kw.text, "vertices")) {
        read_vertices(kw);
      } else if (equals_lower(kw.text, "hexahedra") || equals_lower(kw.text, "hexaedra")) {
        read_elements<8>(kw, "Hexahedra", &mesh_.hexes, &mesh_.hex_tags);
        have_hexes_ = true;
      } else if (equals_lower(kw.text, "quadrilaterals") || equals_lower(kw.text, "quads")) {
        read_elements<4>(kw, "Quadrilaterals", &mesh_.quads, &mesh_.quad_tags);
      } else if (const ElementSection* s = locking_section(kw.text)) {
        note_other_element(*src, std::string(kw.text), read_locking(kw, *s));
      } else {
        // A section hexframe does not use: skip its numbers. Its first
        // number, when it has numbers, is taken as its record count for
        // SourceFile::other_elements (what another format would drop).
        const std::string_view first = scan_.peek().text;
        if (looks_numeric(first)) {
          std::size_t count = 0;
          for (char c : first.substr(0, 12)) count = c >= '0' && c <= '9' ? count * 10 + (c - '0') : count;
          note_other_element(*src, std::string(kw.text.substr(0, 40)), count);
        }
        while (looks_numeric(scan_.peek().text)) scan_.next();
      }
    }

    if (!have_vertices_) throw scan_.error(scan_.line(), "no Vertices section before the end of the file");
    if (!have_hexes_) throw Error("no hexahedra in " + name_ + " (no Hexahedra section)");
    if (!lock_.empty()) {
      mesh_.locked.assign(mesh_.points.size(), 0);
      for (int v : lock_) mesh_.locked[v] = 1;
    }
    src->points = mesh_.points;
    mesh_.source = std::move(src);
    return std::move(mesh_);
  }

 private:
  static const ElementSection* locking_section(std::string_view kw) {
    for (const ElementSection& s : kLockingSections)
      if (equals_lower(kw, s.keyword)) return &s;
    return nullptr;
  }

  int read_count(const char* section, long long tokens_per_record) {
    const TextToken t = scan_.next();
    const long long count = scan_.parse_int(t, "a record count");
    scan_.check_count_fits(count, tokens_per_record, t.line, section);
    if (count > INT_MAX) throw scan_.error(t.line, std::string(section) + " count is too large");
    return static_cast<int>(count);
  }

  void read_vertices(const TextToken& kw) {
    if (have_vertices_) throw scan_.error(kw.line, "a second Vertices section");
    if (dimension_ == 0) throw scan_.error(kw.line, "Vertices before Dimension");
    const int n = read_count("Vertices", 4);
    mesh_.points.reserve(n);
    src_->coord_spans.reserve(n);
    for (int v = 0; v < n; ++v) {
      const TextToken x = scan_.next();
      const double px = scan_.parse_double(x, "a vertex coordinate");
      const double py = scan_.read_double("a vertex coordinate");
      const TextToken z = scan_.next();
      const double pz = scan_.parse_double(z, "a vertex coordinate");
      scan_.read_int("a vertex reference");
      mesh_.points.emplace_back(px, py, pz);
      src_->coord_spans.push_back({x.offset, z.end() - x.offset});
    }
    have_vertices_ = true;
  }

  // One vertex index, 1-based in the file, returned 0-based.
  int read_index(const char* section, int record) {
    const TextToken t = scan_.next();
    const long long i = scan_.parse_int(t, "a vertex index");
    if (i < 1 || i > static_cast<long long>(mesh_.points.size()))
      throw scan_.error(t.line, std::string(section) + " record " + std::to_string(record + 1) +
                                    " refers to vertex " + std::to_string(i) + ", but there are " +
                                    std::to_string(mesh_.points.size()) + " vertices (1-based)");
    return static_cast<int>(i - 1);
  }

  int read_reference() {
    const TextToken t = scan_.next();
    const long long ref = scan_.parse_int(t, "an element reference");
    if (ref < INT_MIN || ref > INT_MAX) throw scan_.error(t.line, "element reference out of range");
    return static_cast<int>(ref);
  }

  template <int K>
  void read_elements(const TextToken& kw, const char* section, std::vector<std::array<int, K>>* out,
                     std::vector<int>* tags) {
    if (!have_vertices_) throw scan_.error(kw.line, std::string(section) + " before Vertices");
    const int n = read_count(section, K + 1);
    out->reserve(out->size() + n);
    tags->reserve(tags->size() + n);
    for (int e = 0; e < n; ++e) {
      std::array<int, K> nodes;
      for (int k = 0; k < K; ++k) nodes[k] = read_index(section, e);
      out->push_back(nodes);
      tags->push_back(read_reference());
    }
  }

  int read_locking(const TextToken& kw, const ElementSection& s) {
    const std::string section(kw.text);
    if (!have_vertices_) throw scan_.error(kw.line, section + " before Vertices");
    const int n = read_count(section.c_str(), s.nodes + 1);
    for (int e = 0; e < n; ++e) {
      for (int k = 0; k < s.nodes; ++k) lock_.push_back(read_index(section.c_str(), e));
      read_reference();
    }
    return n;
  }

  TextScan scan_;
  std::string name_;
  SourceFile* src_ = nullptr;
  HexMesh mesh_;
  int dimension_ = 0;
  bool have_vertices_ = false;
  bool have_hexes_ = false;
  std::vector<int> lock_;
};

}  // namespace

HexMesh read_medit(const std::string& bytes, const std::string& name) {
  MeditReader reader(bytes, name);
  return reader.read(bytes);
}

}  // namespace hexframe
