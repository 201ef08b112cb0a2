// read_msh: one pass over the file with MshCursor, section by section, into
// an MshModel plus the dense node arrays; the HexMesh is assembled at the end.
//
// Field widths in binary files (from the Gmsh reference manual and files
// Gmsh 4.8 writes): 4.1 counts and node/element tags size_t (8 bytes),
// dimensions, types and entity tags int (4); 4.0 counts unsigned long (8),
// node/element tags int (4); 2.2 everything int (4) with text counts. Data
// sections ($NodeData...) have text headers and int tags in every version.
// $PhysicalNames, 2.2's $Periodic and unknown sections are text in any mode.
// Region tags: hex_tags/quad_tags are the element's entity (4.x; for a
// partitioned entity its parent model entity) or its first tag (2.2).
#include "hexframe/io/read_msh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <unordered_map>
#include <unordered_set>

#include "hexframe/io/element_loss.h"
#include "hexframe/io/msh_cursor.h"
#include "hexframe/io/msh_model.h"
#include "hexframe/util/byte_order.h"
#include "hexframe/util/error.h"
#include "hexframe/util/huge_pages.h"

namespace hexframe {

namespace {

// A section name as a message quotes it: cut to 80 characters (a name may
// be megabytes long in a damaged file).
std::string shown(const std::string& name) { return name.size() <= 80 ? name : name.substr(0, 80) + "..."; }

// What an element type is called in a message about elements a conversion drops.
std::string msh_kind(int type) {
  switch (type) {
    case 1: return "lines";
    case 2: return "triangles";
    case 4: return "tetrahedra";
    case 6: return "prisms";
    case 7: return "pyramids";
    case 15: return "points";
    default: return "elements of Gmsh type " + std::to_string(type);
  }
}

// 2.2 files list an element once per physical group it belongs to: which
// (element tag, hex or quad) pairs were already taken. A byte per tag when
// the tags are compact, a hash set otherwise (no allocation per element in
// the usual case).
class FirstLine {
 public:
  explicit FirstLine(const MshModel& m) {
    if (m.version_major != 2) return;
    std::size_t n = 0;
    for (const auto& sec : m.elements)
      for (const auto& b : sec)
        if (b.type == 5 || b.type == 3)
          for (std::uint64_t t : b.tags) {
            lo_ = std::min(lo_, t);
            hi_ = std::max(hi_, t);
            ++n;
          }
    dense_ = n > 0 && hi_ - lo_ < 4 * static_cast<std::uint64_t>(n) + 1024;
    if (dense_) marks_.assign(static_cast<std::size_t>(hi_ - lo_ + 1), 0);
    else sparse_.reserve(n);
  }
  // True the first time (tag, hex) is seen.
  bool take(std::uint64_t tag, bool hex) {
    if (!dense_) return sparse_.insert(tag * 2 + (hex ? 1 : 0)).second;
    std::uint8_t& m = marks_[static_cast<std::size_t>(tag - lo_)];
    const std::uint8_t bit = hex ? 2 : 1;
    if (m & bit) return false;
    m |= bit;
    return true;
  }

 private:
  bool dense_ = false;
  std::uint64_t lo_ = UINT64_MAX, hi_ = 0;
  std::vector<std::uint8_t> marks_;
  std::unordered_set<std::uint64_t> sparse_;
};

class Reader {
 public:
  // `owned`: when not null, the same string as `bytes`, which the reader may
  // take over as SourceFile::bytes once parsing is done.
  Reader(const std::string& bytes, const std::string& name, std::string* owned = nullptr)
      : bytes_(bytes), owned_(owned), name_(name), cur_(bytes, name) {}

  HexMesh run() {
    model_ = std::make_shared<MshModel>();
    bool have_format = false, have_nodes = false, have_elements = false;
    while (true) {
      cur_.skip_ws();
      if (cur_.at_end()) break;
      section_pos_ = cur_.pos();
      section_line_ = cur_.line();
      std::string_view head = cur_.read_line();
      if (head.empty() || head[0] != '$')
        cur_.fail_at(section_pos_, section_line_, "expected a section header ($Name), found " + MshCursor::describe(head));
      const std::string name(head.substr(1));
      if (!have_format && name != "MeshFormat")
        cur_.fail_at(section_pos_, section_line_, "missing $MeshFormat: the file starts with $" + shown(name));
      if (name.compare(0, 3, "End") == 0)
        cur_.fail_at(section_pos_, section_line_, "$" + shown(name) + " without its section");
      if (name == "MeshFormat") {
        if (have_format) cur_.fail_at(section_pos_, section_line_, "second $MeshFormat");
        read_format();
        have_format = true;
      } else if (name == "PhysicalNames") {
        read_physical_names();
      } else if (name == "Entities" && v4()) {
        read_entities();
      } else if (name == "PartitionedEntities" && v4()) {
        read_partitioned();
      } else if (name == "Nodes") {
        if (v4()) read_nodes4(); else read_nodes22(false);
        have_nodes = true;
      } else if (name == "ParametricNodes" && !v4()) {
        read_nodes22(true);
        have_nodes = true;
      } else if (name == "Elements") {
        if (v4()) read_elements4(); else read_elements22();
        have_elements = true;
      } else if (name == "Periodic") {
        read_periodic();
      } else if (name == "GhostElements" && v4()) {
        read_ghosts();
      } else if (name == "NodeData" || name == "ElementData" || name == "ElementNodeData") {
        read_data(name);
      } else {
        read_raw(name);
      }
    }
    if (!have_format) cur_.fail("empty file: no $MeshFormat");
    if (!have_nodes) cur_.fail("missing $Nodes section");
    if (!have_elements) cur_.fail("missing $Elements section");
    return assemble();
  }

