#include "hexframe/io/read_vtu.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string_view>

#include "hexframe/io/element_loss.h"
#include "hexframe/io/vtk_cell_types.h"
#include "hexframe/io/xml_scan.h"
#include "hexframe/util/error.h"

// The XML is read by xml_scan's tag scanner. Raw appended data is binary
// and may hold any byte, so scanning stops at <AppendedData>: its data run
// from the '_' after the tag to the last "</AppendedData>", which must be
// followed by "</VTKFile>" alone.

namespace hexframe {

namespace {

// VTK's DataArray types: bytes per value, float, signed.
struct VtuType {
  int size = 0;
  bool is_float = false, is_signed = false;
};

bool vtu_type(std::string_view name, VtuType* t) {
  struct Entry {
    const char* name;
    VtuType type;
  };
  static const Entry kTypes[] = {
      {"Int8", {1, false, true}},    {"UInt8", {1, false, false}},  {"Int16", {2, false, true}},
      {"UInt16", {2, false, false}}, {"Int32", {4, false, true}},   {"UInt32", {4, false, false}},
      {"Int64", {8, false, true}},   {"UInt64", {8, false, false}}, {"Float32", {4, true, true}},
      {"Float64", {8, true, true}},
  };
  for (const Entry& e : kTypes)
    if (name == e.name) {
      *t = e.type;
      return true;
    }
  return false;
}

struct Array {
  std::string_view section;  // Points, Cells, PointData, CellData, FieldData
  std::string_view name, type, format;
  long long ncomp = 1;
  bool has_offset = false;
  unsigned long long offset = 0;
  std::size_t offset_value_begin = 0, offset_value_end = 0;
  std::size_t tag = 0;  // where the start tag is, for messages
  std::size_t content_begin = 0, content_end = 0;
  bool content_fixed = false;  // the data text was found before a child element
};

class VtuReader {
 public:
  VtuReader(const std::string& bytes, const std::string& name) : b_(bytes), name_(name) {}

  HexMesh read() {
    auto src = std::make_shared<SourceFile>();
    src->path = name_;
    src->format = Format::Vtu;
    src->bytes = b_;
    src_ = src.get();
    parse_xml();
    model_ = std::make_shared<VtuModel>();
    read_points();
    read_cells();
    read_fixed();
    finish_offsets();

    if (!lock_.empty()) {
      if (mesh_.locked.empty()) mesh_.locked.assign(mesh_.points.size(), 0);
      for (int v : lock_) mesh_.locked[v] = 1;
    }
    bool any = false;
    for (auto l : mesh_.locked) any = any || l;
    if (!any) mesh_.locked.clear();
    src->points = mesh_.points;
    src->model = model_;
    mesh_.source = std::move(src);
    return std::move(mesh_);
  }

 private:
  // --- places ---------------------------------------------------------------

  long line_at(std::size_t off) { return xml_.line_at(off); }
  Error err(std::size_t off, const std::string& cause) { return xml_.err(off, cause); }
  std::string where(const Array& a) {
    return name_ + ":line " + std::to_string(line_at(a.tag)) + ": DataArray " + xml_quoted(a.name);
  }

  // --- XML ------------------------------------------------------------------

  [[noreturn]] void truncated(std::size_t off, const std::string& what) { xml_.truncated(off, what); }
  bool next_tag(XmlTag& t) { return xml_.next_tag(t); }

  long long int_attr(const XmlTag& t, std::string_view n, long long dflt, bool required = false) {
    const XmlAttr* a = t.attr(n);
    if (!a) {
      if (required)
        throw err(t.begin, "<" + std::string(t.name) + "> has no " + std::string(n) + " attribute");
      return dflt;
    }
    long long v = 0;
    const auto r = std::from_chars(a->value.data(), a->value.data() + a->value.size(), v);
    if (r.ec != std::errc() || r.ptr != a->value.data() + a->value.size() || v < 0)
      throw err(a->value_offset, std::string(n) + "=" + xml_quoted(a->value) + " is not a count");
    return v;
  }

  // Where parse_xml is in the element tree.
  struct XmlState {
    std::vector<std::string_view> stack;  // names of the open elements
    bool seen_root = false, closed_root = false;
    int array_depth = -1;  // stack depth of the open DataArray
    int npieces = 0;
  };

