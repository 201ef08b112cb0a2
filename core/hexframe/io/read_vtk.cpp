#include "hexframe/io/read_vtk.h"

#include <climits>
#include <map>
#include <memory>
#include <string_view>
#include <vector>

#include "hexframe/io/element_loss.h"
#include "hexframe/io/text_scan.h"
#include "hexframe/util/error.h"

// Layout read: line 1 "# vtk DataFile Version X.Y", line 2 a title, then
// whitespace-separated tokens: ASCII, DATASET UNSTRUCTURED_GRID, POINTS n type
// (3n numbers, any line breaks), CELLS (legacy "CELLS n size" with a count
// before each cell's point ids, or the 5.1 form with OFFSETS and
// CONNECTIVITY), CELL_TYPES n, and POINT_DATA / CELL_DATA blocks. Keywords are
// case-insensitive, as in VTK's own reader. Attribute blocks (SCALARS,
// VECTORS, NORMALS, TENSORS, TEXTURE_COORDINATES, COLOR_SCALARS,
// LOOKUP_TABLE, FIELD, GLOBAL_IDS, PEDIGREE_IDS, METADATA) are walked only to
// find a POINT_DATA scalar named "fixed"; at the first keyword after the cells
// that is not one of these (or a string array), parsing stops. Nothing is
// lost by stopping: all those bytes stay in `source` and are written back.
//
// Coordinate spans: VTK writers put any number of values on a line (3 or 9
// is usual). A point's span runs from its x to the end of its z, so when a
// point is split across a line break the span includes that break; a moved
// point is then written back as "x y z" on one line. That layout change
// touches only moved points and changes no value.

namespace hexframe {

namespace {

constexpr int kVariable = -1;
constexpr int kUnknown = -2;

// Number of points of VTK cell type `type` (kVariable for polygons,
// polylines, polyhedra and arbitrary-order cells; kUnknown if VTK has no such
// type).
int vtk_cell_nodes(long long type) {
  switch (type) {
    case 0: return 0;            // empty cell
    case 1: return 1;            // vertex
    case 3: return 2;            // line
    case 5: return 3;            // triangle
    case 8: case 9: return 4;    // pixel, quad
    case 10: return 4;           // tetra
    case 11: case 12: return 8;  // voxel, hexahedron
    case 13: return 6;           // wedge
    case 14: return 5;           // pyramid
    case 15: return 10;          // pentagonal prism
    case 16: return 12;          // hexagonal prism
    case 21: return 3;           // quadratic edge
    case 22: return 6;           // quadratic triangle
    case 23: return 8;           // quadratic quad
    case 24: return 10;          // quadratic tetra
    case 25: return 20;          // quadratic hexahedron
    case 26: return 15;          // quadratic wedge
    case 27: return 13;          // quadratic pyramid
    case 28: return 9;           // biquadratic quad
    case 29: return 27;          // triquadratic hexahedron
    case 30: return 6;           // quadratic-linear quad
    case 31: return 12;          // quadratic-linear wedge
    case 32: return 18;          // biquadratic-quadratic wedge
    case 33: return 24;          // biquadratic-quadratic hexahedron
    case 34: return 7;           // biquadratic triangle
    case 35: return 4;           // cubic line
    case 37: return 19;          // triquadratic pyramid
    case 2: case 4: case 6: case 7: case 36: case 42: return kVariable;
    default:
      if (type >= 68 && type <= 81) return kVariable;  // Lagrange and Bezier cells
      return kUnknown;
  }
}

// What a cell type is called in a message about cells a conversion drops.
std::string vtk_kind(long long type) {
  switch (type) {
    case 1: return "vertices";
    case 3: return "lines";
    case 5: return "triangles";
    case 10: return "tetrahedra";
    case 13: return "wedges";
    case 14: return "pyramids";
    case 42: return "polyhedra";
    default: return "cells of VTK type " + std::to_string(type);
  }
}

// 3D cells other than the 8-node hexahedron: their points are locked.
bool vtk_cell_is_other_3d(long long type) {
  switch (type) {
    case 10: case 11: case 13: case 14: case 15: case 16: case 24: case 25: case 26:
    case 27: case 29: case 31: case 32: case 33: case 37: case 42:
    case 71: case 72: case 73: case 74: case 78: case 79: case 80: case 81:
      return true;
    default:
      return false;
  }
}

bool starts_with_lower(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && equals_lower(s.substr(0, prefix.size()), prefix);
}

class VtkReader {
 public:
  VtkReader(const std::string& bytes, const std::string& name)
      : scan_(bytes, name, /*hash_comments=*/false), name_(name) {}