 private:
  bool v4() const { return model_->version_major == 4; }
  bool bin() const { return model_->binary; }

  // A count: text, or binary size_t (4.x; 2.2 counts are text).
  std::uint64_t count(const char* what) { return bin() ? cur_.bin_u64(what) : cur_.read_size(what); }
  // A node or element tag: 8 bytes in 4.1 binary, 4 bytes in 4.0 and 2.2.
  std::uint64_t tag(const char* what) {
    if (!bin()) return cur_.read_size(what);
    return cur_.bin_size(model_->version_minor >= 1 && v4() ? 8 : 4, what);
  }
  int tag_width() const { return model_->version_minor >= 1 && v4() ? 8 : 4; }
  int ival(const char* what) { return bin() ? cur_.bin_i32(what) : cur_.read_i32(what); }
  double dval(const char* what) { return bin() ? cur_.bin_f64(what) : cur_.read_double(what); }

  // The position of the next value (past whitespace in text), for messages.
  std::pair<std::size_t, long> mark() {
    if (!bin()) cur_.skip_ws();
    return {cur_.pos(), cur_.line()};
  }

  void end_section(const std::string& name) {
    cur_.skip_ws();
    cur_.expect("$End" + name);
  }

  void read_format() {
    const std::size_t at = cur_.pos();
    const long line = cur_.line();
    std::string_view ver = cur_.read_token();
    int major = 0, minor = 0;
    if (ver == "4.1") {
      major = 4, minor = 1;
    } else if (ver == "4" || ver == "4.0") {
      major = 4, minor = 0;
    } else if (ver == "2.2" || ver == "2.1" || ver == "2" || ver == "2.0") {
      major = 2, minor = 2;
    } else {
      cur_.fail_at(at, line, "unsupported MSH version " + MshCursor::describe(ver) + " (2.2, 4.0 and 4.1 are read)");
    }
    const long long file_type = cur_.read_int("file type");
    const long long data_size = cur_.read_int("data size");
    if (file_type != 0 && file_type != 1) cur_.fail("file type must be 0 (ASCII) or 1 (binary), not " + std::to_string(file_type));
    if (data_size != 8) cur_.fail("data size must be 8, not " + std::to_string(data_size));
    model_->version_major = major;
    model_->version_minor = minor;
    model_->binary = file_type == 1;
    if (model_->binary) {
      cur_.skip_line_end();
      cur_.set_binary(true, false);
      const std::size_t mark = cur_.pos();
      std::uint32_t raw = static_cast<std::uint32_t>(cur_.bin_i32("the endianness marker"));
      if (raw == 1) {
        swap_ = false;
      } else if (MshCursor::swap32(raw) == 1) {
        swap_ = true;
      } else {
        cur_.fail_at(mark, line, "bad endianness marker (expected the int 1)");
      }
      cur_.set_binary(true, swap_);
      big_endian_ = host_big_endian() != swap_;
    }
    end_section("MeshFormat");
  }

  void read_physical_names() {
    const std::uint64_t n = cur_.read_size("physical name count");
    cur_.check_count(n, 6, "physical name");
    std::vector<MshModel::PhysicalName> names;
    names.reserve(static_cast<std::size_t>(n));
    for (std::uint64_t i = 0; i < n; ++i) {
      MshModel::PhysicalName pn;
      pn.dim = cur_.read_i32("physical dimension");
      pn.tag = cur_.read_i32("physical tag");
      cur_.skip_ws();
      std::string_view rest = cur_.read_line();
      if (rest.size() < 2 || rest.front() != '"' || rest.back() != '"')
        cur_.fail_at(cur_.pos(), cur_.line() - 1, "physical name must be quoted, found " + MshCursor::describe(rest));
      pn.name = std::string(rest);
      names.push_back(std::move(pn));
    }
    end_section("PhysicalNames");
    add(MshSection::PhysicalNames, model_->physical_names, std::move(names));
  }

  template <class V, class T>
  void add(MshSection s, V& vec, T&& item) {
    model_->sections.emplace_back(s, vec.size());
    vec.push_back(std::forward<T>(item));
  }

  void read_int_list(std::vector<int>& out, const char* what) {
    const std::uint64_t n = count(what);
    cur_.check_count(n, bin() ? 4 : 2, what);
    out.resize(static_cast<std::size_t>(n));
    for (auto& v : out) v = ival(what);
  }

  void read_entity_body(int dim, bool point_box6, double* box, std::vector<int>& phys, std::vector<int>& bound) {
    const int nbox = (dim == 0 && !point_box6) ? 3 : 6;
    for (int k = 0; k < nbox; ++k) box[k] = dval("entity bounding box");
    read_int_list(phys, "physical tag");
    if (dim > 0) read_int_list(bound, "bounding entity");
  }

  void read_entities() {
    std::uint64_t n[4];
    for (auto& c : n) c = count("entity count");
    std::vector<MshEntity> ents;
    for (int dim = 0; dim < 4; ++dim) {
      cur_.check_count(n[dim], bin() ? 36 : 8, "entity");
      for (std::uint64_t i = 0; i < n[dim]; ++i) {
        MshEntity e;
        e.dim = dim;
        e.tag = ival("entity tag");
        read_entity_body(dim, model_->version_minor == 0, e.box.data(), e.physicals, e.boundary);
        ents.push_back(std::move(e));
      }
    }
    end_section("Entities");
    add(MshSection::Entities, model_->entities, std::move(ents));
  }