  // Reads the tags up to <AppendedData> (read_appended) or the end: the root's
  // format attributes, the piece's counts, and where each DataArray's text is.
  void parse_xml() {
    XmlState s;
    XmlTag t;
    while (next_tag(t)) {
      if (s.closed_root) throw err(t.begin, "content after </VTKFile>");
      if (t.closing) {
        close_element(t, s);
        continue;
      }
      if (!s.seen_root) {
        if (t.name != "VTKFile") throw err(t.begin, "not a VTK XML file (the root element is not <VTKFile>)");
        read_root(t);
        s.seen_root = true;
      } else if (s.stack.empty()) {
        throw err(t.begin, "a second root element");
      }
      if (s.array_depth >= 0) {
        child_of_array(t, s);
        continue;
      }
      if (t.name == "Piece") {
        if (++s.npieces > 1) throw err(t.begin, "a VTU with more than one <Piece> is not supported");
        npoints_ = int_attr(t, "NumberOfPoints", 0, true);
        ncells_ = int_attr(t, "NumberOfCells", 0, true);
        if (npoints_ > INT_MAX || ncells_ > INT_MAX) throw err(t.begin, "too many points or cells");
      } else if (t.name == "DataArray") {
        open_data_array(t, s);
      } else if (t.name == "AppendedData") {
        read_appended(t);
        if (s.npieces == 0) throw err(t.begin, "no <Piece> before <AppendedData>");
        return;
      } else if (t.name == "UnstructuredGrid" && s.stack.size() != 1) {
        throw err(t.begin, "<UnstructuredGrid> not directly inside <VTKFile>");
      }
      if (!t.self_closing) s.stack.push_back(t.name);
      else if (t.name == "VTKFile") s.closed_root = true;
    }
    if (!s.seen_root) throw err(0, "not a VTK XML file (no <VTKFile> element)");
    if (!s.closed_root)
      throw err(b_.size(), "the file ends before </" + std::string(s.stack.back()) + "> (is it truncated?)");
    if (s.npieces == 0) throw err(b_.size(), "no <Piece> in the file");
  }

  // A closing tag: it must close the innermost open element; closing the
  // open DataArray (or one of its children) bounds the array's text.
  void close_element(const XmlTag& t, XmlState& s) {
    if (s.stack.empty() || s.stack.back() != t.name)
      throw err(t.begin, "</" + std::string(t.name.substr(0, 40)) + "> does not close " +
                             (s.stack.empty() ? std::string("any element") : "<" + std::string(s.stack.back()) + ">"));
    s.stack.pop_back();
    if (s.array_depth >= 0) {
      Array& a = arrays_.back();
      if (static_cast<int>(s.stack.size()) == s.array_depth) {
        if (!a.content_fixed) a.content_end = t.begin;
        s.array_depth = -1;
      } else if (!a.content_fixed) {
        a.content_begin = t.end;  // the data may follow the InformationKey children
      }
    }
    if (s.stack.empty()) s.closed_root = true;
  }

  // A tag inside the open DataArray. The data are the array's own text:
  // before its children (VTK 9) or after them.
  void child_of_array(const XmlTag& t, XmlState& s) {
    Array& a = arrays_.back();
    if (!a.content_fixed) {
      if (std::string_view(b_).substr(a.content_begin, t.begin - a.content_begin).find_first_not_of(" \t\r\n") !=
          std::string_view::npos) {
        a.content_end = t.begin;
        a.content_fixed = true;
      } else if (t.self_closing) {
        a.content_begin = t.end;
      }
    }
    if (!t.self_closing) s.stack.push_back(t.name);
  }

