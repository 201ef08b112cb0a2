#include "hexframe/io/msh_model_from_mesh.h"

#include <algorithm>
#include <array>
#include <map>
#include <utility>

namespace hexframe {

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