  void read_partitioned() {
    MshPartitioned p;
    p.npartitions = static_cast<std::size_t>(count("partition count"));
    const std::uint64_t ng = count("ghost entity count");
    cur_.check_count(ng, bin() ? 8 : 4, "ghost entity");
    for (std::uint64_t i = 0; i < ng; ++i) {
      const int t = ival("ghost entity tag");
      const int part = ival("ghost partition");
      p.ghosts.push_back({t, part});
    }
    std::uint64_t n[4];
    for (auto& c : n) c = count("partitioned entity count");
    for (int dim = 0; dim < 4; ++dim) {
      cur_.check_count(n[dim], bin() ? 44 : 10, "partitioned entity");
      for (std::uint64_t i = 0; i < n[dim]; ++i) {
        MshPartitionedEntity e;
        e.dim = dim;
        e.tag = ival("entity tag");
        e.parent_dim = ival("parent dimension");
        e.parent_tag = ival("parent tag");
        read_int_list(e.partitions, "partition");
        read_entity_body(dim, model_->version_minor == 0, e.box.data(), e.physicals, e.boundary);
        p.entities.push_back(std::move(e));
      }
    }
    end_section("PartitionedEntities");
    add(MshSection::PartitionedEntities, model_->partitioned, std::move(p));
  }

  // One node's coordinates, recorded with their span.
  void read_xyz() {
    Eigen::Vector3d p;
    if (!bin()) cur_.skip_ws();
    const long line = cur_.line();
    std::size_t start;
    if (bin()) {
      start = cur_.pos();
      p.x() = cur_.bin_f64("node coordinates");
      p.y() = cur_.bin_f64("node coordinates");
      p.z() = cur_.bin_f64("node coordinates");
    } else {
      start = cur_.pos();
      p.x() = cur_.read_double("x coordinate");
      p.y() = cur_.read_double("y coordinate");
      p.z() = cur_.read_double("z coordinate");
    }
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      cur_.fail_at(start, line, "non-finite node coordinate");
    points_.push_back(p);
    spans_.push_back({start, cur_.pos() - start});
  }

  void read_nodes4() {
    const bool v41 = model_->version_minor >= 1;
    const std::uint64_t nblocks = count("node block count");
    const std::uint64_t nnodes = count("node count");
    if (v41) {
      count("min node tag");
      count("max node tag");
    }
    cur_.check_count(nblocks, bin() ? 20 : 8, "node block");
    cur_.check_count(nnodes, bin() ? 28 : 7, "node");
    reserve_nodes(static_cast<std::size_t>(nnodes));
    std::vector<MshNodeBlock> blocks;
    blocks.reserve(static_cast<std::size_t>(nblocks));
    std::uint64_t total = 0;
    for (std::uint64_t b = 0; b < nblocks; ++b) {
      MshNodeBlock blk;
      const auto [at, line] = mark();
      if (v41) {
        blk.dim = ival("entity dimension");
        blk.tag = ival("entity tag");
      } else {
        blk.tag = ival("entity tag");
        blk.dim = ival("entity dimension");
      }
      const int param = ival("parametric flag");
      const std::uint64_t n = count("node count of the block");
      if (blk.dim < 0 || blk.dim > 3) cur_.fail_at(at, line, "entity dimension must be 0..3, not " + std::to_string(blk.dim));
      if (param != 0 && param != 1) cur_.fail_at(at, line, "parametric flag must be 0 or 1, not " + std::to_string(param));
      blk.parametric = param == 1;
      blk.nparam = blk.parametric ? blk.dim : 0;
      cur_.check_count(n, bin() ? 24 + tag_width() : 7, "node");
      total += n;
      if (total > nnodes) cur_.fail_at(at, line, "node blocks hold more nodes than the declared " + std::to_string(nnodes));
      blk.first = points_.size();
      reserve_huge(blk.tags, static_cast<std::size_t>(n));
      blk.tags.resize(static_cast<std::size_t>(n));
      blk.params.reserve(static_cast<std::size_t>(n) * blk.nparam);
      if (v41) {
        if (!bin_tags(blk.tags.data(), blk.tags.size(), "node tag"))
          for (auto& t : blk.tags) t = tag("node tag");
        if (blk.nparam > 0 || !bin_xyz_block(static_cast<std::size_t>(n)))
          for (std::uint64_t i = 0; i < n; ++i) {
            read_xyz();
            for (int k = 0; k < blk.nparam; ++k) blk.params.push_back(dval("parametric coordinate"));
          }
      } else {
        for (std::uint64_t i = 0; i < n; ++i) {
          blk.tags[i] = tag("node tag");
          read_xyz();
          for (int k = 0; k < blk.nparam; ++k) blk.params.push_back(dval("parametric coordinate"));
        }
      }
      blocks.push_back(std::move(blk));
    }
    if (total != nnodes) cur_.fail("declared " + std::to_string(nnodes) + " nodes, the blocks hold " + std::to_string(total));
    add(MshSection::Nodes, model_->nodes, std::move(blocks));
    ensure_lookup();
    end_section("Nodes");
  }

  // Room for n more nodes, in memory advised to use huge pages.
  void reserve_nodes(std::size_t n) {
    reserve_huge(points_, points_.size() + n);
    reserve_huge(spans_, points_.capacity());
  }