  // A <DataArray> start tag: its attributes, checked, as a new Array whose
  // text starts after the tag.
  void open_data_array(const XmlTag& t, XmlState& s) {
    Array a;
    a.section = s.stack.empty() ? std::string_view() : s.stack.back();
    a.tag = t.begin;
    if (const XmlAttr* x = t.attr("Name")) a.name = x->value;
    const XmlAttr* type = t.attr("type");
    if (!type) throw err(t.begin, "a DataArray without a type");
    a.type = type->value;
    const XmlAttr* format = t.attr("format");
    a.format = format ? format->value : std::string_view("ascii");
    a.ncomp = int_attr(t, "NumberOfComponents", 1);
    if (a.ncomp > (1 << 20)) throw err(t.begin, "NumberOfComponents " + std::to_string(a.ncomp) + " is too large");
    if (a.format == "appended") {
      a.has_offset = true;
      a.offset = static_cast<unsigned long long>(int_attr(t, "offset", 0, true));
      const XmlAttr* o = t.attr("offset");
      a.offset_value_begin = o->value_offset;
      a.offset_value_end = o->value_offset + o->value.size();
    } else if (a.format != "ascii" && a.format != "binary") {
      throw err(t.begin, "DataArray format " + xml_quoted(a.format) + " is not ascii, binary or appended");
    }
    a.content_begin = a.content_end = t.end;
    arrays_.push_back(a);
    if (!t.self_closing) s.array_depth = static_cast<int>(s.stack.size());
  }

  void read_root(const XmlTag& t) {
    const XmlAttr* type = t.attr("type");
    if (!type || type->value != "UnstructuredGrid")
      throw err(t.begin, "VTK XML type " + xml_quoted(type ? type->value : "") +
                             " is not supported (only UnstructuredGrid, .vtu)");
    const XmlAttr* order = t.attr("byte_order");
    if (order && order->value != "LittleEndian" && order->value != "BigEndian")
      throw err(t.begin, "byte_order " + xml_quoted(order->value) + " is not LittleEndian or BigEndian");
    fmt_.little_endian = !order || order->value == "LittleEndian";
    const XmlAttr* header = t.attr("header_type");
    if (header && header->value != "UInt32" && header->value != "UInt64")
      throw err(t.begin, "header_type " + xml_quoted(header->value) + " is not UInt32 or UInt64");
    fmt_.header_bytes = header && header->value == "UInt64" ? 8 : 4;
    if (const XmlAttr* c = t.attr("compressor")) {
      if (c->value == "vtkZLibDataCompressor")
        fmt_.compressed = true;
      else if (!c->value.empty())
        throw err(t.begin, "compressor " + xml_quoted(c->value) + " is not supported (only vtkZLibDataCompressor)");
    }
  }

  void read_appended(const XmlTag& t) {
    if (t.self_closing) throw err(t.begin, "an empty <AppendedData/>");
    const XmlAttr* enc = t.attr("encoding");
    appended_base64_ = enc && enc->value == "base64";
    if (enc && !appended_base64_ && enc->value != "raw")
      throw err(t.begin, "AppendedData encoding " + xml_quoted(enc->value) + " is not raw or base64");
    std::size_t i = t.end;
    while (i < b_.size() && xml_space(b_[i])) ++i;
    if (i >= b_.size()) truncated(t.begin, "<AppendedData>");
    if (b_[i] != '_') throw err(i, "the appended data do not start with '_'");
    appended_begin_ = i + 1;
    const std::size_t close = b_.rfind("</AppendedData>");
    if (close == std::string::npos || close < appended_begin_) truncated(t.begin, "<AppendedData>");
    appended_end_ = close;
    std::size_t j = close + 15;
    while (j < b_.size() && xml_space(b_[j])) ++j;
    if (b_.compare(j, 10, "</VTKFile>") != 0)
      throw err(j, "the file ends before </VTKFile> (is it truncated?)");
    j += 10;
    while (j < b_.size() && xml_space(b_[j])) ++j;
    if (j != b_.size()) throw err(j, "content after </VTKFile>");
    have_appended_ = true;
  }

  // --- array data -----------------------------------------------------------

  VtuType type_of(const Array& a) {
    VtuType t;
    if (!vtu_type(a.type, &t)) throw err(a.tag, "DataArray " + xml_quoted(a.name) + " has type " + xml_quoted(a.type) + ", not a number type");
    return t;
  }

  // The encoded block of an appended array: [begin, limit) in the file.
  std::size_t appended_limit(const Array& a) {
    std::size_t limit = appended_end_;
    for (const Array& o : arrays_)
      if (o.has_offset && o.offset > a.offset && appended_begin_ + o.offset < limit)
        limit = appended_begin_ + static_cast<std::size_t>(o.offset);
    return limit;
  }

