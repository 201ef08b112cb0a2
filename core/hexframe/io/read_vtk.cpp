#include "hexframe/io/read_vtk.h"

#include <climits>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string_view>
#include <vector>

#include "hexframe/io/element_loss.h"
#include "hexframe/io/text_scan.h"
#include "hexframe/io/vtk_cell_types.h"
#include "hexframe/util/error.h"

// Layout read: line 1 "# vtk DataFile Version X.Y", line 2 a title, then
// whitespace-separated tokens: ASCII or BINARY, DATASET UNSTRUCTURED_GRID, POINTS n type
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
//
// BINARY: the keyword lines are the same text; each array's values follow the
// line that declares them (after its '\n') as raw big-endian numbers of the
// declared type, and a '\n' usually follows them. A coordinate span is then
// the byte offset of a point's x and 3 * sizeof(type). Errors in binary
// values name their byte offset; keyword errors keep naming the line (the
// '\n' bytes inside binary data counted, as an editor shows them).

namespace hexframe {

namespace {

bool starts_with_lower(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && equals_lower(s.substr(0, prefix.size()), prefix);
}

// A legacy VTK data type name as stored in BINARY files.
struct BinType {
  int size = 0;         // bytes per value; 0 for "bit" (packed, 8 per byte)
  bool is_float = false;
  bool is_signed = true;
};

bool binary_type(std::string_view name, BinType* t) {
  struct Entry {
    const char* name;
    BinType type;
  };
  static const Entry kTypes[] = {
      {"bit", {0, false, false}},           {"unsigned_char", {1, false, false}},
      {"char", {1, false, true}},           {"signed_char", {1, false, true}},
      {"short", {2, false, true}},          {"unsigned_short", {2, false, false}},
      {"int", {4, false, true}},            {"unsigned_int", {4, false, false}},
      {"long", {8, false, true}},           {"unsigned_long", {8, false, false}},
      {"float", {4, true, true}},           {"double", {8, true, true}},
      {"vtkidtype", {8, false, true}},      {"vtktypeint8", {1, false, true}},
      {"vtktypeuint8", {1, false, false}},  {"vtktypeint16", {2, false, true}},
      {"vtktypeuint16", {2, false, false}}, {"vtktypeint32", {4, false, true}},
      {"vtktypeuint32", {4, false, false}}, {"vtktypeint64", {8, false, true}},
      {"vtktypeuint64", {8, false, false}}, {"vtktypefloat32", {4, true, true}},
      {"vtktypefloat64", {8, true, true}},
  };
  for (const Entry& e : kTypes)
    if (equals_lower(name, e.name)) {
      *t = e.type;
      return true;
    }
  return false;
}

std::uint64_t big_endian_bits(const char* p, int size) {
  std::uint64_t u = 0;
  for (int i = 0; i < size; ++i) u = (u << 8) | static_cast<unsigned char>(p[i]);
  return u;
}

const TextToken kUnsignedChar{"unsigned_char", 0, 0};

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
    src->binary = binary_;
    src->big_endian = true;
    bool stop = false;
    while (!stop) {
      const TextToken kw = scan_.next();
      if (kw.empty()) break;
      stop = !read_section(kw);
      // Parsing stops at a keyword it does not know; the bytes from there on
      // are kept. A file that ends right there was cut (often mid-keyword,
      // "POINT_DA"), and what it lost (a "fixed" array) cannot be told.
      if (stop && scan_.at_end())
        throw scan_.error(kw.line, "the file ends at \"" + std::string(kw.text.substr(0, 40)) +
                                       "\", which is not a VTK keyword (is the file truncated?)");
    }
    if (data_ != Data::None && data_empty_)
      throw scan_.error(data_line_, std::string(data_ == Data::Point ? "POINT_DATA" : "CELL_DATA") +
                                        " holds no array before the end of the file (is the file truncated?)");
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
    if (binary_) {
      auto layout = std::make_shared<VtkLayout>();
      layout->coord_bytes = coord_bytes_;
      src->model = layout;
    }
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
    binary_ = equals_lower(mode.text, "binary");
    if (!binary_ && !equals_lower(mode.text, "ascii"))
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
      data_line_ = kw.line;
      data_empty_ = true;
    } else if (equals_lower(k, "field")) {
      // Dataset-level field data (before POINTS) or a FIELD attribute.
      data_empty_ = false;
      return skip_field();
    } else if (equals_lower(k, "metadata")) {
      skip_metadata();
    } else if (data_ != Data::None) {
      data_empty_ = false;
      return read_attribute(kw);
    } else if (!have_types_) {
      throw scan_.error(kw.line, "unexpected \"" + std::string(k.substr(0, 40)) + "\" in an UNSTRUCTURED_GRID");
    } else {
      return false;
    }
    return true;
  }

  // --- binary values ---------------------------------------------------------

  BinType type_of(const TextToken& type, const char* what) const {
    BinType bt;
    if (!binary_type(type.text, &bt))
      throw scan_.error(type.line, "data type \"" + std::string(type.text.substr(0, 40)) +
                                       "\" of the " + what + " cannot be read from a BINARY file");
    return bt;
  }

  // The binary block of `count` values of `bt` that follows the current
  // line: checks it is inside the file, moves past it and returns its offset.
  std::size_t skip_binary(long long count, const BinType& bt, long line, const std::string& what) {
    const std::string_view rest = scan_.read_line();
    if (rest.find_first_not_of(" \t\r") != std::string_view::npos)
      throw scan_.error(line, "unexpected \"" + std::string(rest.substr(0, 40)) +
                                  "\" before the binary " + what + " data");
    const std::size_t at = scan_.offset();
    const std::size_t left = scan_.remaining();
    if (count < 0) throw scan_.error(line, what + " count " + std::to_string(count) + " is negative");
    const unsigned long long ucount = static_cast<unsigned long long>(count);
    const unsigned long long nbytes =
        bt.size == 0 ? (ucount + 7) / 8
                     : (ucount > left / bt.size ? left + 1ULL : ucount * static_cast<unsigned>(bt.size));
    if (nbytes > left)
      throw error_at_byte(name_, at, "file ends inside the binary " + what + " data (" +
                                         std::to_string(count) + " values declared, " +
                                         std::to_string(left) + " bytes left)");
    scan_.seek(at + static_cast<std::size_t>(nbytes));
    return at;
  }

  const char* data_at(std::size_t at) const { return scan_.bytes().data() + at; }

  double double_at(std::size_t at, const BinType& bt) const {
    const std::uint64_t u = big_endian_bits(data_at(at), bt.size);
    if (bt.is_float && bt.size == 4) {
      const std::uint32_t u32 = static_cast<std::uint32_t>(u);
      float f;
      std::memcpy(&f, &u32, 4);
      return f;
    }
    if (bt.is_float) {
      double d;
      std::memcpy(&d, &u, 8);
      return d;
    }
    if (!bt.is_signed) return static_cast<double>(u);
    return static_cast<double>(sign_extend(u, bt.size));
  }

  static long long sign_extend(std::uint64_t u, int size) {
    if (size < 8 && (u >> (8 * size - 1)) & 1) u |= ~std::uint64_t{0} << (8 * size);
    return static_cast<long long>(u);
  }

  // The integer at `at`; beyond int range (or from a float array) refused.
  int int_at(std::size_t at, const BinType& bt, const char* what) const {
    const std::uint64_t u = big_endian_bits(data_at(at), bt.size);
    long long v = 0;
    if (bt.is_float) {
      const double d = double_at(at, bt);
      if (!(d >= INT_MIN && d <= INT_MAX) || d != static_cast<double>(static_cast<long long>(d)))
        throw error_at_byte(name_, at, std::string(what) + " is not an integer");
      v = static_cast<long long>(d);
    } else if (bt.is_signed) {
      v = sign_extend(u, bt.size);
    } else {
      v = u > static_cast<std::uint64_t>(INT_MAX) ? LLONG_MAX : static_cast<long long>(u);
    }
    if (v < INT_MIN || v > INT_MAX)
      throw error_at_byte(name_, at, std::string(what) + " " + std::to_string(v) + " is out of range");
    return static_cast<int>(v);
  }

  // An integer array's values: the binary block, or `count` tokens.
  class IntSource {
   public:
    IntSource(VtkReader& r, long long count, const TextToken& type, long line, const char* what)
        : r_(r), what_(what) {
      if (r.binary_) {
        bt_ = r.type_of(type, what);
        if (bt_.size == 0) throw r.scan_.error(type.line, std::string("bit ") + what + " are not supported");
        at_ = r.skip_binary(count, bt_, line, what);
      }
    }
    // The next value and where it sits (line or byte, for messages).
    int next(long* line, std::size_t* byte) {
      if (!r_.binary_) return r_.read_small_int(what_, line);
      const std::size_t at = at_;
      at_ += bt_.size;
      if (byte) *byte = at;
      if (line) *line = -static_cast<long>(at) - 1;  // a byte place, see place_error
      return r_.int_at(at, bt_, what_);
    }

   private:
    VtkReader& r_;
    const char* what_;
    BinType bt_;
    std::size_t at_ = 0;
  };

  // A "line" below zero stands for byte -line-1 (binary values).
  Error place_error(long line, const std::string& cause) const {
    if (line < 0) return error_at_byte(name_, static_cast<std::size_t>(-(line + 1)), cause);
    return scan_.error(line, cause);
  }

  // --- sections --------------------------------------------------------------

  void read_points(const TextToken& kw) {
    if (have_points_) throw scan_.error(kw.line, "a second POINTS section");
    const TextToken t = scan_.next();
    const long long n = scan_.parse_int(t, "the POINTS count");
    const TextToken type = scan_.expect_token("the POINTS data type");
    if (!binary_) scan_.check_count_fits(n, 3, t.line, "POINTS");
    if (n < 0) throw scan_.error(t.line, "POINTS count " + std::to_string(n) + " is negative");
    if (n > INT_MAX) throw scan_.error(t.line, "POINTS count is too large");
    if (binary_) {
      const BinType bt = type_of(type, "POINTS");
      if (!bt.is_float)
        throw scan_.error(type.line, "binary POINTS of type \"" + std::string(type.text.substr(0, 40)) +
                                         "\" are not supported (float or double)");
      const std::size_t at = skip_binary(3 * n, bt, t.line, "POINTS");
      coord_bytes_ = bt.size;
      mesh_.points.reserve(n);
      src_->coord_spans.reserve(n);
      for (long long v = 0; v < n; ++v) {
        const std::size_t p = at + static_cast<std::size_t>(v) * 3 * bt.size;
        const Eigen::Vector3d x(double_at(p, bt), double_at(p + bt.size, bt), double_at(p + 2 * bt.size, bt));
        if (!x.allFinite())
          throw error_at_byte(name_, p, "point " + std::to_string(v) + " has a non-finite coordinate");
        mesh_.points.push_back(x);
        src_->coord_spans.push_back({p, static_cast<std::size_t>(3 * bt.size)});
      }
      have_points_ = true;
      return;
    }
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
      if (!binary_) scan_.check_count_fits(b, 1, t2.line, "CELLS");
      if (a > b) throw scan_.error(t1.line, "CELLS count " + std::to_string(a) +
                                                " is larger than its size " + std::to_string(b));
      // Legacy binary cells are 4-byte ints.
      static const TextToken kInt{"int", 0, 0};
      IntSource values(*this, b, kInt, t1.line, "a cell's point count");
      ncells_ = a;
      cell_start_.reserve(a + 1);
      cell_line_.reserve(a);
      conn_.reserve(b - a);
      long long used = 0;
      cell_start_.push_back(0);
      for (long long c = 0; c < a; ++c) {
        // the earlier cells may have used up the size (a <= b is not enough)
        if (used >= b)
          throw scan_.error(t2.line, "CELLS size " + std::to_string(b) + " leaves no room for cell " +
                                         std::to_string(c) + " of " + std::to_string(a));
        long line = 0;
        const int k = values.next(&line, nullptr);
        if (k < 0 || used + 1 + k > b)
          throw place_error(line, "cell " + std::to_string(c) + " has " + std::to_string(k) +
                                      " points, more than the CELLS size " + std::to_string(b) +
                                      " leaves room for");
        used += 1 + k;
        for (int i = 0; i < k; ++i) conn_.push_back(values.next(nullptr, nullptr));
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
    const TextToken otype = scan_.expect_token("the OFFSETS data type");
    if (!binary_) {
      scan_.check_count_fits(noffsets, 1, line, "CELLS OFFSETS");
      scan_.check_count_fits(nconn, 1, line, "CELLS CONNECTIVITY");
    }
    IntSource offsets(*this, noffsets, otype, line, "a cell offset");
    ncells_ = noffsets > 0 ? noffsets - 1 : 0;
    cell_start_.reserve(noffsets);
    cell_line_.reserve(ncells_);
    for (long long i = 0; i < noffsets; ++i) {
      long oline = 0;
      const int off = offsets.next(&oline, nullptr);
      if ((i == 0 && off != 0) || (i > 0 && off < static_cast<long long>(cell_start_.back())) ||
          off > nconn)
        throw place_error(oline, "cell offset " + std::to_string(off) +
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
    const TextToken ctype = scan_.expect_token("the CONNECTIVITY data type");
    IntSource ids(*this, nconn, ctype, c.line, "a point index");
    conn_.reserve(nconn);
    // The line of a cell is the line of its first point id.
    std::size_t cell = 0;
    for (long long i = 0; i < nconn; ++i) {
      long pline = 0;
      conn_.push_back(ids.next(&pline, nullptr));
      while (cell < static_cast<std::size_t>(ncells_) && cell_start_[cell] == static_cast<std::size_t>(i)) {
        cell_line_[cell] = pline;
        ++cell;
      }
    }
  }

  int check_point(int p, long long c) const {
    if (p < 0 || p >= static_cast<int>(mesh_.points.size()))
      throw place_error(cell_line_[c], "cell " + std::to_string(c) + " refers to point " +
                                           std::to_string(p) + ", but there are " +
                                           std::to_string(mesh_.points.size()) + " points (0-based)");
    return p;
  }

  // "line N" or "byte N" of cell c's first point, for messages.
  std::string cell_place(long long c) const {
    const long l = cell_line_[c];
    return l < 0 ? "byte " + std::to_string(-(l + 1)) : "line " + std::to_string(l);
  }

  void read_cell_types(const TextToken& kw) {
    if (have_types_) throw scan_.error(kw.line, "a second CELL_TYPES section");
    if (!have_cells_) throw scan_.error(kw.line, "CELL_TYPES before CELLS");
    const TextToken t = scan_.next();
    const long long n = scan_.parse_int(t, "the CELL_TYPES count");
    if (n != ncells_)
      throw scan_.error(t.line, "CELL_TYPES count " + std::to_string(n) + " does not match the " +
                                    std::to_string(ncells_) + " cells");
    if (!binary_) scan_.check_count_fits(n, 1, t.line, "CELL_TYPES");
    static const TextToken kInt{"int", 0, 0};
    IntSource types(*this, n, kInt, t.line, "a cell type");
    std::map<long long, std::size_t> others;  // cells of other types, for SourceFile::other_elements
    for (long long c = 0; c < n; ++c) {
      long tline = 0;
      const long long type = types.next(&tline, nullptr);
      const std::size_t begin = cell_start_[c], end = cell_start_[c + 1];
      const long long npts = static_cast<long long>(end - begin);
      const int expected = vtk_cell_nodes(type);
      if (expected == kVtkUnknown)
        throw place_error(tline, "unknown VTK cell type " + std::to_string(type) + " (cell " +
                                     std::to_string(c) + ")");
      if (expected != kVtkVariable && npts != expected)
        throw place_error(tline, "cell " + std::to_string(c) + " has type " + std::to_string(type) +
                                     ", which needs " + std::to_string(expected) + " points, but it has " +
                                     std::to_string(npts) + " (" + cell_place(c) + ")");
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
      const TextToken type = scan_.expect_token("the SCALARS data type");
      // The optional component count sits on the SCALARS line.
      long long ncomp = 1;
      const TextToken next = scan_.peek();
      if (next.line == name.line && looks_numeric(next.text))
        ncomp = scan_.read_int("the SCALARS component count");
      if (ncomp < 1 || ncomp > 4)
        throw scan_.error(name.line, "SCALARS component count " + std::to_string(ncomp) +
                                         " is not in 1..4");
      // In a binary file the data follow the SCALARS line when no
      // LOOKUP_TABLE line comes; peek only at text that starts a line.
      const TextToken lt = scan_.peek();
      if ((!binary_ || lt.line > name.line) && equals_lower(lt.text, "lookup_table")) {
        scan_.next();
        scan_.expect_token("the lookup table name");
      }
      if (binary_ && is_string_type(type.text)) return false;
      if (data_ == Data::Point && equals_lower(name.text, "fixed")) {
        read_fixed(ncomp, type, name.line);
      } else {
        skip_array(n * ncomp, type, name.line, "SCALARS");
      }
    } else if (equals_lower(k, "vectors") || equals_lower(k, "normals")) {
      return skip_named(3 * n, kw);
    } else if (equals_lower(k, "tensors")) {
      return skip_named(9 * n, kw);
    } else if (equals_lower(k, "tensors6")) {
      return skip_named(6 * n, kw);
    } else if (equals_lower(k, "texture_coordinates")) {
      scan_.expect_token("the array name");
      const long long dim = scan_.read_int("the texture dimension");
      const TextToken type = scan_.expect_token("the data type");
      if (dim < 1 || dim > 3) throw scan_.error(kw.line, "texture dimension not in 1..3");
      skip_array(dim * n, type, kw.line, "TEXTURE_COORDINATES");
    } else if (equals_lower(k, "color_scalars")) {
      scan_.expect_token("the array name");
      const long long nvalues = scan_.read_int("the COLOR_SCALARS value count");
      if (nvalues < 1 || nvalues > 4) throw scan_.error(kw.line, "COLOR_SCALARS count not in 1..4");
      skip_array(nvalues * n, kUnsignedChar, kw.line, "COLOR_SCALARS");  // bytes in BINARY
    } else if (equals_lower(k, "lookup_table")) {
      scan_.expect_token("the table name");
      const long long size = scan_.read_int("the LOOKUP_TABLE size");
      if (size < 0) throw scan_.error(kw.line, "negative LOOKUP_TABLE size");
      skip_array(4 * size, kUnsignedChar, kw.line, "LOOKUP_TABLE");
    } else if (equals_lower(k, "global_ids") || equals_lower(k, "pedigree_ids")) {
      scan_.expect_token("the array name");
      const TextToken type = scan_.expect_token("the data type");
      if (is_string_type(type.text)) return false;
      skip_array(n, type, kw.line, std::string(k).c_str());
    } else {
      return false;
    }
    return true;
  }

  static bool is_string_type(std::string_view type) {
    return equals_lower(type, "string") || equals_lower(type, "utf8_string") ||
           equals_lower(type, "variant");
  }

  // "KEYWORD name type" and `count` values. Returns false for string data.
  bool skip_named(long long count, const TextToken& kw) {
    scan_.expect_token("the attribute name");
    const TextToken type = scan_.expect_token("the attribute data type");
    if (binary_ && is_string_type(type.text)) return false;
    skip_array(count, type, kw.line, std::string(kw.text).c_str());
    return true;
  }

  // Skips `count` values of `type`: tokens, or the binary block.
  void skip_array(long long count, const TextToken& type, long line, const char* what) {
    if (binary_) {
      skip_binary(count, type_of(type, what), line, what);
      return;
    }
    scan_.check_count_fits(count, 1, line, what);
    scan_.skip_tokens(static_cast<std::size_t>(count), (std::string("a ") + what + " block").c_str());
  }

  void read_fixed(long long ncomp, const TextToken& type, long line) {
    have_fixed_ = true;
    if (mesh_.locked.empty()) mesh_.locked.assign(mesh_.points.size(), 0);
    if (binary_) {
      const BinType bt = type_of(type, "\"fixed\" flags");
      const std::size_t at = skip_binary(data_count_ * ncomp, bt, line, "\"fixed\" flags");
      for (long long i = 0; i < data_count_ * ncomp; ++i) {
        const bool set = bt.size == 0 ? (static_cast<unsigned char>(*data_at(at + i / 8)) >> (7 - i % 8)) & 1
                                      : double_at(at + static_cast<std::size_t>(i) * bt.size, bt) != 0;
        if (set) mesh_.locked[i / ncomp] = 1;
      }
      return;
    }
    scan_.check_count_fits(data_count_ * ncomp, 1, line, "SCALARS");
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
      // meshio writes point data as FIELD arrays: "fixed" counts there too.
      if (data_ == Data::Point && equals_lower(name.text, "fixed") && ntuples == data_count_ && ncomp >= 1)
        read_fixed(ncomp, type, name.line);
      else
        skip_array(ncomp * ntuples, type, name.line, "FIELD array");
      const TextToken md = scan_.peek();
      if ((!binary_ || md.line > name.line) && equals_lower(md.text, "metadata")) {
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
  bool binary_ = false;
  int coord_bytes_ = 8;  // BINARY POINTS: 4 (float) or 8 (double)
  bool have_points_ = false, have_cells_ = false, have_types_ = false, have_fixed_ = false;
  long long ncells_ = 0;
  std::vector<std::size_t> cell_start_;  // ncells + 1 offsets into conn_
  std::vector<long> cell_line_;          // line where each cell starts
  std::vector<int> conn_;
  std::vector<int> lock_;
  Data data_ = Data::None;
  long long data_count_ = 0;
  long data_line_ = 0;      // line of the last POINT_DATA / CELL_DATA
  bool data_empty_ = true;  // no attribute after it yet
};

}  // namespace

HexMesh read_vtk(const std::string& bytes, const std::string& name) {
  VtkReader reader(bytes, name);
  return reader.read(bytes);
}

}  // namespace hexframe