  // Binary: `n` node or element tags into out[0..n), when the file holds
  // them all (else false, nothing read, for the value-by-value path and its
  // exact error). 4-byte tags are checked non-negative, as bin_size does.
  bool bin_tags(std::uint64_t* out, std::size_t n, const char* what) {
    const std::size_t w = static_cast<std::size_t>(tag_width());
    if (!bin() || n > cur_.remaining() / w) return false;
    const std::size_t base = cur_.pos();
    const char* p = cur_.take(n * w, what);
    if (n == 0) return true;  // out may be null
    if (w == 8) {
      std::memcpy(out, p, n * 8);
      if (swap_)
        for (std::size_t i = 0; i < n; ++i) out[i] = MshCursor::swap64(out[i]);
      return true;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t v = cur_.load_i32(p + 4 * i);
      if (v < 0) cur_.fail_at(base + 4 * i, cur_.line(), std::string(what) + " is negative: " + std::to_string(v));
      out[i] = static_cast<std::uint64_t>(v);
    }
    return true;
  }

  // Binary: the coordinates of `n` nodes stored back to back (24 bytes each),
  // appended to points_ and spans_ in one copy, when the file holds them all
  // (else false and nothing read).
  bool bin_xyz_block(std::size_t n) {
    static_assert(sizeof(Eigen::Vector3d) == 24, "Vector3d is three packed doubles");
    if (!bin() || n > cur_.remaining() / 24) return false;
    if (n == 0) return true;
    const std::size_t base = cur_.pos();
    const char* p = cur_.take(n * 24, "node coordinates");
    const std::size_t first = points_.size();
    points_.resize(first + n);
    double* xyz = points_[first].data();
    std::memcpy(xyz, p, n * 24);
    if (swap_)
      for (std::size_t i = 0; i < 3 * n; ++i) xyz[i] = cur_.load_f64(p + 8 * i);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(xyz[3 * i]) || !std::isfinite(xyz[3 * i + 1]) || !std::isfinite(xyz[3 * i + 2]))
        cur_.fail_at(base + 24 * i, cur_.line(), "non-finite node coordinate");
      spans_.push_back({base + 24 * i, 24});
    }
    return true;
  }

  void read_nodes22(bool parametric) {
    const std::uint64_t n = cur_.read_size("node count");
    if (bin()) cur_.skip_line_end();
    cur_.check_count(n, bin() ? 28 : 8, "node");
    reserve_nodes(static_cast<std::size_t>(n));
    std::vector<MshNodeBlock> blocks;
    if (!parametric) {
      blocks.emplace_back();
      blocks.back().first = points_.size();
      reserve_huge(blocks.back().tags, static_cast<std::size_t>(n));
    }
    const bool records = !parametric && bin() && n <= cur_.remaining() / 28;
    if (records) bin_nodes22(blocks.back().tags, static_cast<std::size_t>(n));
    for (std::uint64_t i = 0; i < (records ? 0 : n); ++i) {
      const std::uint64_t t = tag("node tag");
      read_xyz();
      if (parametric) {
        const auto [at, line] = mark();
        const int dim = ival("node entity dimension");
        const int etag = ival("node entity tag");
        if (dim < 0 || dim > 3) cur_.fail_at(at, line, "entity dimension must be 0..3, not " + std::to_string(dim));
        if (blocks.empty() || blocks.back().dim != dim || blocks.back().tag != etag) {
          MshNodeBlock blk;
          blk.dim = dim;
          blk.tag = etag;
          blk.parametric = true;
          blk.nparam = (dim == 1 || dim == 2) ? dim : 0;
          blk.first = points_.size() - 1;
          blocks.push_back(std::move(blk));
        }
        for (int k = 0; k < blocks.back().nparam; ++k) blocks.back().params.push_back(dval("parametric coordinate"));
      }
      blocks.back().tags.push_back(t);
    }
    if (parametric) model_->parametric_nodes_22 = true;
    add(MshSection::Nodes, model_->nodes, std::move(blocks));
    ensure_lookup();
    end_section(parametric ? "ParametricNodes" : "Nodes");
  }

  // Binary 2.2 $Nodes: n records of int tag and three doubles (28 bytes),
  // all in the file; the same checks as tag() and read_xyz().
  void bin_nodes22(std::vector<std::uint64_t>& tags, std::size_t n) {
    const std::size_t base = cur_.pos();
    const char* p = cur_.take(n * 28, "node tag");
    for (std::size_t i = 0; i < n; ++i, p += 28) {
      const std::int32_t t = cur_.load_i32(p);
      if (t < 0) cur_.fail_at(base + 28 * i, cur_.line(), "node tag is negative: " + std::to_string(t));
      const Eigen::Vector3d xyz(cur_.load_f64(p + 4), cur_.load_f64(p + 12), cur_.load_f64(p + 20));
      if (!xyz.allFinite()) cur_.fail_at(base + 28 * i + 4, cur_.line(), "non-finite node coordinate");
      tags.push_back(static_cast<std::uint64_t>(t));
      points_.push_back(xyz);
      spans_.push_back({base + 28 * i + 4, 24});
    }
  }

  void ensure_lookup() {
    if (lookup_.size() == points_.size()) return;
    if (std::uint64_t dup = lookup_.build(model_->nodes))
      cur_.fail_at(section_pos_, section_line_, "duplicate node tag " + std::to_string(dup) + " in this $Nodes section or an earlier one");
  }

  // Checks the nodes of the element just read (when the nodes are known).
  void check_nodes(const std::uint64_t* nodes, int nn, std::uint64_t etag, std::size_t at, long line) {
    if (lookup_.size() == 0) return;
    for (int k = 0; k < nn; ++k)
      if (lookup_.find(nodes[k]) < 0)
        cur_.fail_at(at, line, "element " + std::to_string(etag) + " refers to node tag " + std::to_string(nodes[k]) +
                                   " that does not exist");
  }