  // The bytes of a binary or appended array; *begin / *end get the encoded
  // block's span in the file (for base64, the text without spaces around it).
  std::string payload(const Array& a, std::size_t* begin = nullptr, std::size_t* end = nullptr,
                      bool* apart = nullptr) {
    const std::string w = where(a);
    std::string decoded;
    std::string_view block;
    std::size_t b0 = 0, b1 = 0;
    bool text = true;
    if (a.format == "binary") {
      b0 = a.content_begin;
      b1 = a.content_end;
    } else {
      if (!have_appended_) throw err(a.tag, "DataArray " + xml_quoted(a.name) + " is appended, but there is no <AppendedData>");
      if (a.offset > appended_end_ - appended_begin_)
        throw err(a.tag, "DataArray " + xml_quoted(a.name) + " offset " + std::to_string(a.offset) +
                             " is beyond the appended data (" + std::to_string(appended_end_ - appended_begin_) + " bytes)");
      b0 = appended_begin_ + static_cast<std::size_t>(a.offset);
      if (appended_base64_) {
        b1 = appended_limit(a);
      } else {
        text = false;
        block = std::string_view(b_).substr(b0, appended_end_ - b0);
      }
    }
    if (text) {
      while (b0 < b1 && xml_space(b_[b0])) ++b0;
      while (b1 > b0 && xml_space(b_[b1 - 1])) --b1;
      const std::string_view enc = std::string_view(b_).substr(b0, b1 - b0);
      if (!base64_decode(enc, &decoded)) throw Error(w + ": the data are not valid base64");
      block = decoded;
      if (apart) {
        // Header length is known once decoded; '=' at its end means two streams.
        std::size_t hl = static_cast<std::size_t>(fmt_.header_bytes);
        if (fmt_.compressed && decoded.size() >= hl)
          hl *= 3 + static_cast<std::size_t>(vtu_word(decoded.data(), fmt_.header_bytes, fmt_.little_endian));
        const std::size_t last = (hl / 3 + 1) * 4 - 1;
        *apart = hl % 3 != 0 && last < enc.size() && enc[last] == '=';
      }
    }
    std::size_t used = 0;
    std::string out = vtu_block_decode(block, fmt_, w, &used);
    if (begin) *begin = b0;
    if (end) *end = text ? b1 : b0 + used;
    return out;
  }