  HexMesh read(const std::string& bytes) {
    auto src = std::make_shared<SourceFile>();
    src->path = name_;
    src->format = Format::Vtk;
    src->bytes = bytes;
    src_ = src.get();

    read_header();
    bool stop = false;
    while (!stop) {
      const TextToken kw = scan_.next();
      if (kw.empty()) break;
      stop = !read_section(kw);
    }
    if (!have_points_) throw scan_.error(scan_.line(), "no POINTS section before the end of the file");
    if (!have_cells_) throw scan_.error(scan_.line(), "no CELLS section before the end of the file");
    if (!have_types_) throw scan_.error(scan_.line(), "no CELL_TYPES section before the end of the file");

    if (!lock_.empty() || have_fixed_) {
      if (mesh_.locked.empty()) mesh_.locked.assign(mesh_.points.size(), 0);
      for (int v : lock_) mesh_.locked[v] = 1;
    }
    bool any_locked = false;
    for (auto l : mesh_.locked) any_locked = any_locked || l;
    if (!any_locked) mesh_.locked.clear();
    src->points = mesh_.points;
    mesh_.source = std::move(src);
    return std::move(mesh_);
  }

 private:
  void read_header() {
    const std::string_view first = scan_.read_line();
    std::size_t i = 0;
    while (i < first.size() && (first[i] == ' ' || first[i] == '\t')) ++i;
    if (!starts_with_lower(first.substr(i), "# vtk datafile version"))
      throw scan_.error(1, "not a legacy VTK file (line 1 must be \"# vtk DataFile Version X.Y\")");
    if (scan_.remaining() == 0) throw scan_.error(1, "file ends after the VTK header line");
    scan_.read_line();  // the title, free text
    const TextToken mode = scan_.expect_token("ASCII or BINARY");
    if (equals_lower(mode.text, "binary"))
      throw scan_.error(mode.line, "binary VTK not supported (only ASCII legacy files are read)");
    if (!equals_lower(mode.text, "ascii"))
      throw scan_.error(mode.line, "expected ASCII or BINARY, found \"" +
                                       std::string(mode.text.substr(0, 40)) + "\"");
    const TextToken dataset = scan_.expect_token("DATASET");
    if (!equals_lower(dataset.text, "dataset"))
      throw scan_.error(dataset.line, "expected DATASET, found \"" +
                                          std::string(dataset.text.substr(0, 40)) + "\"");
    const TextToken kind = scan_.expect_token("the dataset type");
    if (!equals_lower(kind.text, "unstructured_grid"))
      throw scan_.error(kind.line, "dataset " + std::string(kind.text.substr(0, 40)) +
                                       " is not supported (only UNSTRUCTURED_GRID)");
  }

  // Reads one keyword's block. Returns false to stop parsing (a keyword
  // after the cells that is not understood).
  bool read_section(const TextToken& kw) {
    const std::string_view k = kw.text;
    if (equals_lower(k, "points")) {
      read_points(kw);
    } else if (equals_lower(k, "cells")) {
      read_cells(kw);
    } else if (equals_lower(k, "cell_types")) {
      read_cell_types(kw);
    } else if (equals_lower(k, "point_data") || equals_lower(k, "cell_data")) {
      const bool points = equals_lower(k, "point_data");
      const TextToken t = scan_.next();
      const long long n = scan_.parse_int(t, "a data count");
      const long long expected = points ? static_cast<long long>(mesh_.points.size()) : ncells_;
      if ((points && !have_points_) || (!points && !have_types_))
        throw scan_.error(kw.line, std::string(k) + " before " + (points ? "POINTS" : "CELL_TYPES"));
      if (n != expected)
        throw scan_.error(t.line, std::string(k) + " " + std::to_string(n) + " does not match the " +
                                      std::to_string(expected) + (points ? " points" : " cells"));
      data_ = points ? Data::Point : Data::Cell;
      data_count_ = n;
    } else if (equals_lower(k, "field")) {
      // Dataset-level field data (before POINTS) or a FIELD attribute.
      return skip_field();
    } else if (equals_lower(k, "metadata")) {
      skip_metadata();
    } else if (data_ != Data::None) {
      return read_attribute(kw);
    } else if (!have_types_) {
      throw scan_.error(kw.line, "unexpected \"" + std::string(k.substr(0, 40)) + "\" in an UNSTRUCTURED_GRID");
    } else {
      return false;
    }
    return true;
  }