  int checked_type(int type, std::size_t at, long line) {
    const int nn = msh_type_nodes(type);
    if (nn < 0 && cur_.binary() && msh_type_nodes(static_cast<int>(MshCursor::swap32(static_cast<std::uint32_t>(type)))) > 0)
      cur_.fail_at(at, line, "the file's byte order does not match its endianness flag: element type " +
                                 std::to_string(type) + " is unknown, and read in the other byte order it is " +
                                 std::to_string(MshCursor::swap32(static_cast<std::uint32_t>(type))));
    if (nn < 0) cur_.fail_at(at, line, "unknown element type " + std::to_string(type));
    return nn;
  }

  void read_elements4() {
    ensure_lookup();
    const bool v41 = model_->version_minor >= 1;
    const std::uint64_t nblocks = count("element block count");
    const std::uint64_t nelems = count("element count");
    if (v41) {
      count("min element tag");
      count("max element tag");
    }
    cur_.check_count(nblocks, bin() ? 20 : 8, "element block");
    cur_.check_count(nelems, bin() ? 2 * tag_width() : 4, "element");
    std::vector<MshElementBlock> blocks;
    blocks.reserve(static_cast<std::size_t>(nblocks));
    std::uint64_t total = 0;
    for (std::uint64_t b = 0; b < nblocks; ++b) {
      MshElementBlock blk;
      const auto [at, line] = mark();
      if (v41) {
        blk.dim = ival("entity dimension");
        blk.entity_tag = ival("entity tag");
      } else {
        blk.entity_tag = ival("entity tag");
        blk.dim = ival("entity dimension");
      }
      blk.type = ival("element type");
      const std::uint64_t n = count("element count of the block");
      blk.nnodes = checked_type(blk.type, at, line);
      const int nn = blk.nnodes;
      cur_.check_count(n, bin() ? static_cast<std::size_t>(tag_width()) * (nn + 1) : 2 * (nn + 1), "element");
      total += n;
      if (total > nelems) cur_.fail_at(at, line, "element blocks hold more elements than the declared " + std::to_string(nelems));
      const bool in_source = bin_elements4(blk, static_cast<std::size_t>(n), line);
      if (!in_source) {
        blk.tags.resize(static_cast<std::size_t>(n));
        blk.nodes.resize(static_cast<std::size_t>(n) * nn);
      }
      std::uint64_t* nodes = blk.nodes.data();
      for (std::uint64_t i = 0; i < (in_source ? 0 : n); ++i, nodes += nn) {
        const auto [eat, eline] = mark();
        blk.tags[i] = tag("element tag");
        for (int k = 0; k < nn; ++k) nodes[k] = tag("element node tag");
        check_nodes(nodes, nn, blk.tags[i], eat, eline);
      }
      block_pos_.push_back({at, line});
      blocks.push_back(std::move(blk));
    }
    if (total != nelems) cur_.fail("declared " + std::to_string(nelems) + " elements, the blocks hold " + std::to_string(total));
    end_section("Elements");
    add(MshSection::Elements, model_->elements, std::move(blocks));
  }

  // Binary 4.x: checks the block's n records (tag, then nnodes node tags)
  // and leaves them in the file (blk.in_source, see MshElementBlock), when
  // the file holds them all (else false and nothing read). The checks are
  // those of the value-by-value path, in the same order: each 4-byte tag
  // non-negative, then the element's nodes known.
  bool bin_elements4(MshElementBlock& blk, std::size_t n, long line) {
    const int nn = blk.nnodes;
    const std::size_t w = static_cast<std::size_t>(tag_width());
    const std::size_t rec = w * static_cast<std::size_t>(nn + 1);
    if (!bin() || n > cur_.remaining() / rec) return false;
    blk.in_source = true;
    blk.count = n;
    blk.source_at = cur_.pos();
    blk.source_width = static_cast<int>(w);
    blk.source_swap = swap_;
    const char* p = cur_.take(n * rec, "element tag");
    std::vector<std::uint64_t> r(static_cast<std::size_t>(nn) + 1);
    for (std::size_t e = 0; e < n; ++e, p += rec) {
      const std::size_t at = blk.source_at + e * rec;
      if (w == 4)
        for (int k = 0; k <= nn; ++k) {
          const std::int32_t i = cur_.load_i32(p + 4 * k);
          if (i < 0)
            cur_.fail_at(at + 4 * k, line, std::string(k == 0 ? "element tag" : "element node tag") +
                                               " is negative: " + std::to_string(i));
        }
      if (lookup_.size() == 0) continue;
      msh_source_record(blk, bytes_.data(), e, r.data());
      check_nodes(r.data() + 1, nn, r[0], at, line);
    }
    return true;
  }