  // Numbers of an array: `count` values as doubles (points, flags).
  std::vector<double> doubles(const Array& a, long long count, std::vector<CoordSpan>* spans = nullptr) {
    const VtuType t = type_of(a);
    std::vector<double> v;
    if (a.format == "ascii") {
      ascii_values(a, count, [&](std::string_view tok, std::size_t off) {
        double d = 0;
        const char* f = tok.data();
        if (*f == '+') ++f;
        const auto r = std::from_chars(f, tok.data() + tok.size(), d);
        if (r.ptr != tok.data() + tok.size() || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
          throw err(off, "expected a number in DataArray " + xml_quoted(a.name) + ", found " + xml_quoted(tok));
        if (r.ec == std::errc::result_out_of_range) d = std::strtod(std::string(tok).c_str(), nullptr);
        if (!std::isfinite(d)) throw err(off, "value " + xml_quoted(tok) + " in DataArray " + xml_quoted(a.name) + " is not finite");
        v.push_back(d);
        if (spans) spans->push_back({off, tok.size()});
      });
      return v;
    }
    const std::string p = payload(a);
    check_size(a, p, count, t);
    v.reserve(static_cast<std::size_t>(count));
    for (long long i = 0; i < count; ++i) v.push_back(value(p.data() + i * t.size, t));
    return v;
  }

  std::vector<long long> ints(const Array& a, long long count) {
    const VtuType t = type_of(a);
    if (t.is_float) throw err(a.tag, "DataArray " + xml_quoted(a.name) + " of type " + xml_quoted(a.type) + " must hold integers");
    std::vector<long long> v;
    if (a.format == "ascii") {
      ascii_values(a, count, [&](std::string_view tok, std::size_t off) {
        long long x = 0;
        const char* f = tok.data();
        if (*f == '+') ++f;
        const auto r = std::from_chars(f, tok.data() + tok.size(), x);
        if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
          throw err(off, "expected an integer in DataArray " + xml_quoted(a.name) + ", found " + xml_quoted(tok));
        v.push_back(x);
      });
      return v;
    }
    const std::string p = payload(a);
    check_size(a, p, count, t);
    v.reserve(static_cast<std::size_t>(count));
    for (long long i = 0; i < count; ++i) {
      const std::uint64_t u = vtu_word(p.data() + i * t.size, t.size, fmt_.little_endian);
      long long x;
      if (t.is_signed) {
        std::uint64_t s = u;
        if (t.size < 8 && ((u >> (8 * t.size - 1)) & 1)) s |= ~std::uint64_t{0} << (8 * t.size);
        x = static_cast<long long>(s);
      } else {
        x = u > static_cast<std::uint64_t>(LLONG_MAX) ? LLONG_MAX : static_cast<long long>(u);
      }
      v.push_back(x);
    }
    return v;
  }

  double value(const char* p, const VtuType& t) const {
    const std::uint64_t u = vtu_word(p, t.size, fmt_.little_endian);
    if (t.is_float && t.size == 4) {
      const std::uint32_t u32 = static_cast<std::uint32_t>(u);
      float f;
      std::memcpy(&f, &u32, 4);
      return f;
    }
    if (t.is_float) {
      double d;
      std::memcpy(&d, &u, 8);
      return d;
    }
    if (t.is_signed && t.size < 8 && ((u >> (8 * t.size - 1)) & 1))
      return static_cast<double>(static_cast<long long>(u | (~std::uint64_t{0} << (8 * t.size))));
    return t.is_signed ? static_cast<double>(static_cast<long long>(u)) : static_cast<double>(u);
  }

  // Divides rather than multiplies: a count near 2^61 times 8 would wrap
  // around to the payload size (a fuzzer found one).
  void check_size(const Array& a, const std::string& p, long long count, const VtuType& t) {
    if (count < 0 || p.size() % t.size != 0 || static_cast<unsigned long long>(count) != p.size() / t.size)
      throw Error(where(a) + ": holds " + std::to_string(p.size()) + " bytes, " +
                  std::to_string(count) + " values of " + std::string(a.type) + " are declared");
  }

  template <class Fn>
  void ascii_values(const Array& a, long long count, Fn fn) {
    std::size_t i = a.content_begin;
    long long n = 0;
    while (true) {
      while (i < a.content_end && xml_space(b_[i])) ++i;
      if (i >= a.content_end) break;
      const std::size_t s = i;
      while (i < a.content_end && !xml_space(b_[i])) ++i;
      if (n == count) throw err(s, "DataArray " + xml_quoted(a.name) + " holds more than its " + std::to_string(count) + " values");
      fn(std::string_view(b_).substr(s, i - s), s);
      ++n;
    }
    if (n != count)
      throw err(a.content_end, "DataArray " + xml_quoted(a.name) + " holds " + std::to_string(n) + " values, " +
                                   std::to_string(count) + " expected");
  }

  const Array* find(std::string_view section, std::string_view name, bool first = false) const {
    for (const Array& a : arrays_)
      if (a.section == section && (first || a.name == name)) return &a;
    return nullptr;
  }

  // --- the mesh -------------------------------------------------------------

  void read_points() {
    const Array* a = find("Points", "", true);
    if (!a) throw err(b_.size(), "no <Points> DataArray");
    if (a->ncomp != 3) throw err(a->tag, "the Points DataArray has " + std::to_string(a->ncomp) + " components, not 3");
    const VtuType t = type_of(*a);
    if (!t.is_float) throw err(a->tag, "Points of type " + xml_quoted(a->type) + " are not supported (Float32 or Float64)");
    VtuModel& m = *model_;
    m.block = fmt_;
    m.coord_bytes = t.size;
    points_array_ = a;
    const long long n = npoints_;
    std::vector<double> xyz;
    if (a->format == "ascii") {
      m.layout = VtuModel::Layout::Ascii;
      std::vector<CoordSpan> tokens;
      xyz = doubles(*a, 3 * n, &tokens);
      for (long long v = 0; v < n; ++v) {
        const CoordSpan& x = tokens[3 * v];
        const CoordSpan& z = tokens[3 * v + 2];
        src_->coord_spans.push_back({x.offset, z.offset + z.length - x.offset});
      }
    } else {
      m.layout = a->format == "binary" ? VtuModel::Layout::Inline : VtuModel::Layout::Appended;
      m.base64 = a->format == "binary" || appended_base64_;
      std::string p = payload(*a, &m.begin, &m.end, &m.header_apart);
      check_size(*a, p, 3 * n, t);
      if (fmt_.compressed) {
        // The source's block size, reused when the points are re-encoded.
        std::string block;
        if (m.base64) base64_decode(std::string_view(b_).substr(m.begin, m.end - m.begin), &block);
        else block = b_.substr(m.begin, std::min<std::size_t>(m.end - m.begin, 3 * fmt_.header_bytes));
        if (block.size() >= 2u * fmt_.header_bytes)
          m.block_size = vtu_word(block.data() + fmt_.header_bytes, fmt_.header_bytes, fmt_.little_endian);
      }
      xyz.reserve(3 * n);
      for (long long i = 0; i < 3 * n; ++i) xyz.push_back(value(p.data() + i * t.size, t));
      // Raw uncompressed appended points are patched in place; otherwise the
      // span is the point's place in the decoded array.
      const bool in_place = !m.base64 && !fmt_.compressed;
      const std::size_t base = in_place ? m.begin + fmt_.header_bytes : 0;
      for (long long v = 0; v < n; ++v)
        src_->coord_spans.push_back({base + static_cast<std::size_t>(v) * 3 * t.size, static_cast<std::size_t>(3 * t.size)});
      src_->binary = true;
      src_->big_endian = !fmt_.little_endian;
    }
    mesh_.points.reserve(n);
    for (long long v = 0; v < n; ++v) {
      const Eigen::Vector3d p(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]);
      if (!p.allFinite()) throw Error(where(*a) + ": point " + std::to_string(v) + " has a non-finite coordinate");
      mesh_.points.push_back(p);
    }
  }