  void read_points(const TextToken& kw) {
    if (have_points_) throw scan_.error(kw.line, "a second POINTS section");
    const TextToken t = scan_.next();
    const long long n = scan_.parse_int(t, "the POINTS count");
    scan_.expect_token("the POINTS data type");
    scan_.check_count_fits(n, 3, t.line, "POINTS");
    if (n > INT_MAX) throw scan_.error(t.line, "POINTS count is too large");
    mesh_.points.reserve(n);
    src_->coord_spans.reserve(n);
    for (long long v = 0; v < n; ++v) {
      const TextToken x = scan_.next();
      const double px = scan_.parse_double(x, "a point coordinate");
      const double py = scan_.read_double("a point coordinate");
      const TextToken z = scan_.next();
      const double pz = scan_.parse_double(z, "a point coordinate");
      mesh_.points.emplace_back(px, py, pz);
      src_->coord_spans.push_back({x.offset, z.end() - x.offset});
    }
    have_points_ = true;
  }

  int read_small_int(const char* what, long* line = nullptr) {
    const TextToken t = scan_.next();
    const long long i = scan_.parse_int(t, what);
    if (i < INT_MIN || i > INT_MAX) throw scan_.error(t.line, std::string(what) + " out of range");
    if (line) *line = t.line;
    return static_cast<int>(i);
  }

  void read_cells(const TextToken& kw) {
    if (have_cells_) throw scan_.error(kw.line, "a second CELLS section");
    if (!have_points_) throw scan_.error(kw.line, "CELLS before POINTS");
    const TextToken t1 = scan_.next();
    const long long a = scan_.parse_int(t1, "the CELLS count");
    const TextToken t2 = scan_.next();
    const long long b = scan_.parse_int(t2, "the CELLS size");
    if (a < 0 || b < 0) throw scan_.error(t1.line, "negative CELLS count or size");
    if (equals_lower(scan_.peek().text, "offsets")) {
      read_cells_51(a, b, t1.line);
    } else {
      scan_.check_count_fits(b, 1, t2.line, "CELLS");
      if (a > b) throw scan_.error(t1.line, "CELLS count " + std::to_string(a) +
                                                " is larger than its size " + std::to_string(b));
      ncells_ = a;
      cell_start_.reserve(a + 1);
      cell_line_.reserve(a);
      conn_.reserve(b - a);
      long long used = 0;
      cell_start_.push_back(0);
      for (long long c = 0; c < a; ++c) {
        long line = 0;
        const int k = read_small_int("a cell's point count", &line);
        if (k < 0 || used + 1 + k > b)
          throw scan_.error(line, "cell " + std::to_string(c) + " has " + std::to_string(k) +
                                      " points, more than the CELLS size " + std::to_string(b) +
                                      " leaves room for");
        used += 1 + k;
        for (int i = 0; i < k; ++i) conn_.push_back(read_small_int("a point index"));
        cell_start_.push_back(conn_.size());
        cell_line_.push_back(line);
      }
      if (used != b)
        throw scan_.error(t2.line, "CELLS size " + std::to_string(b) + " does not match the " +
                                       std::to_string(used) + " numbers its " + std::to_string(a) +
                                       " cells hold");
    }
    have_cells_ = true;
  }