  void read_elements22() {
    ensure_lookup();
    const std::uint64_t n = cur_.read_size("element count");
    if (bin()) cur_.skip_line_end();
    cur_.check_count(n, bin() ? 12 : 8, "element");
    std::vector<MshElementBlock> blocks;
    std::uint64_t done = 0;
    while (done < n) {
      const auto [at, line] = mark();
      std::uint64_t follow = 1;
      int type = 0, ntags = 0;
      std::uint64_t etag = 0;
      if (bin()) {
        type = cur_.bin_i32("element type");
        follow = static_cast<std::uint64_t>(cur_.bin_size(4, "element count of the group"));
        ntags = cur_.bin_i32("element tag count");
      } else {
        etag = cur_.read_size("element tag");
        type = cur_.read_i32("element type");
        ntags = cur_.read_i32("element tag count");
      }
      const int nn = checked_type(type, at, line);
      if (ntags < 0) cur_.fail_at(at, line, "negative tag count");
      if (follow > n - done) cur_.fail_at(at, line, "element group holds more elements than the declared " + std::to_string(n));
      cur_.check_count(follow, bin() ? 4 * (1 + static_cast<std::size_t>(ntags) + nn) : 2 * (nn + 1), "element");
      if (blocks.empty() || blocks.back().type != type || blocks.back().ntags != ntags) {
        MshElementBlock blk;
        blk.type = type;
        blk.dim = msh_type_dim(type);
        blk.nnodes = nn;
        blk.ntags = ntags;
        block_pos_.push_back({at, line});
        blocks.push_back(std::move(blk));
      }
      MshElementBlock& blk = blocks.back();
      if (bin() && follow <= cur_.remaining() / (4 * (1 + static_cast<std::size_t>(ntags) + nn))) {
        bin_group22(blk, static_cast<std::size_t>(follow), line);
        done += follow;
        continue;
      }
      for (std::uint64_t i = 0; i < follow; ++i) {
        const auto [eat, eline] = mark();
        if (bin()) etag = cur_.bin_size(4, "element tag");
        else if (i > 0) etag = cur_.read_size("element tag");
        blk.tags.push_back(etag);
        for (int k = 0; k < ntags; ++k) blk.etags.push_back(ival("element tag"));
        const std::size_t off = blk.nodes.size();
        for (int k = 0; k < nn; ++k) blk.nodes.push_back(tag("element node tag"));
        check_nodes(blk.nodes.data() + off, nn, etag, bin() ? eat : at, eline);
      }
      done += follow;
    }
    end_section("Elements");
    add(MshSection::Elements, model_->elements, std::move(blocks));
  }

  // Binary 2.2: a group of n element records (tag, ntags tags, nnodes node
  // tags, 4-byte ints), all in the file, appended to blk with the checks of
  // the value-by-value path in its order (tag and node tags non-negative,
  // then the nodes known).
  void bin_group22(MshElementBlock& blk, std::size_t n, long line) {
    const std::size_t nt = static_cast<std::size_t>(blk.ntags), nn = static_cast<std::size_t>(blk.nnodes);
    const std::size_t rec = 4 * (1 + nt + nn);
    const std::size_t base = cur_.pos();
    const char* p = cur_.take(n * rec, "element tag");
    const std::size_t t0 = blk.tags.size();
    grow(blk.tags, t0 + n);
    grow(blk.etags, blk.etags.size() + n * nt);
    grow(blk.nodes, blk.nodes.size() + n * nn);
    for (std::size_t e = 0; e < n; ++e, p += rec) {
      const std::size_t at = base + e * rec;
      auto u = [&](std::size_t k, const char* what) {
        const std::int32_t v = cur_.load_i32(p + 4 * k);
        if (v < 0) cur_.fail_at(at + 4 * k, line, std::string(what) + " is negative: " + std::to_string(v));
        return static_cast<std::uint64_t>(v);
      };
      const std::uint64_t etag = u(0, "element tag");
      blk.tags.push_back(etag);
      for (std::size_t k = 0; k < nt; ++k) blk.etags.push_back(cur_.load_i32(p + 4 * (1 + k)));
      const std::size_t off = blk.nodes.size();
      for (std::size_t k = 0; k < nn; ++k) blk.nodes.push_back(u(1 + nt + k, "element node tag"));
      check_nodes(blk.nodes.data() + off, static_cast<int>(nn), etag, at, line);
    }
  }

  // Capacity for n items, growing geometrically (many small groups stay
  // amortized O(1) each), in memory advised to use huge pages.
  template <class V>
  static void grow(V& v, std::size_t n) {
    if (n > v.capacity()) reserve_huge(v, std::max(n, 2 * v.capacity()));
  }

  void read_periodic() {
    // 2.2 and 4.0 write this section as text even in binary files.
    const bool text = !bin() || !v4() || model_->version_minor == 0;
    auto cnt = [&](const char* what) { return text ? cur_.read_size(what) : cur_.bin_u64(what); };
    auto i32 = [&](const char* what) { return text ? cur_.read_i32(what) : cur_.bin_i32(what); };
    auto ntag = [&](const char* what) { return text ? cur_.read_size(what) : cur_.bin_u64(what); };
    auto dbl = [&](const char* what) { return text ? cur_.read_double(what) : cur_.bin_f64(what); };
    const std::uint64_t nlinks = cnt("periodic link count");
    cur_.check_count(nlinks, text ? 6 : 28, "periodic link");
    std::vector<MshPeriodicLink> links;
    for (std::uint64_t i = 0; i < nlinks; ++i) {
      MshPeriodicLink l;
      l.dim = i32("periodic entity dimension");
      l.tag = i32("periodic entity tag");
      l.master = i32("periodic master tag");
      if (text && model_->version_minor != 1) {
        // optional "Affine v1 ... v16" line
        cur_.skip_ws();
        const auto [at, line] = mark();
        if (cur_.read_token() == "Affine") {
          for (int k = 0; k < 16; ++k) l.affine.push_back(cur_.read_double("affine transform"));
        } else {
          cur_.seek(at, line);
        }
      } else {
        const std::uint64_t na = cnt("affine value count");
        cur_.check_count(na, text ? 2 : 8, "affine value");
        for (std::uint64_t k = 0; k < na; ++k) l.affine.push_back(dbl("affine transform"));
      }
      const std::uint64_t nn = cnt("periodic node count");
      cur_.check_count(nn, text ? 4 : 16, "periodic node pair");
      l.nodes.resize(static_cast<std::size_t>(nn));
      for (auto& p : l.nodes) {
        p[0] = ntag("periodic node tag");
        p[1] = ntag("periodic master node tag");
      }
      links.push_back(std::move(l));
    }
    end_section("Periodic");
    add(MshSection::Periodic, model_->periodic, std::move(links));
  }

