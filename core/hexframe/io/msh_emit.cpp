#include "hexframe/io/msh_emit.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "hexframe/util/assert.h"
#include "hexframe/util/error.h"
#include "hexframe/util/huge_pages.h"

namespace hexframe {

namespace {

// Output buffer with text tokens (space separated) and native binary values.
class Out {
 public:
  explicit Out(bool binary) : bin(binary) {}

  std::string s;
  bool bin;
  std::uint64_t tag_limit = UINT64_MAX;  // INT32_MAX for 2.2 and 4.0

  // text tokens, in any mode
  void t_int(long long v) {
    sep();
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  void t_u64(std::uint64_t v) {
    sep();
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  void t_dbl(double v) {
    sep();
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  void t_str(const std::string& v) {
    sep();
    s += v;
  }
  void eol() {
    s += '\n';
    first_ = true;
  }

  // mode-dependent values
  void cnt(std::uint64_t v) { bin ? raw(&v, 8) : t_u64(v); }
  void i32(int v) { bin ? raw(&v, 4) : t_int(v); }
  void tag(std::uint64_t v, int width) {
    if (v > tag_limit)
      throw Error("write_msh: tag " + std::to_string(v) + " does not fit the 32-bit tags of MSH 2.2 and 4.0");
    if (!bin) return t_u64(v);
    if (width == 8) return raw(&v, 8);
    const std::int32_t w = static_cast<std::int32_t>(v);
    raw(&w, 4);
  }
  void dbl(double v) { bin ? raw(&v, 8) : t_dbl(v); }
  void rec() {
    if (!bin) eol();
  }

  void open(const std::string& name) {
    s += '$';
    s += name;
    s += '\n';
    first_ = true;
  }
  // Closes a section whose body was written in the file's mode.
  void close(const std::string& name) {
    if (bin) s += '\n';
    close_text(name);
  }
  // Closes a section whose body is always text.
  void close_text(const std::string& name) {
    s += "$End";
    s += name;
    s += '\n';
    first_ = true;
  }

  void raw(const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); }

 private:
  void sep() {
    if (!first_) s += ' ';
    first_ = false;
  }
  bool first_ = true;
};

void emit_format(Out& o, int version) {
  o.open("MeshFormat");
  o.s += version == 41 ? "4.1" : version == 40 ? "4" : "2.2";
  o.s += o.bin ? " 1 8\n" : " 0 8\n";
  if (o.bin) {
    const int one = 1;
    o.raw(&one, 4);
    o.s += '\n';
  }
  o.close_text("MeshFormat");
}

void emit_physical_names(Out& o, const std::vector<MshModel::PhysicalName>& names) {
  o.open("PhysicalNames");
  o.t_u64(names.size());
  o.eol();
  for (const auto& n : names) {
    o.t_int(n.dim);
    o.t_int(n.tag);
    o.t_str(n.name);
    o.eol();
  }
  o.close_text("PhysicalNames");
}

void emit_ints(Out& o, const std::vector<int>& v) {
  o.cnt(v.size());
  for (int x : v) o.i32(x);
}

void emit_box(Out& o, int dim, const std::array<double, 6>& box, int version) {
  const int n = (dim == 0 && version == 41) ? 3 : 6;
  for (int k = 0; k < n; ++k) o.dbl(box[k]);
}

// 4.0 points carry a box; a 4.1 point is its position: make either from the other.
std::array<double, 6> point_box(const std::array<double, 6>& b, int dim, int src_version_minor) {
  if (dim != 0 || src_version_minor == 0) return b;
  return {b[0], b[1], b[2], b[0], b[1], b[2]};
}

void emit_entities(Out& o, const std::vector<MshEntity>& ents, int version, int src_minor) {
  o.open("Entities");
  std::size_t n[4] = {0, 0, 0, 0};
  for (const auto& e : ents) ++n[e.dim];
  for (auto c : n) o.cnt(c);
  o.rec();
  for (int dim = 0; dim < 4; ++dim)
    for (const auto& e : ents) {
      if (e.dim != dim) continue;
      o.i32(e.tag);
      emit_box(o, dim, point_box(e.box, dim, src_minor), version);
      emit_ints(o, e.physicals);
      if (dim > 0) emit_ints(o, e.boundary);
      o.rec();
    }
  o.close("Entities");
}

void emit_partitioned(Out& o, const MshPartitioned& p, int version, int src_minor) {
  o.open("PartitionedEntities");
  o.cnt(p.npartitions);
  o.rec();
  o.cnt(p.ghosts.size());
  for (const auto& g : p.ghosts) {
    o.i32(g[0]);
    o.i32(g[1]);
  }
  o.rec();
  std::size_t n[4] = {0, 0, 0, 0};
  for (const auto& e : p.entities) ++n[e.dim];
  for (auto c : n) o.cnt(c);
  o.rec();
  for (int dim = 0; dim < 4; ++dim)
    for (const auto& e : p.entities) {
      if (e.dim != dim) continue;
      o.i32(e.tag);
      o.i32(e.parent_dim);
      o.i32(e.parent_tag);
      emit_ints(o, e.partitions);
      emit_box(o, dim, point_box(e.box, dim, src_minor), version);
      emit_ints(o, e.physicals);
      if (dim > 0) emit_ints(o, e.boundary);
      o.rec();
    }
  o.close("PartitionedEntities");
}

int node_index(const MshNodeBlock& b, std::size_t i) {
  return b.index.empty() ? static_cast<int>(b.first + i) : b.index[i];
}

// The first line of a 4.x Nodes or Elements section: the number of blocks
// and of items and, in 4.1, the smallest and largest tag (0 0 when empty).
template <class Block>
void emit_section_counts(Out& o, const std::vector<Block>& blocks, int version) {
  std::uint64_t total = 0, lo = UINT64_MAX, hi = 0;
  for (const auto& b : blocks) {
    total += b.tags.size();
    for (auto t : b.tags) lo = std::min(lo, t), hi = std::max(hi, t);
  }
  if (total == 0) lo = 0;
  o.cnt(blocks.size());
  o.cnt(total);
  if (version == 41) {
    o.cnt(lo);
    o.cnt(hi);
  }
  o.rec();
}

// A 4.x block's entity: "dim tag" in 4.1, "tag dim" in 4.0.
void emit_block_entity(Out& o, int dim, int tag, int version) {
  o.i32(version == 41 ? dim : tag);
  o.i32(version == 41 ? tag : dim);
}

void emit_nodes4(Out& o, const std::vector<MshNodeBlock>& blocks, const std::vector<Eigen::Vector3d>& pts,
                 int version) {
  o.open("Nodes");
  emit_section_counts(o, blocks, version);
  const int tw = version == 41 ? 8 : 4;
  for (const auto& b : blocks) {
    emit_block_entity(o, b.dim, b.tag, version);
    // 4.x parametric nodes carry dim values; fewer (from 2.2) cannot be parametric here.
    const bool param = b.parametric && b.nparam == b.dim;
    o.i32(param ? 1 : 0);
    o.cnt(b.tags.size());
    o.rec();
    auto coords = [&](std::size_t i) {
      const Eigen::Vector3d& p = pts[node_index(b, i)];
      o.dbl(p.x());
      o.dbl(p.y());
      o.dbl(p.z());
      if (param)
        for (int k = 0; k < b.nparam; ++k) o.dbl(b.params[i * b.nparam + k]);
      o.rec();
    };
    if (version == 41) {
      for (auto t : b.tags) {
        o.tag(t, tw);
        o.rec();
      }
      for (std::size_t i = 0; i < b.tags.size(); ++i) coords(i);
    } else {
      for (std::size_t i = 0; i < b.tags.size(); ++i) {
        o.tag(b.tags[i], tw);
        coords(i);
      }
    }
  }
  o.close("Nodes");
}

void emit_elements4(Out& o, const std::vector<MshElementBlock>& blocks, int version) {
  o.open("Elements");
  emit_section_counts(o, blocks, version);
  const int tw = version == 41 ? 8 : 4;
  for (const auto& b : blocks) {
    emit_block_entity(o, b.dim, b.entity_tag, version);
    o.i32(b.type);
    o.cnt(b.tags.size());
    o.rec();
    for (std::size_t e = 0; e < b.tags.size(); ++e) {
      o.tag(b.tags[e], tw);
      for (int k = 0; k < b.nnodes; ++k) o.tag(b.nodes[e * b.nnodes + k], tw);
      o.rec();
    }
  }
  o.close("Elements");
}

void emit_periodic(Out& o, const std::vector<MshPeriodicLink>& links, int version) {
  o.open("Periodic");
  // 4.1 in the file's mode; 2.2 and 4.0 always text with an "Affine" line.
  const bool text = version != 41;
  Out t(false);
  t.tag_limit = o.tag_limit;
  Out& w = text ? t : o;
  w.cnt(links.size());
  w.rec();
  for (const auto& l : links) {
    w.i32(l.dim);
    w.i32(l.tag);
    w.i32(l.master);
    w.rec();
    if (text) {
      if (!l.affine.empty()) {
        w.t_str("Affine");
        for (double v : l.affine) w.t_dbl(v);
        w.eol();
      }
    } else {
      w.cnt(l.affine.size());
      for (double v : l.affine) w.dbl(v);
      w.rec();
    }
    w.cnt(l.nodes.size());
    w.rec();
    for (const auto& p : l.nodes) {
      w.tag(p[0], 8);
      w.tag(p[1], 8);
      w.rec();
    }
  }
  if (text) {
    o.s += t.s;
    o.close_text("Periodic");
  } else {
    o.close("Periodic");
  }
}

void emit_ghosts(Out& o, const std::vector<MshGhostElement>& ghosts, int version) {
  o.open("GhostElements");
  o.cnt(ghosts.size());
  o.rec();
  for (const auto& g : ghosts) {
    o.tag(g.tag, version == 41 ? 8 : 4);
    o.i32(g.partition);
    emit_ints(o, g.ghost_partitions);
    o.rec();
  }
  o.close("GhostElements");
}

void emit_data(Out& o, const MshData& d) {
  o.open(d.kind);
  o.t_u64(d.string_tags.size());
  o.eol();
  for (const auto& s : d.string_tags) {
    o.t_str(s);
    o.eol();
  }
  o.t_u64(d.real_tags.size());
  o.eol();
  for (const auto& s : d.real_tags) {
    o.t_str(s);
    o.eol();
  }
  o.t_u64(d.int_tags.size());
  o.eol();
  for (long long v : d.int_tags) {
    o.t_int(v);
    o.eol();
  }
  std::size_t at = 0;
  for (std::size_t i = 0; i < d.tags.size(); ++i) {
    o.tag(d.tags[i], 4);
    int per = 1;
    if (!d.nper.empty()) {
      per = d.nper[i];
      o.i32(per);
    }
    for (int k = 0; k < per * d.ncomp; ++k) o.dbl(d.values[at++]);
    o.rec();
  }
  o.close(d.kind);
}

// Whether a verbatim section still means the same in the output: its body is
// mode-dependent when it holds binary bytes, and $Parametrizations (a 4.1
// section whose numbers follow the file's mode) only fits 4.1 of the same mode.
bool raw_survives(const MshRaw& r, bool mode_changed, int version) {
  if (r.name == "Parametrizations") return !mode_changed && version == 41;
  if (!mode_changed) return true;
  for (unsigned char c : r.body)
    if (c < 9 || (c > 13 && c < 32) || c == 127) return false;
  return true;
}

void emit_raw(Out& o, const MshRaw& r) {
  o.open(r.name);
  o.s += r.body;
  o.close_text(r.name);
}

// ---- 2.2 output -------------------------------------------------------------

void emit_nodes22(Out& o, const std::vector<std::vector<MshNodeBlock>>& sections,
                  const std::vector<Eigen::Vector3d>& pts) {
  bool parametric = false;
  std::size_t total = 0;
  for (const auto& sec : sections)
    for (const auto& b : sec) {
      total += b.tags.size();
      if (b.parametric && b.dim >= 0) parametric = true;
    }
  const std::string name = parametric ? "ParametricNodes" : "Nodes";
  o.open(name);
  o.t_u64(total);
  o.eol();
  for (const auto& sec : sections)
    for (const auto& b : sec)
      for (std::size_t i = 0; i < b.tags.size(); ++i) {
        o.tag(b.tags[i], 4);
        const Eigen::Vector3d& p = pts[node_index(b, i)];
        o.dbl(p.x());
        o.dbl(p.y());
        o.dbl(p.z());
        if (parametric) {
          o.i32(std::max(b.dim, 0));
          o.i32(std::max(b.tag, 0));
          const int n22 = (b.dim == 1 || b.dim == 2) ? b.dim : 0;
          for (int k = 0; k < n22; ++k) o.dbl(b.parametric && b.nparam >= n22 ? b.params[i * b.nparam + k] : 0.0);
        }
        o.rec();
      }
  o.close(name);
}

// An element line of 2.2: type, tags, nodes. The tags are ntags ints at
// etags_at in Elements22::etags, which elements of one block and physical
// group share (no allocation per element).
struct Element22 {
  int type;
  std::uint64_t tag;
  std::size_t etags_at;
  int ntags;
  const std::uint64_t* nodes;
  int nnodes;
};

struct Elements22 {
  std::vector<Element22> elems;
  std::vector<int> etags;
};

void emit_elements22(Out& o, const Elements22& all) {
  const std::vector<Element22>& elems = all.elems;
  o.open("Elements");
  o.t_u64(elems.size());
  o.eol();
  if (!o.bin) {
    for (const auto& e : elems) {
      o.t_u64(e.tag);
      o.t_int(e.type);
      o.t_int(e.ntags);
      for (int k = 0; k < e.ntags; ++k) o.t_int(all.etags[e.etags_at + k]);
      for (int k = 0; k < e.nnodes; ++k) o.t_u64(e.nodes[k]);
      o.eol();
    }
  } else {
    std::size_t i = 0;
    while (i < elems.size()) {
      std::size_t j = i + 1;
      while (j < elems.size() && elems[j].type == elems[i].type && elems[j].ntags == elems[i].ntags) ++j;
      o.i32(elems[i].type);
      o.i32(static_cast<int>(j - i));
      o.i32(elems[i].ntags);
      for (std::size_t k = i; k < j; ++k) {
        o.tag(elems[k].tag, 4);
        for (int t = 0; t < elems[k].ntags; ++t) o.i32(all.etags[elems[k].etags_at + t]);
        for (int n = 0; n < elems[k].nnodes; ++n) o.tag(elems[k].nodes[n], 4);
      }
      i = j;
    }
  }
  o.close("Elements");
}

void elements22_from_v4(const MshModel& m, const std::vector<MshElementBlock>& blocks, Elements22& out) {
  // entity -> (physicals, elementary, partitions)
  struct Info {
    std::vector<int> phys;
    int elementary;
    std::vector<int> parts;
  };
  std::map<std::pair<int, int>, Info> info;
  for (const auto& sec : m.entities)
    for (const auto& e : sec) info[{e.dim, e.tag}] = {e.physicals, e.tag, {}};
  for (const auto& p : m.partitioned)
    for (const auto& e : p.entities) info[{e.dim, e.tag}] = {e.physicals, e.parent_tag, e.partitions};
  // ghost cells: 2.2 lists their other partitions as negative partition tags
  std::unordered_map<std::uint64_t, const std::vector<int>*> ghost_of;
  for (const auto& sec : m.ghosts)
    for (const auto& g : sec) ghost_of[g.tag] = &g.ghost_partitions;
  std::size_t n = out.elems.size();
  for (const auto& b : blocks) {
    auto it = info.find({b.dim, b.entity_tag});
    n += b.tags.size() * std::max<std::size_t>(1, it != info.end() ? it->second.phys.size() : 1);
  }
  reserve_huge(out.elems, n);
  for (const auto& b : blocks) {
    auto it = info.find({b.dim, b.entity_tag});
    Info inf = it != info.end() ? it->second : Info{{}, b.entity_tag, {}};
    std::vector<int> phys = inf.phys.empty() ? std::vector<int>{0} : inf.phys;
    for (int ph : phys) {
      std::vector<int> etags = {ph, inf.elementary};
      if (!inf.parts.empty()) {
        etags.push_back(static_cast<int>(inf.parts.size()));
        etags.insert(etags.end(), inf.parts.begin(), inf.parts.end());
      }
      const std::size_t shared = out.etags.size();
      out.etags.insert(out.etags.end(), etags.begin(), etags.end());
      for (std::size_t e = 0; e < b.tags.size(); ++e) {
        out.elems.push_back({b.type, b.tags[e], shared, static_cast<int>(etags.size()),
                             b.nodes.data() + e * b.nnodes, b.nnodes});
        auto g = ghost_of.find(b.tags[e]);
        if (g != ghost_of.end() && !inf.parts.empty()) {
          // a ghost cell's own tags: the shared ones, more partitions, and the
          // negative partitions it is a ghost in
          Element22& el = out.elems.back();
          el.etags_at = out.etags.size();
          el.ntags += static_cast<int>(g->second->size());
          out.etags.insert(out.etags.end(), etags.begin(), etags.end());
          out.etags[el.etags_at + 2] += static_cast<int>(g->second->size());
          for (int p : *g->second) out.etags.push_back(-p);
        }
      }
    }
  }
}

void elements22_from_22(const std::vector<MshElementBlock>& blocks, Elements22& out) {
  std::size_t n = out.elems.size();
  for (const auto& b : blocks) n += b.tags.size();
  reserve_huge(out.elems, n);
  for (const auto& b : blocks) {
    const std::size_t at = out.etags.size();
    out.etags.insert(out.etags.end(), b.etags.begin(), b.etags.end());
    for (std::size_t e = 0; e < b.tags.size(); ++e)
      out.elems.push_back({b.type, b.tags[e], at + e * b.ntags, b.ntags, b.nodes.data() + e * b.nnodes, b.nnodes});
  }
}

// ---- 2.2 model -> 4.x model -------------------------------------------------

// Room for n more items, doubling as push_back would, in memory advised to
// use huge pages (the element arrays of a million-hex mesh are 60 MB).
template <class V>
void grow(V& v, std::size_t n) {
  if (v.size() + n > v.capacity()) reserve_huge(v, std::max(v.size() + n, 2 * v.capacity()));
}

// Per dense node: its tag, and the entity and parameters a 2.2
// $ParametricNodes section gave it (dim -1: none).
struct NodeOrigin {
  std::vector<std::uint64_t> tag;
  std::vector<std::pair<int, int>> given;
  std::vector<std::vector<double>> uv;  // empty unless have_given
  bool have_given = false;
};

NodeOrigin node_origin(const MshModel& m, std::size_t npts) {
  NodeOrigin o;
  o.tag.assign(npts, 0);
  o.given.assign(npts, {-1, -1});
  for (const auto& sec : m.nodes)
    for (const auto& b : sec)
      for (std::size_t i = 0; i < b.tags.size(); ++i) {
        const int v = node_index(b, i);
        o.tag[v] = b.tags[i];
        if (b.dim >= 0) {
          o.given[v] = {b.dim, b.tag};
          o.have_given = true;
        }
      }
  if (!o.have_given) return o;
  o.uv.resize(npts);
  for (const auto& sec : m.nodes)
    for (const auto& b : sec)
      for (std::size_t i = 0; i < b.tags.size(); ++i)
        if (b.nparam > 0)
          o.uv[node_index(b, i)].assign(b.params.begin() + static_cast<long>(i * b.nparam),
                                        b.params.begin() + static_cast<long>((i + 1) * b.nparam));
  return o;
}

// Element tags already taken (a repeated line adds only its physical
// group): a byte per tag when they are compact, else a hash set.
class TakenTags {
 public:
  explicit TakenTags(const MshModel& m) {
    std::size_t nelem = 0;
    for (const auto& sec : m.elements)
      for (const auto& b : sec) {
        nelem += b.tags.size();
        for (std::uint64_t t : b.tags) lo_ = std::min(lo_, t), hi_ = std::max(hi_, t);
      }
    dense_ = nelem > 0 && hi_ - lo_ < 4 * static_cast<std::uint64_t>(nelem) + 1024;
    mark_.assign(dense_ ? static_cast<std::size_t>(hi_ - lo_ + 1) : 0, 0);
    if (!dense_) set_.reserve(nelem);
  }
  // True the first time `t` is seen.
  bool take(std::uint64_t t) {
    if (!dense_) return set_.insert(t).second;
    std::uint8_t& mk = mark_[static_cast<std::size_t>(t - lo_)];
    if (mk) return false;
    mk = 1;
    return true;
  }

 private:
  std::uint64_t lo_ = UINT64_MAX, hi_ = 0;
  bool dense_ = false;
  std::vector<std::uint8_t> mark_;
  std::unordered_set<std::uint64_t> set_;
};

// A 4.x entity rebuilt from a 2.2 elementary tag.
struct RebuiltEntity {
  std::set<int> phys;
  std::array<double, 6> box{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
};
using EntityKey = std::pair<int, int>;           // (dim, tag)
using BlockKey = std::tuple<int, int, int>;      // (dim, entity, type)

// The 2.2 element lines sorted into entities and 4.x element blocks, each
// element once; per node the lowest-dimensional entity using it (dim 99:
// none).
class ElementGrouper {
 public:
  ElementGrouper(const MshModel& m, const std::vector<Eigen::Vector3d>& pts)
      : node_ent(pts.size(), {99, 0}), m_(m), pts_(pts), taken_(m) {
    node_of_.build(m.nodes);
  }

  void add_all() {
    for (const auto& sec : m_.elements)
      for (const auto& b : sec)
        for (std::size_t e = 0; e < b.tags.size(); ++e) add(b, e);
  }

  std::map<EntityKey, RebuiltEntity> ents;
  std::map<BlockKey, MshElementBlock> blocks;
  std::vector<BlockKey> block_order;
  std::vector<EntityKey> node_ent;

 private:
  // Element `e` of block `b`.
  void add(const MshElementBlock& b, std::size_t e) {
    const int* et = b.etags.data() + e * b.ntags;
    const int phys = b.ntags > 0 ? et[0] : 0;
    const int dim = std::max(b.dim, 0);
    const int elem = b.ntags > 1 && et[1] > 0 ? et[1] : fresh(dim);
    RebuiltEntity& ent = entity(dim, elem);
    if (phys != 0) ent.phys.insert(phys);
    if (!taken_.take(b.tags[e])) return;  // repeated line
    MshElementBlock& out = block(dim, elem, b);
    const std::uint64_t* nodes = b.nodes.data() + e * b.nnodes;
    grow(out.tags, 1);
    grow(out.nodes, static_cast<std::size_t>(b.nnodes));
    out.tags.push_back(b.tags[e]);
    out.nodes.insert(out.nodes.end(), nodes, nodes + b.nnodes);
    for (int k = 0; k < b.nnodes; ++k) {
      const int v = node_of_.find(nodes[k]);
      if (v < 0) continue;
      for (int c = 0; c < 3; ++c) {
        ent.box[c] = std::min(ent.box[c], pts_[v][c]);
        ent.box[c + 3] = std::max(ent.box[c + 3], pts_[v][c]);
      }
      if (dim < node_ent[v].first) node_ent[v] = {dim, elem};
    }
  }

  // The elementary tag for elements of dimension `dim` without one: one
  // above the highest given.
  int fresh(int dim) {
    if (fresh_[dim] == 0) {
      int mx = 0;
      for (const auto& s2 : m_.elements)
        for (const auto& b2 : s2)
          if (std::max(b2.dim, 0) == dim && b2.ntags > 1)
            for (std::size_t k = 0; k < b2.tags.size(); ++k) mx = std::max(mx, b2.etags[k * b2.ntags + 1]);
      fresh_[dim] = mx + 1;
    }
    return fresh_[dim];
  }

  // Consecutive elements mostly share entity and type: the last ones found
  // are kept (std::map: their addresses stay valid).
  RebuiltEntity& entity(int dim, int elem) {
    if (last_ent_ == nullptr || last_ent_key_ != std::make_pair(dim, elem)) {
      last_ent_key_ = {dim, elem};
      last_ent_ = &ents[last_ent_key_];
    }
    return *last_ent_;
  }
  MshElementBlock& block(int dim, int elem, const MshElementBlock& b) {
    const BlockKey key = std::make_tuple(dim, elem, b.type);
    if (last_block_ == nullptr || last_block_key_ != key) {
      auto it = blocks.find(key);
      if (it == blocks.end()) {
        MshElementBlock nb;
        nb.dim = dim;
        nb.entity_tag = elem;
        nb.type = b.type;
        nb.nnodes = b.nnodes;
        it = blocks.emplace(key, std::move(nb)).first;
        block_order.push_back(key);
      }
      last_block_key_ = key;
      last_block_ = &it->second;
    }
    return *last_block_;
  }

  const MshModel& m_;
  const std::vector<Eigen::Vector3d>& pts_;
  MshNodeIndex node_of_;
  TakenTags taken_;
  int fresh_[4] = {0, 0, 0, 0};
  EntityKey last_ent_key_{-1, 0};
  RebuiltEntity* last_ent_ = nullptr;
  BlockKey last_block_key_{-1, 0, 0};
  MshElementBlock* last_block_ = nullptr;
};

// The entity of unreferenced nodes: the first of the highest dimension.
EntityKey fallback_entity(const std::map<EntityKey, RebuiltEntity>& ents) {
  EntityKey fallback = ents.rbegin()->first;  // highest dim (map order), then tag
  for (auto it = ents.begin(); it != ents.end(); ++it)
    if (it->first.first == fallback.first) return it->first;
  return fallback;
}

// Nodes by entity, in order of first appearance: the given entity, else the
// lowest-dimensional one using it, else `fallback`. An entity that owns only
// nodes is added to `ents`.
std::vector<MshNodeBlock> node_blocks(const NodeOrigin& origin, const std::vector<EntityKey>& node_ent,
                                      EntityKey fallback, std::map<EntityKey, RebuiltEntity>& ents) {
  std::map<EntityKey, std::size_t> block_of;
  std::vector<MshNodeBlock> nblocks;
  EntityKey last_key{-1, 0};
  std::size_t last_nb = 0;
  for (std::size_t v = 0; v < origin.tag.size(); ++v) {
    EntityKey key = origin.given[v].first >= 0 ? origin.given[v] : node_ent[v];
    if (key.first == 99) key = fallback;
    if (key != last_key) {
      if (!ents.count(key)) ents[key];
      auto f = block_of.find(key);
      if (f == block_of.end()) {
        MshNodeBlock nb;
        nb.dim = key.first;
        nb.tag = key.second;
        nb.parametric = origin.have_given && (key.first == 1 || key.first == 2);
        nb.nparam = nb.parametric ? key.first : 0;
        f = block_of.emplace(key, nblocks.size()).first;
        nblocks.push_back(std::move(nb));
      }
      last_key = key;
      last_nb = f->second;
    }
    MshNodeBlock& nb = nblocks[last_nb];
    grow(nb.index, 1);
    grow(nb.tags, 1);
    nb.index.push_back(static_cast<int>(v));
    nb.tags.push_back(origin.tag[v]);
    for (int k = 0; k < nb.nparam; ++k)
      nb.params.push_back(k < static_cast<int>(origin.uv[v].size()) ? origin.uv[v][k] : 0.0);
  }
  return nblocks;
}

// The $Entities list: boxes of entities without nodes become zeros, and a
// point's box is its node's position, as 4.1 wants.
std::vector<MshEntity> entity_list(std::map<EntityKey, RebuiltEntity>& ents, const std::vector<MshNodeBlock>& nblocks,
                                   const std::vector<Eigen::Vector3d>& pts) {
  std::vector<MshEntity> elist;
  for (auto& [key, ent] : ents) {
    MshEntity e;
    e.dim = key.first;
    e.tag = key.second;
    if (ent.box[0] > ent.box[3]) ent.box = {0, 0, 0, 0, 0, 0};
    e.box = ent.box;
    e.physicals.assign(ent.phys.begin(), ent.phys.end());
    elist.push_back(std::move(e));
  }
  for (auto& e : elist)
    if (e.dim == 0) {
      for (const auto& nb : nblocks)
        if (nb.dim == 0 && nb.tag == e.tag && !nb.index.empty()) {
          const Eigen::Vector3d& p = pts[nb.index[0]];
          e.box = {p.x(), p.y(), p.z(), p.x(), p.y(), p.z()};
        }
    }
  return elist;
}

// The sections of `m` in the source order into `r`, entities first, the
// rebuilt nodes and elements in place of the first $Nodes and $Elements;
// $PhysicalNames then move to the front, where 4.x wants them.
void copy_sections(const MshModel& m, std::vector<MshEntity> elist, std::vector<MshNodeBlock> nblocks,
                   std::vector<MshElementBlock> eblocks, MshModel& r) {
  bool nodes_done = false, elements_done = false;
  r.entities.push_back(std::move(elist));
  r.sections.emplace_back(MshSection::Entities, 0);
  for (const auto& [kind, idx] : m.sections) {
    switch (kind) {
      case MshSection::PhysicalNames:
        r.sections.emplace_back(kind, r.physical_names.size());
        r.physical_names.push_back(m.physical_names[idx]);
        break;
      case MshSection::Nodes:
        if (!nodes_done) {
          r.sections.emplace_back(kind, 0);
          r.nodes.push_back(std::move(nblocks));
          nodes_done = true;
        }
        break;
      case MshSection::Elements:
        if (!elements_done) {
          r.sections.emplace_back(kind, 0);
          r.elements.push_back(std::move(eblocks));
          elements_done = true;
        }
        break;
      case MshSection::Periodic:
        r.sections.emplace_back(kind, r.periodic.size());
        r.periodic.push_back(m.periodic[idx]);
        break;
      case MshSection::Data:
        r.sections.emplace_back(kind, r.data.size());
        r.data.push_back(m.data[idx]);
        break;
      case MshSection::Raw:
        r.sections.emplace_back(kind, r.raw.size());
        r.raw.push_back(m.raw[idx]);
        break;
      default:
        break;
    }
  }
  std::stable_partition(r.sections.begin(), r.sections.end(),
                        [](const auto& s) { return s.first == MshSection::PhysicalNames; });
}

// A 2.2 model as a 4.1 one (what msh_emit.h lists under "from 2.2").
MshModel v4_from_22(const MshModel& m, const std::vector<Eigen::Vector3d>& pts) {
  MshModel r;
  r.version_major = 4;
  r.version_minor = 1;
  r.binary = m.binary;
  const NodeOrigin origin = node_origin(m, pts.size());
  ElementGrouper g(m, pts);
  g.add_all();
  if (g.ents.empty()) g.ents[{3, 1}];
  const EntityKey fallback = fallback_entity(g.ents);
  std::vector<MshNodeBlock> nblocks = node_blocks(origin, g.node_ent, fallback, g.ents);
  std::vector<MshEntity> elist = entity_list(g.ents, nblocks, pts);
  std::vector<MshElementBlock> eblocks;
  std::sort(g.block_order.begin(), g.block_order.end());
  for (const auto& k : g.block_order) eblocks.push_back(std::move(g.blocks[k]));
  copy_sections(m, std::move(elist), std::move(nblocks), std::move(eblocks), r);
  return r;
}

// A size hint for the output buffer, at least the size of nodes, elements,
// data and verbatim sections in most files (text: up to 24 characters a
// double, 12 an integer), so that it rarely grows. Reserving more than is
// written costs nothing: untouched pages are never faulted in.
std::size_t size_hint(const MshModel& m, std::size_t npoints, bool binary) {
  const std::size_t dbl = binary ? 8 : 24, num = binary ? 8 : 12;
  std::size_t n = (1 << 16) + npoints * (3 * dbl + num);
  for (const auto& sec : m.nodes)
    for (const auto& b : sec) n += b.params.size() * dbl;
  for (const auto& sec : m.elements)
    for (const auto& b : sec) n += (b.nodes.size() + b.tags.size() + b.etags.size()) * num;
  for (const auto& d : m.data) n += d.values.size() * dbl + (d.tags.size() + d.nper.size()) * num;
  for (const auto& r : m.raw) n += r.body.size() + r.name.size() * 2 + 8;
  return n;
}

std::string emit_v4(const MshModel& m, const std::vector<Eigen::Vector3d>& pts, int version, bool binary) {
  Out o(binary);
  if (version == 40) o.tag_limit = INT32_MAX;
  reserve_huge(o.s, size_hint(m, pts.size(), binary));
  emit_format(o, version);
  for (const auto& [kind, idx] : m.sections) {
    switch (kind) {
      case MshSection::PhysicalNames: emit_physical_names(o, m.physical_names[idx]); break;
      case MshSection::Entities: emit_entities(o, m.entities[idx], version, m.version_minor); break;
      case MshSection::PartitionedEntities: emit_partitioned(o, m.partitioned[idx], version, m.version_minor); break;
      case MshSection::Nodes: emit_nodes4(o, m.nodes[idx], pts, version); break;
      case MshSection::Elements: emit_elements4(o, m.elements[idx], version); break;
      case MshSection::Periodic: emit_periodic(o, m.periodic[idx], version); break;
      case MshSection::GhostElements: emit_ghosts(o, m.ghosts[idx], version); break;
      case MshSection::Data: emit_data(o, m.data[idx]); break;
      case MshSection::Raw:
        if (raw_survives(m.raw[idx], m.binary != binary, version)) emit_raw(o, m.raw[idx]);
        break;
    }
  }
  return std::move(o.s);  // a member: no implicit move, and a copy is a second file in fresh memory
}

std::string emit_22(const MshModel& m, const std::vector<Eigen::Vector3d>& pts, bool binary) {
  Out o(binary);
  o.tag_limit = INT32_MAX;
  reserve_huge(o.s, size_hint(m, pts.size(), binary));
  emit_format(o, 22);
  bool nodes_done = false, elements_done = false;
  for (const auto& [kind, idx] : m.sections) {
    switch (kind) {
      case MshSection::PhysicalNames: emit_physical_names(o, m.physical_names[idx]); break;
      case MshSection::Nodes:
        if (!nodes_done) emit_nodes22(o, m.nodes, pts);
        nodes_done = true;
        break;
      case MshSection::Elements:
        if (!elements_done) {
          Elements22 all;
          for (const auto& sec : m.elements) {
            if (m.version_major == 2) elements22_from_22(sec, all);
            else elements22_from_v4(m, sec, all);
          }
          emit_elements22(o, all);
        }
        elements_done = true;
        break;
      case MshSection::Periodic: emit_periodic(o, m.periodic[idx], 22); break;
      case MshSection::Data: emit_data(o, m.data[idx]); break;
      case MshSection::Raw:
        if (raw_survives(m.raw[idx], m.binary != binary, 22)) emit_raw(o, m.raw[idx]);
        break;
      default: break;  // entities, partitioned entities: no 2.2 form
    }
  }
  return std::move(o.s);  // a member: no implicit move, and a copy is a second file in fresh memory
}

}  // namespace

std::string msh_emit(const MshModel& model, const std::vector<Eigen::Vector3d>& points, int version, bool binary) {
  if (version != 22 && version != 40 && version != 41)
    throw Error("write_msh: unsupported MSH version " + std::to_string(version) + " (22, 40 or 41)");
  if (version == 40 && binary)
    throw Error("write_msh: MSH 4.0 is written as ASCII only (Gmsh reads and writes 4.0 only in ASCII mode)");
  HF_ASSERT(!msh_elements_in_source(model));  // write_msh loads them first
  if (version == 22) return emit_22(model, points, binary);
  if (model.version_major == 2) return emit_v4(v4_from_22(model, points), points, version, binary);
  return emit_v4(model, points, version, binary);
}

namespace {

// The bounding box (min xyz, max xyz) of `verts`; zeros when there are none.
std::array<double, 6> box_of(const std::vector<Eigen::Vector3d>& pts, const std::vector<int>& verts) {
  std::array<double, 6> b{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
  for (int v : verts)
    for (int c = 0; c < 3; ++c) {
      b[c] = std::min(b[c], pts[v][c]);
      b[c + 3] = std::max(b[c + 3], pts[v][c]);
    }
  if (verts.empty()) b = {0, 0, 0, 0, 0, 0};
  return b;
}

// Entity tag per element tag value: positive tags kept, others a fresh one.
std::vector<int> entity_tags(const std::vector<int>& tags, std::size_t n) {
  int mx = 0;
  for (int t : tags) mx = std::max(mx, t);
  std::vector<int> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = (i < tags.size() && tags[i] > 0) ? tags[i] : mx + 1;
  return out;
}

// One entity and one element block (of MSH `type`) per entity tag in
// `etag`, in tag order, the elements numbered from next_tag on; the entity is
// also a physical group when its elements carry a user tag.
template <class Cell>
void add_blocks(int dim, int type, const std::vector<int>& etag, const std::vector<int>& user_tags,
                const std::vector<Cell>& cells, const std::vector<Eigen::Vector3d>& pts, std::uint64_t& next_tag,
                std::vector<MshEntity>& ents, std::vector<MshElementBlock>& blocks) {
  std::map<int, std::vector<std::size_t>> by;
  for (std::size_t i = 0; i < cells.size(); ++i) by[etag[i]].push_back(i);
  for (const auto& [t, list] : by) {
    MshElementBlock b;
    b.dim = dim;
    b.entity_tag = t;
    b.type = type;
    b.nnodes = type == 5 ? 8 : 4;
    std::vector<int> verts;
    for (std::size_t i : list) {
      b.tags.push_back(next_tag++);
      for (int v : cells[i]) {
        b.nodes.push_back(static_cast<std::uint64_t>(v) + 1);
        verts.push_back(v);
      }
    }
    MshEntity e;
    e.dim = dim;
    e.tag = t;
    e.box = box_of(pts, verts);
    const bool user = !list.empty() && list[0] < user_tags.size() && user_tags[list[0]] > 0;
    if (user) e.physicals.push_back(t);
    ents.push_back(std::move(e));
    blocks.push_back(std::move(b));
  }
}

}  // namespace

MshModel msh_model_from_mesh(const HexMesh& mesh) {
  MshModel m;
  const auto& pts = mesh.points;
  const std::vector<int> vol = entity_tags(mesh.hex_tags, mesh.hexes.size());
  const std::vector<int> surf = entity_tags(mesh.quad_tags, mesh.quads.size());
  std::vector<MshEntity> ents;
  std::vector<MshElementBlock> blocks;
  std::uint64_t next_tag = 1;
  add_blocks(3, 5, vol, mesh.hex_tags, mesh.hexes, pts, next_tag, ents, blocks);
  add_blocks(2, 3, surf, mesh.quad_tags, mesh.quads, pts, next_tag, ents, blocks);
  MshNodeBlock nb;
  if (!ents.empty()) {
    nb.dim = ents.front().dim;
    nb.tag = ents.front().tag;
  } else {
    nb.dim = 3;
    nb.tag = 1;
    MshEntity e;
    e.dim = 3;
    e.tag = 1;
    std::vector<int> all(pts.size());
    for (std::size_t v = 0; v < pts.size(); ++v) all[v] = static_cast<int>(v);
    e.box = box_of(pts, all);
    ents.push_back(std::move(e));
  }
  nb.first = 0;
  for (std::size_t v = 0; v < pts.size(); ++v) nb.tags.push_back(v + 1);
  std::stable_sort(ents.begin(), ents.end(), [](const MshEntity& a, const MshEntity& b) { return a.dim < b.dim; });
  m.entities.push_back(std::move(ents));
  m.sections.emplace_back(MshSection::Entities, 0);
  m.nodes.push_back({std::move(nb)});
  m.sections.emplace_back(MshSection::Nodes, 0);
  m.elements.push_back(std::move(blocks));
  m.sections.emplace_back(MshSection::Elements, 0);
  return m;
}

}  // namespace hexframe