  // VTK 5.1: "CELLS noffsets nconn", "OFFSETS type" + noffsets numbers,
  // "CONNECTIVITY type" + nconn numbers.
  void read_cells_51(long long noffsets, long long nconn, long line) {
    scan_.next();  // OFFSETS
    scan_.expect_token("the OFFSETS data type");
    scan_.check_count_fits(noffsets, 1, line, "CELLS OFFSETS");
    scan_.check_count_fits(nconn, 1, line, "CELLS CONNECTIVITY");
    ncells_ = noffsets > 0 ? noffsets - 1 : 0;
    cell_start_.reserve(noffsets);
    cell_line_.reserve(ncells_);
    for (long long i = 0; i < noffsets; ++i) {
      long oline = 0;
      const int off = read_small_int("a cell offset", &oline);
      if ((i == 0 && off != 0) || (i > 0 && off < static_cast<long long>(cell_start_.back())) ||
          off > nconn)
        throw scan_.error(oline, "cell offset " + std::to_string(off) +
                                     " is out of order or beyond the connectivity size " +
                                     std::to_string(nconn));
      cell_start_.push_back(static_cast<std::size_t>(off));
      if (i > 0) cell_line_.push_back(oline);
    }
    if (noffsets == 0) cell_start_.push_back(0);
    if (static_cast<long long>(cell_start_.back()) != nconn)
      throw scan_.error(line, "the last cell offset does not equal the connectivity size " +
                                  std::to_string(nconn));
    const TextToken c = scan_.expect_token("CONNECTIVITY");
    if (!equals_lower(c.text, "connectivity"))
      throw scan_.error(c.line, "expected CONNECTIVITY, found \"" +
                                    std::string(c.text.substr(0, 40)) + "\"");
    scan_.expect_token("the CONNECTIVITY data type");
    conn_.reserve(nconn);
    // The line of a cell is the line of its first point id.
    std::size_t cell = 0;
    for (long long i = 0; i < nconn; ++i) {
      long pline = 0;
      conn_.push_back(read_small_int("a point index", &pline));
      while (cell < static_cast<std::size_t>(ncells_) && cell_start_[cell] == static_cast<std::size_t>(i)) {
        cell_line_[cell] = pline;
        ++cell;
      }
    }
  }

  int check_point(int p, long long c) const {
    if (p < 0 || p >= static_cast<int>(mesh_.points.size()))
      throw scan_.error(cell_line_[c], "cell " + std::to_string(c) + " refers to point " +
                                           std::to_string(p) + ", but there are " +
                                           std::to_string(mesh_.points.size()) + " points (0-based)");
    return p;
  }

  void read_cell_types(const TextToken& kw) {
    if (have_types_) throw scan_.error(kw.line, "a second CELL_TYPES section");
    if (!have_cells_) throw scan_.error(kw.line, "CELL_TYPES before CELLS");
    const TextToken t = scan_.next();
    const long long n = scan_.parse_int(t, "the CELL_TYPES count");
    if (n != ncells_)
      throw scan_.error(t.line, "CELL_TYPES count " + std::to_string(n) + " does not match the " +
                                    std::to_string(ncells_) + " cells");
    scan_.check_count_fits(n, 1, t.line, "CELL_TYPES");
    std::map<long long, std::size_t> others;  // cells of other types, for SourceFile::other_elements
    for (long long c = 0; c < n; ++c) {
      const TextToken tt = scan_.next();
      const long long type = scan_.parse_int(tt, "a cell type");
      const std::size_t begin = cell_start_[c], end = cell_start_[c + 1];
      const long long npts = static_cast<long long>(end - begin);
      const int expected = vtk_cell_nodes(type);
      if (expected == kUnknown)
        throw scan_.error(tt.line, "unknown VTK cell type " + std::to_string(type) + " (cell " +
                                       std::to_string(c) + ")");
      if (expected != kVariable && npts != expected)
        throw scan_.error(tt.line, "cell " + std::to_string(c) + " has type " + std::to_string(type) +
                                       ", which needs " + std::to_string(expected) + " points, but it has " +
                                       std::to_string(npts) + " (line " +
                                       std::to_string(cell_line_[c]) + ")");
      if (type == 12) {
        std::array<int, 8> hex;
        for (int lv = 0; lv < 8; ++lv) hex[lv] = check_point(conn_[begin + lv], c);
        mesh_.hexes.push_back(hex);
        mesh_.hex_tags.push_back(0);
      } else if (type == 9) {
        std::array<int, 4> quad;
        for (int k = 0; k < 4; ++k) quad[k] = check_point(conn_[begin + k], c);
        mesh_.quads.push_back(quad);
        mesh_.quad_tags.push_back(0);
      } else if (type == 42) {
        ++others[type];
        lock_polyhedron(c, begin, end);
      } else {
        ++others[type];
        const bool lock = vtk_cell_is_other_3d(type);
        for (std::size_t i = begin; i < end; ++i) {
          check_point(conn_[i], c);
          if (lock) lock_.push_back(conn_[i]);
        }
      }
    }
    for (const auto& [type, count] : others) note_other_element(*src_, vtk_kind(type), count);
    have_types_ = true;
    conn_.clear();
    conn_.shrink_to_fit();
  }