  void read_ghosts() {
    const std::uint64_t n = count("ghost element count");
    cur_.check_count(n, bin() ? 20 : 6, "ghost element");
    std::vector<MshGhostElement> ghosts(static_cast<std::size_t>(n));
    for (auto& g : ghosts) {
      g.tag = tag("ghost element tag");
      g.partition = ival("ghost partition");
      read_int_list(g.ghost_partitions, "ghost partition");
    }
    end_section("GhostElements");
    add(MshSection::GhostElements, model_->ghosts, std::move(ghosts));
  }

  void read_data(const std::string& kind) {
    MshData d;
    d.kind = kind;
    const long long nstr = cur_.read_int("string tag count");
    cur_.check_count(nstr < 0 ? 0 : static_cast<std::uint64_t>(nstr), 2, "string tag");
    for (long long i = 0; i < nstr; ++i) {
      cur_.skip_ws();
      d.string_tags.emplace_back(cur_.read_line());
    }
    const long long nreal = cur_.read_int("real tag count");
    cur_.check_count(nreal < 0 ? 0 : static_cast<std::uint64_t>(nreal), 2, "real tag");
    for (long long i = 0; i < nreal; ++i) {
      cur_.read_double("real tag");  // validates
      // keep the text as written
      std::size_t end = cur_.pos(), start = end;
      while (start > 0 && !std::isspace(static_cast<unsigned char>(cur_.data()[start - 1]))) --start;
      d.real_tags.emplace_back(cur_.data() + start, end - start);
    }
    const long long nint = cur_.read_int("integer tag count");
    cur_.check_count(nint < 0 ? 0 : static_cast<std::uint64_t>(nint), 2, "integer tag");
    for (long long i = 0; i < nint; ++i) d.int_tags.push_back(cur_.read_int("integer tag"));
    if (d.int_tags.size() < 3) cur_.fail(kind + " needs at least 3 integer tags (step, components, count)");
    if (d.int_tags[1] < 1 || d.int_tags[1] > 1000) cur_.fail("bad component count " + std::to_string(d.int_tags[1]));
    if (d.int_tags[2] < 0) cur_.fail("negative " + kind + " entry count");
    d.ncomp = static_cast<int>(d.int_tags[1]);
    const std::uint64_t n = static_cast<std::uint64_t>(d.int_tags[2]);
    const bool enode = kind == "ElementNodeData";
    if (bin()) cur_.skip_line_end();
    cur_.check_count(n, bin() ? 4 + 8 * d.ncomp : 2 * (1 + d.ncomp), "data entry");
    d.tags.resize(static_cast<std::size_t>(n));
    d.values.reserve(static_cast<std::size_t>(n) * d.ncomp);
    for (std::uint64_t i = 0; i < n; ++i) {
      d.tags[i] = bin() ? cur_.bin_size(4, "data tag") : cur_.read_size("data tag");
      int per = 1;
      if (enode) {
        const auto [at, line] = mark();
        per = ival("nodes per element");
        if (per < 1 || per > 1000) cur_.fail_at(at, line, "bad nodes-per-element count " + std::to_string(per));
        d.nper.push_back(per);
      }
      const std::uint64_t nv = static_cast<std::uint64_t>(per) * d.ncomp;
      cur_.check_count(nv, bin() ? 8 : 2, "data value");
      for (std::uint64_t k = 0; k < nv; ++k) d.values.push_back(dval("data value"));
    }
    end_section(kind);
    add(MshSection::Data, model_->data, std::move(d));
  }

  void read_raw(const std::string& name) {
    const std::string end = "$End" + name;
    const std::size_t body = cur_.pos();
    std::size_t at = body;
    while (true) {
      at = bytes_.find(end, at);
      if (at == std::string::npos)
        cur_.fail_at(section_pos_, section_line_, "section $" + shown(name) + " has no $End" + shown(name));
      const bool line_start = at == body || bytes_[at - 1] == '\n';
      const std::size_t after = at + end.size();
      const bool line_end = after == bytes_.size() || bytes_[after] == '\n' || bytes_[after] == '\r' ||
                            bytes_[after] == ' ';
      if (line_start && line_end) break;
      at = after;
    }
    MshRaw r;
    r.name = name;
    r.body = bytes_.substr(body, at - body);
    // advance the cursor (counting lines) to the end marker, then past it
    const long lines = static_cast<long>(std::count(bytes_.begin() + static_cast<long>(body),
                                                    bytes_.begin() + static_cast<long>(at), '\n'));
    cur_.seek(at, cur_.line() + lines);
    cur_.expect(end);
    add(MshSection::Raw, model_->raw, std::move(r));
  }

  // The mesh: the hexes and boundary quads of every element block with their
  // regions, the nodes of other 3D elements locked, and the source kept for
  // lossless writing.
  HexMesh assemble() {
    ensure_lookup();
    HexMesh mesh;
    reserve_cells(mesh);
    std::vector<std::uint8_t> locked(points_.size(), 0);
    bool any_locked = false;
    FirstLine first_line(*model_);  // 2.2 repeats an element once per physical group
    const PartitionParents parent = partition_parents();
    std::size_t bi = 0;
    for (const auto& sec : model_->elements)
      for (const auto& blk : sec)
        if (add_block(blk, block_pos_[bi++], parent, first_line, locked, mesh)) any_locked = true;
    if (any_locked) mesh.locked = std::move(locked);
    std::shared_ptr<SourceFile> src = make_source();
    mesh.points = std::move(points_);
    mesh.source = std::move(src);
    return mesh;
  }