  void read_cells() {
    if (ncells_ == 0) return;
    const Array* conn = find("Cells", "connectivity");
    const Array* offs = find("Cells", "offsets");
    const Array* types = find("Cells", "types");
    if (!conn || !offs || !types) throw err(b_.size(), "<Cells> needs the connectivity, offsets and types arrays");
    const std::vector<long long> off = ints(*offs, ncells_);
    const std::vector<long long> type = ints(*types, ncells_);
    // The connectivity size is the last offset.
    const long long nconn = off.back();
    if (nconn < 0) throw Error(where(*offs) + ": the last offset " + std::to_string(nconn) + " is negative");
    if (conn->format == "ascii") {
      // Each id takes at least two characters.
      if (static_cast<unsigned long long>(nconn) > (conn->content_end - conn->content_begin + 1) / 2)
        throw err(conn->tag, "DataArray \"connectivity\" holds fewer than the " + std::to_string(nconn) + " values the offsets need");
    }
    const std::vector<long long> ids = ints(*conn, nconn);
    long long start = 0;
    const int np = static_cast<int>(mesh_.points.size());
    std::map<long long, std::size_t> others;  // cells of other types, for SourceFile::other_elements
    for (long long c = 0; c < ncells_; ++c) {
      const long long end = off[c];
      if (end < start || end > nconn)
        throw Error(where(*offs) + ": offset " + std::to_string(end) + " of cell " + std::to_string(c) +
                    " is out of order");
      const long long npts = end - start;
      const int expected = vtk_cell_nodes(type[c]);
      if (expected == kVtkUnknown)
        throw Error(where(*types) + ": unknown VTK cell type " + std::to_string(type[c]) + " (cell " + std::to_string(c) + ")");
      if (expected != kVtkVariable && npts != expected)
        throw Error(where(*types) + ": cell " + std::to_string(c) + " has type " + std::to_string(type[c]) +
                    ", which needs " + std::to_string(expected) + " points, but it has " + std::to_string(npts));
      for (long long i = start; i < end; ++i)
        if (ids[i] < 0 || ids[i] >= np)
          throw Error(where(*conn) + ": cell " + std::to_string(c) + " refers to point " + std::to_string(ids[i]) +
                      ", but there are " + std::to_string(np) + " points (0-based)");
      if (type[c] == 12) {
        std::array<int, 8> hex;
        for (int lv = 0; lv < 8; ++lv) hex[lv] = static_cast<int>(ids[start + lv]);
        mesh_.hexes.push_back(hex);
        mesh_.hex_tags.push_back(0);
      } else if (type[c] == 9) {
        std::array<int, 4> quad;
        for (int k = 0; k < 4; ++k) quad[k] = static_cast<int>(ids[start + k]);
        mesh_.quads.push_back(quad);
        mesh_.quad_tags.push_back(0);
      } else {
        ++others[type[c]];
        if (vtk_cell_is_other_3d(type[c]))
          for (long long i = start; i < end; ++i) lock_.push_back(static_cast<int>(ids[i]));
      }
      start = end;
    }
    for (const auto& [t, count] : others) note_other_element(*src_, vtk_kind(t), count);
  }