  // A legacy polyhedron's list is a face stream: nfaces, then per face its
  // point count and ids. If it does not parse as one, every entry is taken
  // as a point id (the 5.1 layout keeps faces elsewhere).
  void lock_polyhedron(long long c, std::size_t begin, std::size_t end) {
    std::vector<int> ids;
    bool stream = end > begin;
    if (stream) {
      std::size_t i = begin + 1;
      for (int f = 0; f < conn_[begin] && stream; ++f) {
        if (i >= end || conn_[i] < 0 || i + 1 + conn_[i] > end) {
          stream = false;
          break;
        }
        const int k = conn_[i++];
        for (int j = 0; j < k; ++j) ids.push_back(conn_[i++]);
      }
      stream = stream && i == end;
    }
    if (!stream) ids.assign(conn_.begin() + begin, conn_.begin() + end);
    for (int p : ids) lock_.push_back(check_point(p, c));
  }

  // One attribute block of POINT_DATA / CELL_DATA. Returns false to stop.
  bool read_attribute(const TextToken& kw) {
    const std::string_view k = kw.text;
    const long long n = data_count_;
    if (equals_lower(k, "scalars")) {
      const TextToken name = scan_.expect_token("the SCALARS name");
      scan_.expect_token("the SCALARS data type");
      // The optional component count sits on the SCALARS line.
      long long ncomp = 1;
      const TextToken next = scan_.peek();
      if (next.line == name.line && looks_numeric(next.text))
        ncomp = scan_.read_int("the SCALARS component count");
      if (ncomp < 1 || ncomp > 4)
        throw scan_.error(name.line, "SCALARS component count " + std::to_string(ncomp) +
                                         " is not in 1..4");
      if (equals_lower(scan_.peek().text, "lookup_table")) {
        scan_.next();
        scan_.expect_token("the lookup table name");
      }
      scan_.check_count_fits(n * ncomp, 1, name.line, "SCALARS");
      if (data_ == Data::Point && equals_lower(name.text, "fixed")) {
        read_fixed(ncomp);
      } else {
        scan_.skip_tokens(static_cast<std::size_t>(n * ncomp), "a SCALARS block");
      }
    } else if (equals_lower(k, "vectors") || equals_lower(k, "normals")) {
      skip_values(2, 3 * n, kw);
    } else if (equals_lower(k, "tensors")) {
      skip_values(2, 9 * n, kw);
    } else if (equals_lower(k, "tensors6")) {
      skip_values(2, 6 * n, kw);
    } else if (equals_lower(k, "texture_coordinates")) {
      scan_.expect_token("the array name");
      const long long dim = scan_.read_int("the texture dimension");
      scan_.expect_token("the data type");
      if (dim < 1 || dim > 3) throw scan_.error(kw.line, "texture dimension not in 1..3");
      skip_values(0, dim * n, kw);
    } else if (equals_lower(k, "color_scalars")) {
      scan_.expect_token("the array name");
      const long long nvalues = scan_.read_int("the COLOR_SCALARS value count");
      if (nvalues < 1 || nvalues > 4) throw scan_.error(kw.line, "COLOR_SCALARS count not in 1..4");
      skip_values(0, nvalues * n, kw);
    } else if (equals_lower(k, "lookup_table")) {
      scan_.expect_token("the table name");
      const long long size = scan_.read_int("the LOOKUP_TABLE size");
      if (size < 0) throw scan_.error(kw.line, "negative LOOKUP_TABLE size");
      skip_values(0, 4 * size, kw);
    } else if (equals_lower(k, "global_ids") || equals_lower(k, "pedigree_ids")) {
      scan_.expect_token("the array name");
      const TextToken type = scan_.expect_token("the data type");
      if (is_string_type(type.text)) return false;
      skip_values(0, n, kw);
    } else {
      return false;
    }
    return true;
  }

