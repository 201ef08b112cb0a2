#include "hexframe/io/msh_v4_from_22.h"

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <tuple>
#include <unordered_set>
#include <utility>

#include "hexframe/util/huge_pages.h"

namespace hexframe {

namespace {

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
        const int v = b.node(i);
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
          o.uv[b.node(i)].assign(b.params.begin() + static_cast<long>(i * b.nparam),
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

}  // namespace

MshModel msh_v4_from_22(const MshModel& m, const std::vector<Eigen::Vector3d>& pts) {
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

}  // namespace hexframe