  void read_fixed() {
    const Array* a = find("PointData", "fixed");
    if (!a) return;
    if (a->ncomp < 1) throw err(a->tag, "the \"fixed\" array has no components");
    const std::vector<double> v = doubles(*a, npoints_ * a->ncomp);
    for (long long i = 0; i < npoints_ * a->ncomp; ++i)
      if (v[i] != 0) lock_.push_back(static_cast<int>(i / a->ncomp));
  }

  // Every appended array's block must lie inside the data; the ones after
  // the Points block are recorded for write_vtu.
  void finish_offsets() {
    for (const Array& a : arrays_) {
      if (!a.has_offset) continue;
      if (!have_appended_) throw err(a.tag, "DataArray " + xml_quoted(a.name) + " is appended, but there is no <AppendedData>");
      if (a.offset > appended_end_ - appended_begin_)
        throw err(a.tag, "DataArray " + xml_quoted(a.name) + " offset " + std::to_string(a.offset) + " is beyond the appended data");
      if (!appended_base64_) check_raw_block(a);
      if (points_array_ && points_array_->has_offset && a.offset > points_array_->offset)
        model_->later_offsets.push_back({a.offset_value_begin, a.offset_value_end, a.offset});
    }
  }

  void check_raw_block(const Array& a) {
    const std::size_t at = appended_begin_ + static_cast<std::size_t>(a.offset);
    const std::size_t left = appended_end_ - at;
    const std::size_t hs = static_cast<std::size_t>(fmt_.header_bytes);
    auto word = [&](std::size_t i) { return vtu_word(b_.data() + at + i * hs, fmt_.header_bytes, fmt_.little_endian); };
    const std::size_t nwords = fmt_.compressed ? 3 : 1;
    if (left < nwords * hs) throw error_at_byte(name_, at, "the appended data end inside the header of " + xml_quoted(a.name));
    unsigned long long need = 0;
    if (!fmt_.compressed) {
      need = hs + word(0);
    } else {
      const unsigned long long nb = word(0);
      if (nb > left / hs) throw error_at_byte(name_, at, "the appended block of " + xml_quoted(a.name) + " declares too many blocks");
      need = (3 + nb) * hs;
      for (unsigned long long i = 0; i < nb && need <= left; ++i) need += word(3 + i);
    }
    if (need > left || need < hs)
      throw error_at_byte(name_, at, "the appended block of " + xml_quoted(a.name) + " runs past the end of the data (is the file truncated?)");
  }

  const std::string& b_;
  std::string name_;
  SourceFile* src_ = nullptr;
  std::shared_ptr<VtuModel> model_;
  HexMesh mesh_;
  XmlScanner xml_{b_, name_};
  VtuBlockFormat fmt_;
  std::vector<Array> arrays_;
  const Array* points_array_ = nullptr;
  long long npoints_ = 0, ncells_ = 0;
  bool have_appended_ = false, appended_base64_ = false;
  std::size_t appended_begin_ = 0, appended_end_ = 0;
  std::vector<int> lock_;
};

}  // namespace

HexMesh read_vtu(const std::string& bytes, const std::string& name) {
  VtuReader reader(bytes, name);
  return reader.read();
}

}  // namespace hexframe