  static bool is_string_type(std::string_view type) {
    return equals_lower(type, "string") || equals_lower(type, "utf8_string") ||
           equals_lower(type, "variant");
  }

  // Skips `names` header tokens, then `count` values.
  void skip_values(int names, long long count, const TextToken& kw) {
    for (int i = 0; i < names; ++i) scan_.expect_token("the attribute header");
    scan_.check_count_fits(count, 1, kw.line, std::string(kw.text).c_str());
    scan_.skip_tokens(static_cast<std::size_t>(count), "an attribute block");
  }

  void read_fixed(long long ncomp) {
    have_fixed_ = true;
    if (mesh_.locked.empty()) mesh_.locked.assign(mesh_.points.size(), 0);
    for (long long v = 0; v < data_count_; ++v)
      for (long long j = 0; j < ncomp; ++j)
        if (scan_.read_double("a \"fixed\" flag") != 0) mesh_.locked[v] = 1;
  }

  // FIELD name narrays; per array: name ncomp ntuples type, then values.
  bool skip_field() {
    scan_.expect_token("the FIELD name");
    const TextToken t = scan_.next();
    const long long narrays = scan_.parse_int(t, "the FIELD array count");
    if (narrays < 0) throw scan_.error(t.line, "negative FIELD array count");
    for (long long a = 0; a < narrays; ++a) {
      const TextToken name = scan_.expect_token("a FIELD array name");
      if (equals_lower(name.text, "null_array")) continue;
      const long long ncomp = scan_.read_int("the array's component count");
      const long long ntuples = scan_.read_int("the array's tuple count");
      const TextToken type = scan_.expect_token("the array's data type");
      if (ncomp < 0 || ntuples < 0) throw scan_.error(name.line, "negative FIELD array size");
      if (is_string_type(type.text)) return false;
      if (ncomp > 0 && ntuples > LLONG_MAX / ncomp)
        throw scan_.error(name.line, "FIELD array size is too large");
      scan_.check_count_fits(ncomp * ntuples, 1, name.line, "a FIELD array");
      scan_.skip_tokens(static_cast<std::size_t>(ncomp * ntuples), "a FIELD array");
      if (equals_lower(scan_.peek().text, "metadata")) {
        scan_.next();
        skip_metadata();
      }
    }
    return true;
  }

  // METADATA runs to the next empty line (VTK's own rule).
  void skip_metadata() {
    scan_.read_line();  // rest of the METADATA line
    while (scan_.remaining() > 0) {
      const std::string_view line = scan_.read_line();
      if (line.find_first_not_of(" \t\r") == std::string_view::npos) break;
    }
  }

  enum class Data { None, Point, Cell };

  TextScan scan_;
  std::string name_;
  SourceFile* src_ = nullptr;
  HexMesh mesh_;
  bool have_points_ = false, have_cells_ = false, have_types_ = false, have_fixed_ = false;
  long long ncells_ = 0;
  std::vector<std::size_t> cell_start_;  // ncells + 1 offsets into conn_
  std::vector<long> cell_line_;          // line where each cell starts
  std::vector<int> conn_;
  std::vector<int> lock_;
  Data data_ = Data::None;
  long long data_count_ = 0;
};

}  // namespace

HexMesh read_vtk(const std::string& bytes, const std::string& name) {
  VtkReader reader(bytes, name);
  return reader.read(bytes);
}

}  // namespace hexframe