  void reserve_cells(HexMesh& mesh) const {
    std::size_t nhex = 0, nquad = 0;
    for (const auto& sec : model_->elements)
      for (const auto& blk : sec) {
        if (blk.type == 5) nhex += blk.size();
        if (blk.type == 3) nquad += blk.size();
      }
    reserve_huge(mesh.hexes, nhex);
    reserve_huge(mesh.hex_tags, nhex);
    reserve_huge(mesh.quads, nquad);
    reserve_huge(mesh.quad_tags, nquad);
  }

  // (dim, tag) of a partitioned entity -> (dim, tag) of its parent.
  using PartitionParents = std::map<std::pair<int, int>, std::pair<int, int>>;
  PartitionParents partition_parents() const {
    PartitionParents parent;
    for (const auto& p : model_->partitioned)
      for (const auto& e : p.entities) parent[{e.dim, e.tag}] = {e.parent_dim, e.parent_tag};
    return parent;
  }

  // One element block into `mesh` (hexes and quads) or `locked` (nodes of
  // other 3D elements); true when it locked any node. `pos` is where the
  // block is in the file, for messages.
  // Partitioned 4.x meshes: a hex's region is the model volume its
  // partitioned entity came from, so partitions add no region interfaces;
  // quads on partition interfaces (parent a volume) are not boundary quads.
  bool add_block(const MshElementBlock& blk, std::pair<std::size_t, long> pos, const PartitionParents& parent,
                 FirstLine& first_line, std::vector<std::uint8_t>& locked, HexMesh& mesh) {
    const auto [at, line] = pos;
    const int nn = blk.nnodes;
    // the type decides, not the block's declared dimension
    const bool hex = blk.type == 5, quad = blk.type == 3, other3d = msh_type_dim(blk.type) == 3 && !hex;
    if (!hex && !quad && !other3d) return false;
    int block_region = blk.entity_tag;
    auto pit = parent.find({msh_type_dim(blk.type), blk.entity_tag});
    if (pit != parent.end()) {
      if (quad && pit->second.first == 3) return false;
      if (pit->second.first == msh_type_dim(blk.type)) block_region = pit->second.second;
    }
    bool any_locked = false;
    std::vector<std::uint64_t> rec(blk.in_source ? static_cast<std::size_t>(nn) + 1 : 0);
    for (std::size_t e = 0; e < blk.size(); ++e) {
      int idx[8];
      const std::uint64_t* nodes;
      std::uint64_t etag;
      if (blk.in_source) {
        msh_source_record(blk, bytes_.data(), e, rec.data());
        etag = rec[0];
        nodes = rec.data() + 1;
      } else {
        etag = blk.tags[e];
        nodes = blk.nodes.data() + e * nn;
      }
      for (int k = 0; k < nn; ++k) {
        const int v = lookup_.find(nodes[k]);
        if (v < 0)
          cur_.fail_at(at, line, "element " + std::to_string(etag) + " refers to node tag " +
                                     std::to_string(nodes[k]) + " that does not exist");
        if (other3d) {
          locked[v] = 1;
          any_locked = true;
        } else {
          idx[k] = v;
        }
      }
      if (other3d) continue;
      int region = block_region;
      if (!v4()) {
        if (!first_line.take(etag, hex)) continue;
        region = blk.ntags > 0 ? blk.etags[e * blk.ntags] : 0;
      }
      if (hex) {
        mesh.hexes.push_back({idx[0], idx[1], idx[2], idx[3], idx[4], idx[5], idx[6], idx[7]});
        mesh.hex_tags.push_back(region);
      } else {
        mesh.quads.push_back({idx[0], idx[1], idx[2], idx[3]});
        mesh.quad_tags.push_back(region);
      }
    }
    return any_locked;
  }

  // The source for lossless writing: the bytes (taken over when owned), the
  // model, the coordinate spans and the positions as read.
  std::shared_ptr<SourceFile> make_source() {
    auto src = std::make_shared<SourceFile>();
    src->path = name_;
    src->format = Format::Msh;
    if (owned_) {
      src->bytes = std::move(*owned_);  // the last use of bytes_
    } else {
      reserve_huge(src->bytes, bytes_.size());
      src->bytes.assign(bytes_);
    }
    src->binary = model_->binary;
    src->big_endian = big_endian_;
    src->msh_version_major = model_->version_major;
    src->msh_version_minor = model_->version_minor;
    src->coord_spans = std::move(spans_);
    reserve_huge(src->points, points_.size());
    src->points.assign(points_.begin(), points_.end());
    src->model = model_;
    for (const auto& sec : model_->elements)
      for (const auto& blk : sec)
        if (blk.type != 5 && blk.type != 3) note_other_element(*src, msh_kind(blk.type), blk.size());
    return src;
  }

  const std::string& bytes_;
  std::string* owned_;
  std::string name_;
  MshCursor cur_;
  std::shared_ptr<MshModel> model_;
  bool swap_ = false;
  bool big_endian_ = false;
  std::size_t section_pos_ = 0;
  long section_line_ = 1;
  std::vector<Eigen::Vector3d> points_;
  std::vector<CoordSpan> spans_;
  MshNodeIndex lookup_;
  std::vector<std::pair<std::size_t, long>> block_pos_;
};

}  // namespace

HexMesh read_msh(const std::string& bytes, const std::string& name) {
  Reader reader(bytes, name);
  return reader.run();
}

HexMesh read_msh(std::string&& bytes, const std::string& name) {
  Reader reader(bytes, name, &bytes);
  return reader.run();
}

}  // namespace hexframe
