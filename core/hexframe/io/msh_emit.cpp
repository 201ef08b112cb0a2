#include "hexframe/io/msh_emit.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <map>
#include <unordered_map>
#include <utility>

#include "hexframe/io/msh_v4_from_22.h"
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
      const Eigen::Vector3d& p = pts[b.node(i)];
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
        const Eigen::Vector3d& p = pts[b.node(i)];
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
  if (model.version_major == 2) return emit_v4(msh_v4_from_22(model, points), points, version, binary);
  return emit_v4(model, points, version, binary);
}

}  // namespace hexframe
